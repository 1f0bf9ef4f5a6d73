// DenseQpSolver against IPOPT on random strictly convex QPs, warm start, and bad inputs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>

#include "bbq/qp/dense_qp_solver.h"
#include "bbq/qp/ipopt_qp.h"

namespace bbq::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct RandomQp {
  Eigen::MatrixXd H, C;
  Eigen::VectorXd g, l, u;
};

// Strictly convex (H = MᵀM + δI), feasible by construction (bounds around C z_feas), with a
// gradient large enough that the unconstrained minimum violates many rows; a few rows are
// equalities, some one-sided, some free on both sides.
RandomQp MakeRandomQp(int n, int m, int num_eq, std::mt19937& rng) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  auto randn = [&](int r, int c) {
    Eigen::MatrixXd X(r, c);
    for (int j = 0; j < c; ++j)
      for (int i = 0; i < r; ++i) X(i, j) = normal(rng);
    return X;
  };
  RandomQp qp;
  const Eigen::MatrixXd M = randn(n, n);
  qp.H = M.transpose() * M / n + 0.1 * Eigen::MatrixXd::Identity(n, n);
  qp.g = 5.0 * randn(n, 1);
  qp.C = randn(m, n);
  const Eigen::VectorXd z_feas = randn(n, 1) * 0.3;
  const Eigen::VectorXd c = qp.C * z_feas;
  qp.l.resize(m);
  qp.u.resize(m);
  for (int i = 0; i < m; ++i) {
    if (i < num_eq) {
      qp.l(i) = qp.u(i) = c(i);
      continue;
    }
    const double kind = unit(rng);
    qp.l(i) = c(i) - unit(rng);
    qp.u(i) = c(i) + unit(rng);
    if (kind < 0.25)
      qp.l(i) = -kInf;
    else if (kind < 0.5)
      qp.u(i) = kInf;
    else if (kind < 0.55)
      qp.l(i) = -kInf, qp.u(i) = kInf;
  }
  return qp;
}

double Objective(const RandomQp& qp, const Eigen::VectorXd& z) {
  return 0.5 * z.dot(qp.H * z) + qp.g.dot(z);
}

TEST(DenseQpSolver, MatchesIpoptOnRandomQps) {
  std::mt19937 rng(7);
  IpoptQpReference ipopt;
  DenseQpSolver solver(60, 150);
  int total_active = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const int n = 10 + 2 * trial;
    const int m = 2 * n + trial;
    const RandomQp qp = MakeRandomQp(n, m, trial % 4, rng);
    const QpInfo info = solver.Solve(qp.H, qp.g, qp.C, qp.l, qp.u);
    ASSERT_EQ(info.status, QpStatus::kSolved) << "trial " << trial;
    EXPECT_LE(info.kkt_residual, 1e-8) << "trial " << trial;
    const IpoptQpResult ref = ipopt.Solve(qp.H, qp.g, qp.C, qp.l, qp.u);
    ASSERT_TRUE(ref.solved) << "trial " << trial << " IPOPT status " << ref.status;
    const Eigen::VectorXd z = solver.solution();
    EXPECT_LE((z - ref.z).lpNorm<Eigen::Infinity>(), 1e-6) << "trial " << trial;
    EXPECT_LE(info.objective, ref.objective + 1e-9 * (1.0 + std::abs(ref.objective)));
    EXPECT_NEAR(info.objective, Objective(qp, z), 1e-9 * (1.0 + std::abs(info.objective)));
    total_active += info.active_constraints;
    EXPECT_GT(info.active_constraints, 0) << "trial " << trial << ": nothing to test";
  }
  EXPECT_GT(total_active, 50);
}

TEST(DenseQpSolver, MultipliersSatisfyKktByHand) {
  // min ½‖z‖² − (3, 1)ᵀz  s.t.  z_0 + z_1 ≤ 1,  z_1 ≥ 0.5 (equality-free, two active).
  Eigen::MatrixXd H = Eigen::MatrixXd::Identity(2, 2);
  Eigen::VectorXd g(2);
  g << -3.0, -1.0;
  Eigen::MatrixXd C(2, 2);
  C << 1.0, 1.0, 0.0, 1.0;
  Eigen::VectorXd l(2), u(2);
  l << -kInf, 0.5;
  u << 1.0, kInf;
  DenseQpSolver solver(2, 2);
  const QpInfo info = solver.Solve(H, g, C, l, u);
  ASSERT_EQ(info.status, QpStatus::kSolved);
  // Solution on both constraints: z = (0.5, 0.5); H z + g = (−2.5, −0.5) = Cᵀλ
  // with λ_0 = −2.5 (upper bound active), λ_1 = 2.0 (lower bound active).
  EXPECT_NEAR(solver.solution()(0), 0.5, 1e-14);
  EXPECT_NEAR(solver.solution()(1), 0.5, 1e-14);
  EXPECT_NEAR(solver.multipliers()(0), -2.5, 1e-13);
  EXPECT_NEAR(solver.multipliers()(1), 2.0, 1e-13);
  EXPECT_EQ(info.active_constraints, 2);
  ASSERT_EQ(solver.active_set().size(), 2u);
}

