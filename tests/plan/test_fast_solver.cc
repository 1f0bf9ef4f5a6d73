// FastSolver (plan/fast_solver.h) against IPOPT, the reference: same optima on a sample of the
// paper grid and from measured (re-set) starts, every fast plan passes the independent check
// without the fallback, multipliers satisfy the KKT
// conditions, warm starts converge in a few iterations, bad input and impossible requests end
// with a clear status, and a solve does not touch the heap.
//
// Allocations are counted by tests/alloc_counter.h (malloc & co. replaced in this executable).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "../alloc_counter.h"
#include "../test_setup.h"
#include "bbq/plan/fast_solver.h"
#include "bbq/plan/ipopt_solver.h"
#include "bbq/plan/planner.h"

namespace bbq {
namespace {

// Case i of the paper grid with n values per axis (bbq bench planner's axes, plain order).
JumpRequest GridCase(int i, int n) {
  auto at = [n](double lo, double hi, int k) { return lo + (hi - lo) * k / (n - 1); };
  JumpRequest r;
  r.ball_x = at(0.0, 0.5, i / (n * n * n) % n);
  r.ball_z = at(1.5, 2.0, i / (n * n) % n);
  r.target_x = at(0.5, 1.5, i / n % n);
  r.target_z = at(0.0, 0.5, i % n);
  return r;
}

PlannerSetup WithSolver(const char* solver) {
  PlannerSetup s = testing::AliengoPlannerSetup();
  s.planner.solver = solver;
  // These tests compare optima, not speed: a CPU-time limit that a Debug+sanitizer build can
  // hit would turn a slow fast-solver attempt into an IPOPT fallback.
  s.planner.max_cpu_s = testing::kNoTimeLimit;
  s.planner.keep_clear = false;  // the paper's NLP (the keep-clear rule: test_keep_clear.cc)
  return s;
}

TEST(FastSolver, SameOptimumAsIpoptAndPassesTheIndependentCheckOnAGridSample) {
  JumpPlanner fast(WithSolver("fast")), ipopt(WithSolver("ipopt"));
  constexpr int kPerAxis = 10, kCases = 10000, kSample = 30;
  int compared = 0;
  for (int s = 0; s < kSample; ++s) {
    const int i = (s * 337 + 11) % kCases;  // spread over all four axes
    const JumpRequest req = GridCase(i, kPerAxis);
    const Plan pf = fast.Solve(req);
    ASSERT_EQ(pf.status, PlanStatus::kSolved) << "case " << i << ": " << pf.message;
    EXPECT_EQ(pf.solver, "fast") << "case " << i << " needed the IPOPT fallback";
    EXPECT_TRUE(VerifyPlan(fast.problem(), testing::Aliengo(), const_cast<Plan*>(&pf)));
    EXPECT_LE(pf.max_violation, 1e-6);
    EXPECT_LE(pf.landing_error, 1e-3);
    const Plan pi = ipopt.Solve(req);
    if (pi.status != PlanStatus::kSolved) continue;
    ++compared;
    // The same local optimum, or a better one.
    EXPECT_LE(pf.cost, pi.cost * (1.0 + 1e-6) + 1e-9)
        << "case " << i << ": fast " << pf.cost << " vs IPOPT " << pi.cost;
    if (std::abs(pf.cost - pi.cost) <= 1e-6 * std::abs(pi.cost)) {
      EXPECT_NEAR(pf.t_takeoff, pi.t_takeoff, 1e-4) << "case " << i;
      EXPECT_NEAR(pf.t_hit, pi.t_hit, 1e-4) << "case " << i;
    }
  }
  EXPECT_GE(compared, kSample - 1);
}

// A start state [x, z, θ, ẋ, ż, θ̇] and stance feet x (W) as the closed loop measures them at
// the ball's release (JumpPlanner::Solve(request, start)), instead of the configured crouch.
struct MeasuredStart {
  const char* name;
  double x[6];
  double foot_front_x, foot_rear_x;
};

TEST(FastSolver, SolvesMeasuredStartsAloneToIpoptsOptimum) {
  // The planners are built on the configured crouch and then re-started, as in bbq sim; the
  // fast solver must plan from the start it is given (it once kept the crouch's X_0 bounds and
  // every such plan failed the independent check, falling back to IPOPT).
  const PlannerSetup setup = WithSolver("fast");
  const PlanStart crouched = CrouchedStartOf(setup);
  const double z0 = crouched.state[1];
  const double ff = crouched.foot_front_x, fr = crouched.foot_rear_x;
  const MeasuredStart starts[] = {
      // The showcase episode's measured start (bbq sim --ball 0,1.56 --target 1.0,0).
      {"showcase", {-0.00571, 0.26480, 0.002886, -0.02757, 0.007519, -0.007787}, 0.23710, -0.24421},
      {"velocities", {0.0, z0, 0.0, 0.03, -0.01, 0.02}, ff, fr},
      {"feet +4/-3 mm", {0.0, z0, 0.0, 0.0, 0.0, 0.0}, ff + 0.004, fr - 0.003},
      {"feet -5/+2 mm", {0.002, z0, -0.003, 0.0, 0.0, 0.0}, ff - 0.005, fr + 0.002},
      {"crouch +1 cm", {0.0, z0 + 0.01, 0.0, -0.02, 0.005, 0.0}, ff, fr},
      {"crouch -1 cm", {-0.004, z0 - 0.01, 0.004, 0.0, -0.005, -0.01}, ff - 0.003, fr - 0.003},
  };
  // The paper's Table I (config/cases/paper_table1.csv): ball released at rest at z = 1.56 m.
  const double table1[][2] = {{0.0, 0.5},  {0.0, 0.75}, {0.0, 1.0}, {0.25, 1.0},
                              {0.25, 1.5}, {0.4, 1.5},  {0.4, 2.0}};
  JumpPlanner fast(setup), ipopt(WithSolver("ipopt"));
  int compared = 0;
  for (const MeasuredStart& st : starts) {
    const Vector6d x0 = Eigen::Map<const Vector6d>(st.x);
    PlanStart start;
    start.state = x0;
    start.foot_front_x = st.foot_front_x;
    start.foot_rear_x = st.foot_rear_x;
    for (const auto& c : table1) {
      JumpRequest req;
      req.ball_x = c[0];
      req.ball_z = 1.56;
      req.target_x = c[1];
      req.target_z = 0.0;
      const std::string what = std::string(st.name) + ", ball x " + std::to_string(c[0]) +
                               ", target " + std::to_string(c[1]);
      const Plan pf = fast.Solve(req, start);
      ASSERT_EQ(pf.status, PlanStatus::kSolved) << what << ": " << pf.message;
      EXPECT_EQ(pf.solver, "fast") << what << ": needed the IPOPT fallback";
      EXPECT_EQ(pf.attempts, 1) << what;
      EXPECT_LE(pf.max_violation, 1e-6) << what;
      // The plan starts where the robot is, not at the configured crouch.
      EXPECT_LE((pf.states[0] - x0).cwiseAbs().maxCoeff(), 1e-12) << what;
      const Plan pi = ipopt.Solve(req, start);
      ASSERT_EQ(pi.status, PlanStatus::kSolved) << what << ": " << pi.message;
      EXPECT_NEAR(pf.cost, pi.cost, 1e-6 * pi.cost) << what;
      EXPECT_NEAR(pf.t_takeoff, pi.t_takeoff, 1e-4) << what;
      EXPECT_NEAR(pf.t_hit, pi.t_hit, 1e-4) << what;
      ++compared;
    }
  }
  EXPECT_EQ(compared, 42);
  // A solve without a start is from the configured crouch again: no start stays behind.
  JumpRequest showcase;
  const Plan back = fast.Solve(showcase);
  ASSERT_EQ(back.status, PlanStatus::kSolved) << back.message;
  EXPECT_EQ(back.states[0](1), z0);
  EXPECT_EQ(back.states[0](0), 0.0);
}

TEST(FastSolver, MultipliersSatisfyTheKktConditions) {
  const JumpProblem problem(MakeProblemData(testing::UnlimitedPlannerSetup()));
  JumpProblem p = problem;
  p.SetRequest(GridCase(4321, 10));
  FastSolver solver(p, testing::UnlimitedPlannerParams());
  std::vector<double> w(p.num_variables());
  p.PaperGuess(w.data());
  NlpStart start;
  start.w = w.data();
  const NlpResult r = solver.Solve(p, start, false);
  ASSERT_EQ(r.status, NlpResult::Status::kConverged) << r.message;
  // ∇f + Jᵀλ − z_lo + z_hi = 0 on every free variable, independently of the solver's algebra.
  const int n = p.num_variables();
  std::vector<double> g(n), jv(p.jacobian_nnz()), lo(n), hi(n), glo(p.num_constraints()),
      ghi(p.num_constraints()), gval(p.num_constraints());
  p.Bounds(lo.data(), hi.data(), glo.data(), ghi.data());
  p.CostGradient(r.w.data(), g.data());
  p.JacobianValues(r.w.data(), jv.data());
  for (int e = 0; e < p.jacobian_nnz(); ++e)
    g[p.jacobian_cols()[e]] += r.lambda[p.jacobian_rows()[e]] * jv[e];
  double stat = 0.0, scale = 1.0;
  for (int i = 0; i < n; ++i) {
    if (lo[i] == hi[i]) continue;
    stat = std::max(stat, std::abs(g[i] - r.z_lo[i] + r.z_hi[i]));
    scale = std::max(scale, std::abs(r.z_lo[i]) + std::abs(r.z_hi[i]));
  }
  EXPECT_LE(stat, 1e-6 * scale);
  // Sign conventions as IPOPT's: λ ≥ 0 on rows at their upper bound, ≤ 0 at the lower one.
  p.Constraints(r.w.data(), gval.data());
  int active = 0;
  for (int row = 0; row < p.num_constraints(); ++row) {
    if (glo[row] == ghi[row]) continue;
    if (gval[row] > ghi[row] - 1e-7) {
      EXPECT_GE(r.lambda[row], -1e-6) << "row " << row;
      ++active;
    }
    if (gval[row] < glo[row] + 1e-7) {
      EXPECT_LE(r.lambda[row], 1e-6) << "row " << row;
      ++active;
    }
  }
  EXPECT_GT(active, 0);
  EXPECT_NEAR(r.cost, p.Cost(r.w.data()), 1e-12 * std::abs(r.cost));
}

TEST(FastSolver, WarmStartFromAGridNeighbourConvergesInAFewIterations) {
  JumpPlanner planner(WithSolver("fast"));
  int checked = 0;
  for (int i : {123, 2345, 5678, 8765}) {
    const Plan a = planner.Solve(GridCase(i, 10));
    ASSERT_EQ(a.status, PlanStatus::kSolved) << a.message;
    const JumpRequest next = GridCase(i + 1, 10);  // one step in target z
    const Plan warm = planner.SolveWarm(next, a);
    const Plan cold = planner.Solve(next);
    ASSERT_EQ(warm.status, PlanStatus::kSolved) << warm.message;
    ASSERT_EQ(cold.status, PlanStatus::kSolved) << cold.message;
    EXPECT_EQ(warm.solver, "fast");
    EXPECT_EQ(warm.attempts, 1) << "case " << i + 1 << ": warm start failed, fell back";
    EXPECT_LE(warm.iterations, 10) << "case " << i + 1;
    EXPECT_LT(warm.iterations, cold.iterations) << "case " << i + 1;
    EXPECT_NEAR(warm.cost, cold.cost, 1e-6 * cold.cost) << "case " << i + 1;
    ++checked;
  }
  EXPECT_EQ(checked, 4);
}

TEST(FastSolver, BadInputEndsWithAClearStatus) {
  JumpProblem p(MakeProblemData(testing::UnlimitedPlannerSetup()));
  p.SetRequest(GridCase(0, 10));
  FastSolver solver(p, testing::UnlimitedPlannerParams());
  NlpStart none;
  NlpResult r = solver.Solve(p, none, false);
  EXPECT_EQ(r.status, NlpResult::Status::kError);
  EXPECT_NE(r.message.find("initial guess"), std::string::npos) << r.message;

  std::vector<double> w(p.num_variables());
  p.PaperGuess(w.data());
  w[p.U(3)] = std::numeric_limits<double>::quiet_NaN();
  NlpStart start;
  start.w = w.data();
  r = solver.Solve(p, start, false);
  EXPECT_EQ(r.status, NlpResult::Status::kError);
  EXPECT_NE(r.message.find("finite"), std::string::npos) << r.message;

  // A problem of another structure (more knots) is refused, not misread.
  PlannerSetup other = testing::AliengoPlannerSetup();
  other.planner.knots = 25;
  JumpProblem q(MakeProblemData(other));
  std::vector<double> wq(q.num_variables());
  q.PaperGuess(wq.data());
  start.w = wq.data();
  r = solver.Solve(q, start, false);
  EXPECT_EQ(r.status, NlpResult::Status::kError);
  EXPECT_NE(r.message.find("structure"), std::string::npos) << r.message;
}

// A cold fast solve from the paper's guess of a grid case sent to an unreachable target.
NlpResult UnreachableColdSolve(const PlannerParams& params) {
  JumpProblem p(MakeProblemData(testing::UnlimitedPlannerSetup()));
  JumpRequest req = GridCase(0, 10);
  req.target_x = 40.0;  // needs a ball speed the bounded take-off cannot give
  p.SetRequest(req);
  FastSolver solver(p, params);
  std::vector<double> w(p.num_variables());
  p.PaperGuess(w.data());
  NlpStart start;
  start.w = w.data();
  return solver.Solve(p, start, false);
}

TEST(FastSolver, ImpossibleTargetStopsAtTheLimitsWithAStatus) {
  PlannerParams params;
  params.max_iterations = 60;
  const NlpResult r = UnreachableColdSolve(params);
  EXPECT_NE(r.status, NlpResult::Status::kConverged);
  EXPECT_FALSE(r.message.empty());
  EXPECT_LE(r.iterations, params.max_iterations);
  // And through the planner (fast, then the IPOPT fallback): a result, not a crash.
  JumpRequest req = GridCase(0, 10);
  req.target_x = 40.0;
  JumpPlanner planner(WithSolver("fast"));
  const Plan plan = planner.Solve(req);
  EXPECT_NE(plan.status, PlanStatus::kSolved);
  EXPECT_FALSE(plan.message.empty());
  // Invalid requests are refused before any solver runs.
  req.ball_z = std::nan("");
  const Plan bad = planner.Solve(req);
  EXPECT_EQ(bad.status, PlanStatus::kFailed);
  EXPECT_NE(bad.message.find("ball_z"), std::string::npos) << bad.message;
}

TEST(FastSolver, CpuTimeLimitIsHonoured) {
  // A feasible request that converges without a limit, with a limit (1 µs of CPU) below what
  // even the initialisation costs: the solve must end with the time-limit status itself.
  JumpProblem p(MakeProblemData(testing::UnlimitedPlannerSetup()));
  p.SetRequest(GridCase(4321, 10));
  std::vector<double> w(p.num_variables());
  p.PaperGuess(w.data());
  NlpStart start;
  start.w = w.data();
  const NlpResult unlimited =
      FastSolver(p, testing::UnlimitedPlannerParams()).Solve(p, start, false);
  ASSERT_EQ(unlimited.status, NlpResult::Status::kConverged) << unlimited.message;
  ASSERT_GT(unlimited.iterations, 1);
  PlannerParams params = testing::UnlimitedPlannerParams();
  params.max_cpu_s = 1e-6;
  params.max_iterations = 100000;
  const NlpResult r = FastSolver(p, params).Solve(p, start, false);
  EXPECT_EQ(r.status, NlpResult::Status::kTimeLimit) << r.message;
  EXPECT_EQ(r.message, "CPU-time limit");
  EXPECT_LT(r.iterations, unlimited.iterations);
}

TEST(FastSolver, SolveDoesNotAllocate) {
  alloc_counter::Start();
  alloc_counter::g_sink = new int[10];  // the counter sees operator new in this executable
  const long seen = alloc_counter::Stop();
  delete[] alloc_counter::g_sink;
  ASSERT_GE(seen, 1);
  JumpProblem p(MakeProblemData(testing::UnlimitedPlannerSetup()));
  FastSolver solver(p, testing::UnlimitedPlannerParams());
  std::vector<double> w(p.num_variables());
  NlpResult result, previous;
  NlpStart start;
  start.w = w.data();
  p.SetRequest(GridCase(100, 10));
  p.PaperGuess(w.data());
  solver.Solve(p, start, false, &previous);  // sizes the result vectors
  ASSERT_EQ(previous.status, NlpResult::Status::kConverged) << previous.message;
  solver.Solve(p, start, false, &result);
  int iterations = 0;
  for (int i : {101, 102, 111, 1100}) {
    p.SetRequest(GridCase(i, 10));
    p.PaperGuess(w.data());
    alloc_counter::Start();
    solver.Solve(p, start, false, &result);
    NlpStart warm;
    warm.w = previous.w.data();
    warm.lambda = previous.lambda.data();
    warm.z_lo = previous.z_lo.data();
    warm.z_hi = previous.z_hi.data();
    solver.Solve(p, warm, true, &previous);
    EXPECT_EQ(alloc_counter::Stop(), 0) << "case " << i;
    EXPECT_EQ(result.status, NlpResult::Status::kConverged) << result.message;
    EXPECT_EQ(previous.status, NlpResult::Status::kConverged) << previous.message;
    iterations += result.iterations + previous.iterations;
  }
  EXPECT_GT(iterations, 8);  // real solves ran inside the counted region
}

}  // namespace
}  // namespace bbq
