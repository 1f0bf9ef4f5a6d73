// The jump NLP's derivatives against finite differences, and its sparsity.
#include <gtest/gtest.h>

#include <functional>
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

// Each constraint piece on its own: its Jacobian against finite differences of its own rows
// over every column of w (entries outside its declared structure must vanish), and its
// Hessian Σ λ_r ∇² g_r against finite differences of its own Jacobian, stage by stage.
struct PieceFns {
  const char* name;
  int rows, stages, nnz, vars;  // vars: the Hessian block's size (0: linear, no block)
  std::function<void(const double* w, int s, double* g)> values;
  std::function<void(int s, std::vector<std::pair<int, int>>* entries)> structure;
  std::function<void(const double* w, int s, double* v)> jacobian;
  std::function<void(int s, int* vars)> variables;
  std::function<void(const double* w, int s, const double* lam, double* hess)> hessian;
};

template <class P>
PieceFns StagedPiece(const ConstraintInputs& in, int vars) {
  PieceFns f;
  f.name = P::kName;
  f.rows = P::kRows;
  f.stages = P::stages(in.layout);
  f.nnz = P::kJacobianNnz;
  f.vars = vars;
  f.values = [&in](const double* w, int s, double* g) { P::Values(in, w, s, g); };
  f.structure = [&in](int s, std::vector<std::pair<int, int>>* e) {
    P::JacobianStructure(in.layout, s, [e](int r, int c) { e->emplace_back(r, c); });
  };
  return f;
}

std::vector<PieceFns> Pieces(const ConstraintInputs& in) {
  std::vector<PieceFns> pieces;
  {
    PieceFns f = StagedPiece<DynamicsConstraint>(in, DynamicsConstraint::kVars);
    f.jacobian = [&in](const double* w, int s, double* v) {
      DynamicsConstraint::JacobianValues(in, w, s, v);
    };
    f.variables = [&in](int s, int* v) { DynamicsConstraint::Variables(in.layout, s, v); };
    f.hessian = [&in](const double* w, int s, const double* lam, double* h) {
      DynamicsConstraint::Hessian(in, w, s, lam, h);
    };
    pieces.push_back(f);
  }
  {
    PieceFns f = StagedPiece<FrictionConstraint>(in, 0);
    f.jacobian = [&in](const double*, int, double* v) {
      FrictionConstraint::JacobianValues(in, v);
    };
    pieces.push_back(f);
  }
  {
    PieceFns f = StagedPiece<ReachConstraint>(in, ReachConstraint::kVars);
    f.jacobian = [&in](const double* w, int s, double* v) {
      ReachConstraint::JacobianValues(in, w, s, v);
    };
    f.variables = [&in](int s, int* v) { ReachConstraint::Variables(in.layout, s, v); };
    f.hessian = [&in](const double* w, int s, const double* lam, double* h) {
      ReachConstraint::Hessian(in, w, s, lam, h);
    };
    pieces.push_back(f);
  }
  {
    using E = EventConstraint;
    PieceFns f;
    f.name = E::kName;
    f.rows = E::kRows;
    f.stages = E::stages(in.layout);
    f.nnz = E::kJacobianNnz;
    f.vars = E::kVars;
    f.values = [&in](const double* w, int, double* g) { E::Values(in, w, g); };
    f.structure = [&in](int, std::vector<std::pair<int, int>>* e) {
      E::JacobianStructure(in.layout, [e](int r, int c) { e->emplace_back(r, c); });
    };
    f.jacobian = [&in](const double* w, int, double* v) { E::JacobianValues(in, w, v); };
    f.variables = [&in](int, int* v) { E::Variables(in.layout, v); };
    f.hessian = [&in](const double* w, int, const double* lam, double* h) {
      E::Hessian(in, w, lam, h);
    };
    pieces.push_back(f);
  }
  return pieces;
}

ConstraintInputs InputsOf(const JumpProblem& p) {
  return {p.data(), p.layout(), p.request(), p.t_jump(), p.clearance()};
}

TEST(ConstraintPieces, EachJacobianMatchesFiniteDifferencesOfItsOwnRows) {
  for (bool replan : {false, true}) {
    SCOPED_TRACE(replan ? "re-plan" : "plan");
    const JumpProblem p = MakeProblem(replan);
    const ConstraintInputs in = InputsOf(p);
    const int n = p.num_variables();
    std::vector<double> w = RandomPoint(p, 7);
    for (const PieceFns& f : Pieces(in)) {
      SCOPED_TRACE(f.name);
      int nonzero = 0;  // derivatives checked that are not trivially zero
      for (int s = 0; s < f.stages; ++s) {
        std::vector<std::pair<int, int>> entries;
        f.structure(s, &entries);
        ASSERT_EQ(static_cast<int>(entries.size()), f.nnz);
        std::vector<double> vals(f.nnz), dense(size_t(f.rows) * n, 0.0);
        f.jacobian(w.data(), s, vals.data());
        for (int e = 0; e < f.nnz; ++e) {
          ASSERT_GE(entries[e].first, 0);
          ASSERT_LT(entries[e].first, f.rows);
          dense[size_t(entries[e].first) * n + entries[e].second] += vals[e];
        }
        std::vector<double> gp(f.rows), gm(f.rows);
        for (int j = 0; j < n; ++j) {
          const double h = 1e-6 * std::max(1.0, std::abs(w[j])), keep = w[j];
          w[j] = keep + h;
          f.values(w.data(), s, gp.data());
          w[j] = keep - h;
          f.values(w.data(), s, gm.data());
          w[j] = keep;
          for (int i = 0; i < f.rows; ++i) {
            const double fd = (gp[i] - gm[i]) / (2 * h);
            ASSERT_NEAR(dense[size_t(i) * n + j], fd, 1e-5 * std::max(1.0, std::abs(fd)))
                << "stage " << s << " row " << i << " col " << j;
            nonzero += std::abs(fd) > 1e-3;
          }
        }
      }
      EXPECT_GE(nonzero, f.stages * f.rows) << "every row depends on some variable";
    }
  }
}