TEST(DenseQpSolver, WarmStartSameSolutionFewerIterations) {
  std::mt19937 rng(11);
  DenseQpSolver cold(50, 120), warm(50, 120);
  std::normal_distribution<double> normal;
  int cold_iterations = 0, warm_iterations = 0;
  for (int trial = 0; trial < 10; ++trial) {
    RandomQp qp = MakeRandomQp(40, 100, 2, rng);
    ASSERT_EQ(warm.Solve(qp.H, qp.g, qp.C, qp.l, qp.u).status, QpStatus::kSolved);
    // A nearby QP (as at the next MPC tick): perturbed gradient.
    for (int i = 0; i < qp.g.size(); ++i) qp.g(i) += 0.01 * normal(rng);
    const QpInfo ic = cold.Solve(qp.H, qp.g, qp.C, qp.l, qp.u);
    const QpInfo iw = warm.Solve(qp.H, qp.g, qp.C, qp.l, qp.u, /*warm_start=*/true);
    ASSERT_EQ(ic.status, QpStatus::kSolved);
    ASSERT_EQ(iw.status, QpStatus::kSolved);
    EXPECT_GT(iw.warm_start_additions, 0);
    EXPECT_LE((cold.solution() - warm.solution()).lpNorm<Eigen::Infinity>(), 1e-9);
    EXPECT_LE(iw.kkt_residual, 1e-8);
    EXPECT_LT(iw.iterations, ic.iterations) << "trial " << trial;
    cold_iterations += ic.iterations;
    warm_iterations += iw.iterations;
  }
  EXPECT_LT(warm_iterations * 3, cold_iterations);
}

TEST(DenseQpSolver, WarmStartFromWrongGuessStillOptimal) {
  std::mt19937 rng(5);
  const RandomQp qp = MakeRandomQp(30, 80, 1, rng);
  DenseQpSolver ref(30, 80), solver(30, 80);
  ASSERT_EQ(ref.Solve(qp.H, qp.g, qp.C, qp.l, qp.u).status, QpStatus::kSolved);
  // Every finite side of the first 30 rows as a guess: mostly wrong, partly contradictory.
  std::vector<int> guess;
  for (int i = 1; i < 30; ++i) guess.push_back(std::isfinite(qp.l(i)) ? i + 1 : -(i + 1));
  solver.SetActiveSetGuess(guess);
  const QpInfo info = solver.Solve(qp.H, qp.g, qp.C, qp.l, qp.u, true);
  ASSERT_EQ(info.status, QpStatus::kSolved);
  EXPECT_LE((ref.solution() - solver.solution()).lpNorm<Eigen::Infinity>(), 1e-9);
}

TEST(DenseQpSolver, SparseRowsGiveTheSameSolution) {
  std::mt19937 rng(13);
  RandomQp qp = MakeRandomQp(25, 60, 2, rng);
  // Sparsify C: keep ~20 % of the entries (every row keeps at least one).
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int i = 0; i < qp.C.rows(); ++i)
    for (int j = 1; j < qp.C.cols(); ++j)
      if (unit(rng) > 0.2) qp.C(i, j) = 0.0;
  // New bounds around z = 0, so that the sparsified rows stay feasible.
  for (int i = 0; i < qp.C.rows(); ++i) {
    if (qp.l(i) == qp.u(i)) {
      qp.l(i) = qp.u(i) = 0.0;
    } else {
      qp.l(i) = std::min(qp.l(i), -0.1);
      qp.u(i) = std::max(qp.u(i), 0.1);
    }
  }
  std::vector<int> row_start{0}, col;
  std::vector<double> value;
  for (int i = 0; i < qp.C.rows(); ++i) {
    for (int j = 0; j < qp.C.cols(); ++j) {
      if (qp.C(i, j) == 0.0) continue;
      col.push_back(j);
      value.push_back(qp.C(i, j));
    }
    row_start.push_back(int(col.size()));
  }
  const SparseRows rows{int(qp.C.rows()), int(qp.C.cols()), row_start.data(), col.data(),
                        value.data()};
  DenseQpSolver dense(25, 60), sparse(25, 60);
  const QpInfo a = dense.Solve(qp.H, qp.g, qp.C, qp.l, qp.u);
  const QpInfo b = sparse.Solve(qp.H, qp.g, rows, qp.l, qp.u);
  ASSERT_EQ(a.status, QpStatus::kSolved);
  ASSERT_EQ(b.status, QpStatus::kSolved);
  EXPECT_GT(a.active_constraints, 0);
  EXPECT_LE((dense.solution() - sparse.solution()).lpNorm<Eigen::Infinity>(), 1e-12);
  // Malformed structure is a caller bug.
  std::swap(col[0], col[1]);
  if (row_start[1] >= 2) {
    EXPECT_THROW(sparse.Solve(qp.H, qp.g, rows, qp.l, qp.u), std::invalid_argument);
  }
  std::swap(col[0], col[1]);
  col[0] = 99;
  EXPECT_THROW(sparse.Solve(qp.H, qp.g, rows, qp.l, qp.u), std::invalid_argument);
  col[0] = 0;
  value[0] = std::nan("");
  EXPECT_EQ(sparse.Solve(qp.H, qp.g, rows, qp.l, qp.u).status, QpStatus::kInvalidInput);
}

