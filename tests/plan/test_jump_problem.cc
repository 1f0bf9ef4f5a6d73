// The jump NLP's derivatives against finite differences, and its sparsity.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "../test_setup.h"
#include "bbq/plan/planner.h"

namespace bbq {
namespace {

// replan: a mid-stance re-plan's problem: its own t_j and stance left, from a moving start.
JumpProblem MakeProblem(bool replan = false) {
  PlannerSetup s = testing::AliengoPlannerSetup();
  JumpProblem p(MakeProblemData(s));
  JumpRequest r;
  r.ball_x = 0.2;
  r.ball_z = 1.7;
  r.ball_vx = 0.3;
  r.ball_vz = -0.5;
  r.target_x = 1.2;
  r.target_z = 0.2;
  if (replan) {
    r.t_jump = 0.013;
    r.stance_done = 0.07;
    const double x0[6] = {0.02, 0.31, 0.03, 0.25, 0.9, -0.05};
    p.SetStart(x0, 0.25, -0.23);
  }
  p.SetRequest(r);
  return p;
}

TEST(JumpProblem, RequestTimingSetsTheJumpStartAndTheStanceLeft) {
  const JumpProblem d = MakeProblem(false), r = MakeProblem(true);
  const PlannerParams& pp = d.data().params;
  EXPECT_EQ(d.t_jump(), pp.t_jump);
  EXPECT_EQ(r.t_jump(), 0.013);
  std::vector<double> lo(r.num_variables()), hi(r.num_variables());
  std::vector<double> glo(r.num_constraints()), ghi(r.num_constraints());
  r.Bounds(lo.data(), hi.data(), glo.data(), ghi.data());
  EXPECT_NEAR(lo[r.G(JumpProblem::kTt)], 0.013 + pp.stance_min - 0.07, 1e-12);
  EXPECT_NEAR(hi[r.G(JumpProblem::kTt)], 0.013 + pp.stance_max - 0.07, 1e-12);
  EXPECT_EQ(lo[r.X(0) + 3], 0.25);  // X_0 fixed to the moving start
  // The knots span [t_j, t_t].
  std::vector<double> w(r.num_variables());
  r.GeometricGuess(w.data());
  EXPECT_NEAR(r.TimeStep(w.data()) * (r.knots() - 1), w[r.G(JumpProblem::kTt)] - 0.013, 1e-12);
}

// A random point near the geometric guess, away from any special structure.
std::vector<double> RandomPoint(const JumpProblem& p, unsigned seed) {
  std::vector<double> w(p.num_variables());
  p.GeometricGuess(w.data());
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < p.knots(); ++k) {
    for (int i = 0; i < 6; ++i) w[p.X(k) + i] += 0.05 * n(rng);
    if (k + 1 < p.knots())
      for (int i = 0; i < 4; ++i) w[p.U(k) + i] += 20.0 * n(rng);
  }
  w[p.G(JumpProblem::kLh)] = 0.05 * n(rng);
  w[p.G(JumpProblem::kThetaH)] = 0.1 * n(rng);
  w[p.G(JumpProblem::kTauE)] += 0.05 * n(rng);
  return w;
}

TEST(JumpProblem, JacobianMatchesFiniteDifferences) {
  for (bool replan : {false, true}) {
    SCOPED_TRACE(replan ? "re-plan" : "plan");
    const JumpProblem p = MakeProblem(replan);
    const int n = p.num_variables(), m = p.num_constraints();
    for (unsigned seed : {1u, 2u, 3u}) {
      std::vector<double> w = RandomPoint(p, seed);
      std::vector<double> vals(p.jacobian_nnz());
      p.JacobianValues(w.data(), vals.data());
      std::vector<double> dense(size_t(m) * n, 0.0);
      for (int e = 0; e < p.jacobian_nnz(); ++e)
        dense[size_t(p.jacobian_rows()[e]) * n + p.jacobian_cols()[e]] += vals[e];
      std::vector<double> gp(m), gm(m);
      for (int j = 0; j < n; ++j) {
        const double h = 1e-6 * std::max(1.0, std::abs(w[j]));
        const double keep = w[j];
        w[j] = keep + h;
        p.Constraints(w.data(), gp.data());
        w[j] = keep - h;
        p.Constraints(w.data(), gm.data());
        w[j] = keep;
        for (int i = 0; i < m; ++i) {
          const double fd = (gp[i] - gm[i]) / (2 * h);
          ASSERT_NEAR(dense[size_t(i) * n + j], fd, 1e-5 * std::max(1.0, std::abs(fd)))
              << "row " << i << " col " << j;
        }
      }
    }
  }
}

TEST(JumpProblem, HessianOfLagrangianMatchesFiniteDifferences) {
  for (bool replan : {false, true}) {
    SCOPED_TRACE(replan ? "re-plan" : "plan");
    const JumpProblem p = MakeProblem(replan);
    const int n = p.num_variables(), m = p.num_constraints();
    std::vector<double> w = RandomPoint(p, 11);
    std::mt19937 rng(5);
    std::normal_distribution<double> nd(0.0, 1.0);
    std::vector<double> lambda(m);
    for (double& l : lambda) l = nd(rng);
    const double sigma = 0.7;
    std::vector<double> hv(p.hessian_nnz());
    p.HessianValues(w.data(), sigma, lambda.data(), hv.data());
    std::map<std::pair<int, int>, double> H;
    for (int e = 0; e < p.hessian_nnz(); ++e) {
      ASSERT_GE(p.hessian_rows()[e], p.hessian_cols()[e]) << "lower triangle only";
      H[{p.hessian_rows()[e], p.hessian_cols()[e]}] += hv[e];
    }
    EXPECT_EQ(H.size(), size_t(p.hessian_nnz())) << "entries are unique";
    // ∇L = σ ∇f + Jᵀλ by the (already FD-checked) Jacobian; differentiate it numerically.
    auto grad_l = [&](const std::vector<double>& x) {
      std::vector<double> g(n), jv(p.jacobian_nnz());
      p.CostGradient(x.data(), g.data());
      for (double& v : g) v *= sigma;
      p.JacobianValues(x.data(), jv.data());
      for (int e = 0; e < p.jacobian_nnz(); ++e)
        g[p.jacobian_cols()[e]] += lambda[p.jacobian_rows()[e]] * jv[e];
      return g;
    };
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(w[j]));
      const double keep = w[j];
      w[j] = keep + h;
      const auto gp = grad_l(w);
      w[j] = keep - h;
      const auto gm = grad_l(w);
      w[j] = keep;
      for (int i = j; i < n; ++i) {
        const double fd = (gp[i] - gm[i]) / (2 * h);
        auto it = H.find({i, j});
        const double an = it == H.end() ? 0.0 : it->second;
        ASSERT_NEAR(an, fd, 1e-5 * std::max(1.0, std::abs(fd))) << "entry " << i << "," << j;
      }
    }
  }
}

TEST(JumpProblem, CostGradientMatchesFiniteDifferences) {
  const JumpProblem p = MakeProblem();
  std::vector<double> w = RandomPoint(p, 3), g(p.num_variables());
  p.CostGradient(w.data(), g.data());
  for (int j = 0; j < p.num_variables(); ++j) {
    const double h = 1e-4, keep = w[j];
    w[j] = keep + h;
    const double fp = p.Cost(w.data());
    w[j] = keep - h;
    const double fm = p.Cost(w.data());
    w[j] = keep;
    EXPECT_NEAR(g[j], (fp - fm) / (2 * h), 1e-6);
  }
}

TEST(JumpProblem, LayoutIsStageInterleaved) {
  const JumpProblem p = MakeProblem();
  const int N = p.knots();
  EXPECT_EQ(p.num_variables(), 10 * (N - 1) + 6 + 5);
  EXPECT_EQ(p.num_constraints(), 14 * (N - 1) + EventConstraint::kRows);
  EXPECT_EQ(p.U(0), 6);
  EXPECT_EQ(p.X(1), 10);
  EXPECT_EQ(p.G(0), p.X(N - 1) + 6);
}

}  // namespace
}  // namespace bbq