TEST(ConstraintPieces, EachHessianMatchesFiniteDifferencesOfItsJacobian) {
  for (bool replan : {false, true}) {
    SCOPED_TRACE(replan ? "re-plan" : "plan");
    const JumpProblem p = MakeProblem(replan);
    const ConstraintInputs in = InputsOf(p);
    const int n = p.num_variables();
    std::vector<double> w = RandomPoint(p, 13);
    std::mt19937 rng(17);
    std::normal_distribution<double> nd(0.0, 1.0);
    for (const PieceFns& f : Pieces(in)) {
      SCOPED_TRACE(f.name);
      int nonzero = 0;  // Hessian entries checked that are not trivially zero
      for (int s = 0; s < f.stages; ++s) {
        std::vector<double> lam(f.rows);
        for (double& l : lam) l = nd(rng);
        std::vector<std::pair<int, int>> entries;
        f.structure(s, &entries);
        // ∇(λᵀ g) over all of w from the piece's Jacobian.
        auto grad = [&](const std::vector<double>& x) {
          std::vector<double> v(f.nnz), g(n, 0.0);
          f.jacobian(x.data(), s, v.data());
          for (int e = 0; e < f.nnz; ++e) g[entries[e].second] += lam[entries[e].first] * v[e];
          return g;
        };
        // The analytic block, spread over w (zero for a linear piece).
        std::vector<double> H(size_t(n) * n, 0.0);
        if (f.vars > 0) {
          std::vector<int> vars(f.vars);
          std::vector<double> block(size_t(f.vars) * f.vars);
          f.variables(s, vars.data());
          f.hessian(w.data(), s, lam.data(), block.data());
          for (int a = 0; a < f.vars; ++a)
            for (int b = 0; b < f.vars; ++b)
              H[size_t(vars[a]) * n + vars[b]] += block[size_t(a) * f.vars + b];
        }
        for (int j = 0; j < n; ++j) {
          const double h = 1e-6 * std::max(1.0, std::abs(w[j])), keep = w[j];
          w[j] = keep + h;
          const auto gp = grad(w);
          w[j] = keep - h;
          const auto gm = grad(w);
          w[j] = keep;
          for (int i = 0; i < n; ++i) {
            const double fd = (gp[i] - gm[i]) / (2 * h);
            ASSERT_NEAR(H[size_t(i) * n + j], fd, 1e-5 * std::max(1.0, std::abs(fd)))
                << "stage " << s << " entry " << i << "," << j;
            nonzero += std::abs(fd) > 1e-6;
          }
        }
      }
      if (f.vars > 0) {
        EXPECT_GT(nonzero, f.stages) << "a curved piece";
      } else {
        EXPECT_EQ(nonzero, 0) << "a linear piece";
      }
    }
  }
}

TEST(ConstraintPieces, RowBlocksTileTheConstraintsInTheirOrder) {
  const JumpProblem p = MakeProblem();
  const int N = p.knots();
  std::vector<int> owner(p.num_constraints(), -1);
  const RowBlock blocks[] = {p.dynamics_rows(), p.friction_rows(), p.reach_rows(), p.event_rows()};
  for (int b = 0; b < 4; ++b)
    for (int s = 0; s < blocks[b].stages; ++s)
      for (int i = 0; i < blocks[b].per_stage; ++i) {
        const int r = blocks[b].row(s, i);
        ASSERT_GE(r, 0);
        ASSERT_LT(r, p.num_constraints());
        EXPECT_EQ(owner[r], -1) << "row " << r << " owned twice";
        owner[r] = b;
      }
  for (int r = 0; r < p.num_constraints(); ++r) EXPECT_GE(owner[r], 0) << "row " << r;
  // Per interval its 6 dynamics then its 4 friction rows; then reach; then the events.
  EXPECT_EQ(p.dynamics_row(1), 10);
  EXPECT_EQ(p.friction_rows().row(0), 6);
  EXPECT_EQ(p.reach_rows().first, 10 * (N - 1));
  EXPECT_EQ(p.event_row(), 14 * (N - 1));
  EXPECT_EQ(p.event_row(EventConstraint::kClearTarget), p.num_constraints() - 1);
  // The Jacobian's rows: each piece's entries land in its own rows.
  for (int e = 0; e < p.jacobian_nnz(); ++e) ASSERT_GE(owner[p.jacobian_rows()[e]], 0);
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