TEST(DenseQpSolver, DuplicatedRowsGiveTheSameSolution) {
  // Every row twice (and once more scaled by 2): linearly dependent candidates all the way.
  std::mt19937 rng(17);
  const RandomQp qp = MakeRandomQp(20, 40, 0, rng);
  RandomQp dup = qp;
  const int m = int(qp.C.rows());
  dup.C.resize(3 * m, qp.C.cols());
  dup.C << qp.C, qp.C, 2.0 * qp.C;
  dup.l.resize(3 * m);
  dup.u.resize(3 * m);
  dup.l << qp.l, qp.l, 2.0 * qp.l;
  dup.u << qp.u, qp.u, 2.0 * qp.u;
  DenseQpSolver a(20, 40), b(20, 120);
  const QpInfo ia = a.Solve(qp.H, qp.g, qp.C, qp.l, qp.u);
  const QpInfo ib = b.Solve(dup.H, dup.g, dup.C, dup.l, dup.u);
  ASSERT_EQ(ia.status, QpStatus::kSolved);
  ASSERT_EQ(ib.status, QpStatus::kSolved);
  EXPECT_GT(ia.active_constraints, 0);
  EXPECT_LE((a.solution() - b.solution()).lpNorm<Eigen::Infinity>(), 1e-9);
  EXPECT_LE(ib.kkt_residual, 1e-8);
}

TEST(DenseQpSolver, VertexWithMoreActiveRowsThanVariables) {
  // min ½‖z − (5, 5, 5)‖²  s.t.  z_i ≤ 1,  z_0 + z_1 + z_2 ≤ 3,  z_0 − z_1 ≥ 0: all five rows
  // hold with equality at the solution (1, 1, 1), in three dimensions.
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd g = Eigen::VectorXd::Constant(3, -5.0);
  Eigen::MatrixXd C(5, 3);
  C << 1, 1, 1, 1, 0, 0, 0, 1, 0, 0, 0, 1, 1, -1, 0;
  Eigen::VectorXd l(5), u(5);
  l << -kInf, -kInf, -kInf, -kInf, 0.0;
  u << 3.0, 1.0, 1.0, 1.0, kInf;
  DenseQpSolver solver(3, 5);
  const QpInfo info = solver.Solve(H, g, C, l, u);
  ASSERT_EQ(info.status, QpStatus::kSolved);
  EXPECT_LE((solver.solution() - Eigen::Vector3d::Ones()).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE(info.active_constraints, 3);
  EXPECT_LE(info.kkt_residual, 1e-12);
}

TEST(DenseQpSolver, InfeasibleIsReported) {
  DenseQpSolver solver(3, 4);
  const Eigen::MatrixXd H = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd g = Eigen::VectorXd::Zero(3);
  // z_0 + z_1 ≥ 2, z_0 ≤ 0.5, z_1 ≤ 0.5.
  Eigen::MatrixXd C(3, 3);
  C << 1, 1, 0, 1, 0, 0, 0, 1, 0;
  Eigen::VectorXd l(3), u(3);
  l << 2.0, -kInf, -kInf;
  u << kInf, 0.5, 0.5;
  EXPECT_EQ(solver.Solve(H, g, C, l, u).status, QpStatus::kInfeasible);
  // Inconsistent equalities: z_2 = 1 twice written as z_2 = 1 and 2 z_2 = 3.
  Eigen::MatrixXd Ce(2, 3);
  Ce << 0, 0, 1, 0, 0, 2;
  Eigen::VectorXd le(2);
  le << 1.0, 3.0;
  EXPECT_EQ(solver.Solve(H, g, Ce, le, le).status, QpStatus::kInfeasible);
  // Consistent but redundant equalities are fine.
  le << 1.0, 2.0;
  const QpInfo redundant = solver.Solve(H, g, Ce, le, le);
  EXPECT_EQ(redundant.status, QpStatus::kSolved);
  EXPECT_NEAR(solver.solution()(2), 1.0, 1e-12);
  // l > u.
  Eigen::VectorXd lo(1), hi(1);
  lo << 1.0;
  hi << 0.0;
  EXPECT_EQ(solver.Solve(H, g, C.topRows(1), lo, hi).status, QpStatus::kInfeasible);
  // A zero row whose bounds exclude 0.
  EXPECT_EQ(solver.Solve(H, g, Eigen::MatrixXd::Zero(1, 3), hi + lo, hi + 2 * lo).status,
            QpStatus::kInfeasible);
}

TEST(DenseQpSolver, IllPosedInputsGiveStatus) {
  DenseQpSolver solver(2, 1);
  Eigen::MatrixXd C(1, 2);
  C << 1.0, 0.0;
  Eigen::VectorXd l(1), u(1), g = Eigen::VectorXd::Ones(2);
  l << -1.0;
  u << 1.0;
  Eigen::MatrixXd indefinite(2, 2);
  indefinite << 1.0, 0.0, 0.0, -1.0;
  EXPECT_EQ(solver.Solve(indefinite, g, C, l, u).status, QpStatus::kNotConvex);
  Eigen::MatrixXd singular(2, 2);
  singular << 1.0, 1.0, 1.0, 1.0;
  EXPECT_EQ(solver.Solve(singular, g, C, l, u).status, QpStatus::kNotConvex);
  Eigen::MatrixXd bad = Eigen::MatrixXd::Identity(2, 2);
  bad(1, 0) = std::nan("");
  EXPECT_EQ(solver.Solve(bad, g, C, l, u).status, QpStatus::kInvalidInput);
  Eigen::VectorXd lnan = l;
  lnan(0) = std::nan("");
  const QpInfo info = solver.Solve(Eigen::MatrixXd::Identity(2, 2), g, C, lnan, u);
  EXPECT_EQ(info.status, QpStatus::kInvalidInput);
  EXPECT_FALSE(std::isfinite(info.kkt_residual));
  EXPECT_STREQ(ToString(info.status), "invalid_input");
  // Caller bugs (sizes) throw.
  EXPECT_THROW(solver.Solve(Eigen::MatrixXd::Identity(3, 3), Eigen::VectorXd::Ones(3),
                            Eigen::MatrixXd::Zero(1, 3), l, u),
               std::invalid_argument);
  EXPECT_THROW(solver.Solve(Eigen::MatrixXd::Identity(2, 2), Eigen::VectorXd::Ones(3), C, l, u),
               std::invalid_argument);
  EXPECT_THROW(DenseQpSolver(0, 1), std::invalid_argument);
}

TEST(DenseQpSolver, IterationLimitIsReported) {
  std::mt19937 rng(3);
  const RandomQp qp = MakeRandomQp(30, 80, 0, rng);
  QpSettings settings;
  settings.max_iterations = 2;
  DenseQpSolver solver(30, 80, settings);
  const QpInfo info = solver.Solve(qp.H, qp.g, qp.C, qp.l, qp.u);
  EXPECT_EQ(info.status, QpStatus::kMaxIterations);
  EXPECT_EQ(info.iterations, 2);
  EXPECT_GT(info.primal_infeasibility, settings.primal_tolerance);
}

TEST(DenseQpSolver, UnconstrainedAndEqualityOnly) {
  std::mt19937 rng(2);
  const RandomQp qp = MakeRandomQp(8, 3, 3, rng);  // three equalities only
  DenseQpSolver solver(8, 3);
  const QpInfo info = solver.Solve(qp.H, qp.g, qp.C, qp.l, qp.u);
  ASSERT_EQ(info.status, QpStatus::kSolved);
  // KKT system solved directly.
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(11, 11);
  K.topLeftCorner(8, 8) = qp.H;
  K.topRightCorner(8, 3) = qp.C.transpose();
  K.bottomLeftCorner(3, 8) = qp.C;
  Eigen::VectorXd rhs(11);
  rhs << -qp.g, qp.l;
  const Eigen::VectorXd sol = K.fullPivLu().solve(rhs);
  EXPECT_LE((solver.solution() - sol.head(8)).lpNorm<Eigen::Infinity>(), 1e-10);
  EXPECT_LE((solver.multipliers() + sol.tail(3)).lpNorm<Eigen::Infinity>(), 1e-9);

  const QpInfo free_info =
      solver.Solve(qp.H, qp.g, Eigen::MatrixXd::Zero(0, 8), Eigen::VectorXd(0), Eigen::VectorXd(0));
  ASSERT_EQ(free_info.status, QpStatus::kSolved);
  EXPECT_LE((qp.H * solver.solution() + qp.g).lpNorm<Eigen::Infinity>(), 1e-10);
}

}  // namespace
}  // namespace bbq::qp
