// The planner's cheap necessary conditions (plan/prechecks.h), the release check
// (ValidateRequest with the setup), the per-request CPU budget and the fast solver's local
// infeasibility verdict. No test here depends on how fast the machine is: solves that must
// finish run with a budget far above any sanitised solve; the budget itself is tested with one
// far below a single iteration.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "../test_setup.h"
#include "bbq/plan/fast_solver.h"
#include "bbq/plan/planner.h"
#include "bbq/plan/prechecks.h"
#include "bbq/system/cases.h"

namespace bbq {
namespace {

JumpRequest Ball(double x, double z, double vx, double vz, double tx, double tz = 0.0) {
  JumpRequest r;
  r.ball_x = x, r.ball_z = z, r.ball_vx = vx, r.ball_vz = vz, r.target_x = tx, r.target_z = tz;
  return r;
}

// The paper grid of `bbq bench planner` (apps/bbq/cmd_bench.cc): 10 values per axis.
template <class F>
void ForEachGridCase(F f) {
  auto at = [](double lo, double hi, int i) { return lo + (hi - lo) * i / 9.0; };
  for (int a = 0; a < 10; ++a)
    for (int b = 0; b < 10; ++b)
      for (int c = 0; c < 10; ++c)
        for (int d = 0; d < 10; ++d)
          f(Ball(at(0.0, 0.5, a), at(1.5, 2.0, b), 0.0, 0.0, at(0.5, 1.5, c), at(0.0, 0.5, d)));
}

struct Refusal {
  const char* name;
  JumpRequest request;
  const char* reason;  // a phrase the message must contain
};

class PrecheckRefuses : public ::testing::TestWithParam<Refusal> {};

TEST_P(PrecheckRefuses, AsInfeasibleWithItsReasonBeforeAnySolver) {
  const Refusal& c = GetParam();
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  ASSERT_EQ(ValidateRequest(c.request, testing::UnlimitedPlannerSetup()),
            "");  // a valid request...
  const std::string why = InfeasibilityReason(planner.problem(), c.request);
  EXPECT_NE(why.find(c.reason), std::string::npos) << why;
  const Plan p = planner.Solve(c.request);  // ...that no jump can serve
  EXPECT_EQ(p.status, PlanStatus::kInfeasible) << p.message;
  EXPECT_NE(p.message.find(c.reason), std::string::npos) << p.message;
  EXPECT_EQ(p.attempts, 0);  // no solver ran
}

INSTANTIATE_TEST_SUITE_P(
    Classes, PrecheckRefuses,
    ::testing::Values(
        Refusal{"far", Ball(0.0, 1.56, 0.0, 0.0, 10.0), "target is too far: target_x = 10.00"},
        Refusal{"behind", Ball(0.0, 1.56, 0.0, 0.0, -10.0), "too far behind"},
        Refusal{"target_too_high", Ball(0.0, 1.56, 0.0, 0.0, 1.0, 6.0), "target is too high"},
        Refusal{"ball_too_high", Ball(0.0, 30.0, 0.0, 0.0, 1.0), "the ball is too high"},
        Refusal{"moving_away", Ball(0.0, 1.56, 8.0, 0.0, 1.0), "out of the trunk's reach"},
        Refusal{"coming_from_behind", Ball(-6.0, 1.56, 3.0, 0.0, 1.0), "out of the trunk's reach"},
        Refusal{"beside_falling", Ball(0.8, 0.3, 0.0, 0.0, 1.0), "falls below the lowest point"},
        Refusal{"thrown_down", Ball(0.0, 1.56, 0.0, -12.0, 1.0), "falls below the lowest point"}),
    [](const auto& param_info) { return std::string(param_info.param.name); });

TEST(Prechecks, PassEveryCaseOfThePaperGrid) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  const JumpProblem problem(MakeProblemData(s));
  int refused = 0;
  ForEachGridCase([&](const JumpRequest& r) {
    const std::string bad = ValidateRequest(r, s), why = InfeasibilityReason(problem, r);
    if (!bad.empty() || !why.empty()) {
      if (++refused <= 3)
        ADD_FAILURE() << "ball (" << r.ball_x << ", " << r.ball_z << ") target (" << r.target_x
                      << ", " << r.target_z << "): " << bad << why;
    }
  });
  EXPECT_EQ(refused, 0);
}

TEST(Prechecks, PassEveryRowOfTheShippedCaseFiles) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  const JumpProblem problem(MakeProblemData(s));
  int rows = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(BBQ_SOURCE_DIR) + "/config/cases")) {
    const std::string path = entry.path().string();
    if (entry.path().extension() != ".csv" || entry.path().filename() == "infeasible.csv") continue;
    const CaseFile file = ReadCases(path);
    EXPECT_TRUE(file.errors.empty()) << path;
    for (const Case& c : file.cases) {
      ++rows;
      EXPECT_EQ(ValidateRequest(c.request, s), "") << path << ":" << c.line;
      EXPECT_EQ(InfeasibilityReason(problem, c.request), "") << path << ":" << c.line;
    }
  }
  EXPECT_GE(rows, 90);  // paper_table1 (14), its seeds (42), random40 (40)
}

TEST(Prechecks, TheHitEnvelopeContainsThePlannedHit) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  const JumpRequest r = Ball(0.0, 1.56, 0.0, 0.0, 1.0);
  const Plan p = planner.Solve(r);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  const HitEnvelope e = ComputeHitEnvelope(planner.problem());
  EXPECT_GE(p.t_hit, e.t_lo);
  EXPECT_LE(p.t_hit, e.t_hi);
  EXPECT_GE(p.ball_hit_position[0], e.x_lo);
  EXPECT_LE(p.ball_hit_position[0], e.x_hi);
  EXPECT_GE(p.ball_hit_position[1], e.z_lo);
  EXPECT_LE(p.ball_hit_position[1], e.z_hi);
  EXPECT_GE(p.pitch_hit, e.pitch_lo);
  EXPECT_LE(p.pitch_hit, e.pitch_hi);
}

TEST(ValidateRequest, RefusesABallReleasedInsideOrUnderTheRobot) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  for (const JumpRequest& r : {Ball(0.0, 0.30, 0, 0, 1.0),       // inside the trunk's box
                               Ball(0.1, 0.10, 0, 0, 1.0),       // under it, between the legs
                               Ball(-0.3, 0.35, 0, 0, 1.0),      // straddling the top, rear end
                               Ball(0.34, 0.2, 0, 3.0, 1.0)}) {  // under the front edge
    const std::string bad = ValidateRequest(r, s);
    EXPECT_NE(bad.find("inside or under the robot"), std::string::npos)
        << r.ball_x << ", " << r.ball_z << ": '" << bad << "'";
    JumpPlanner planner{s};
    const Plan p = planner.Solve(r);
    EXPECT_EQ(p.status, PlanStatus::kFailed);
    EXPECT_EQ(p.message.rfind("invalid request: ", 0), 0u) << p.message;
    EXPECT_EQ(p.attempts, 0);
  }
  // Above the trunk, or beside the robot: not this check's business.
  EXPECT_EQ(ValidateRequest(Ball(0.0, 0.40, 0, 0, 1.0), s), "");
  EXPECT_EQ(ValidateRequest(Ball(0.8, 0.20, 0, 0, 1.0), s), "");
  // And still the range checks of the request alone.
  EXPECT_NE(ValidateRequest(Ball(0.0, std::nan(""), 0, 0, 1.0), s), "");
}

TEST(PlannerBudget, IsPerRequestAndStopsAllAttemptsIncludingTheFallback) {
  PlannerSetup s = testing::AliengoPlannerSetup();
  s.planner.max_cpu_s = 1e-6;  // far below one iteration: the first attempt stops at once
  JumpPlanner planner{s};
  const JumpRequest r = Ball(0.0, 1.56, 0.0, 0.0, 1.0);
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kFailed);
  EXPECT_EQ(p.message.rfind("CPU-time budget of the request spent", 0), 0u) << p.message;
  // Per attempt, 3 fast attempts and 3 IPOPT ones would each have run into their limit.
  EXPECT_EQ(p.attempts, 1);
  EXPECT_EQ(p.solver, "fast");
  EXPECT_NE(p.message.find("used by 1 attempt"), std::string::npos) << p.message;
  // A warm start shares the one budget too.
  PlannerSetup g = testing::UnlimitedPlannerSetup();
  JumpPlanner solved{g};
  const Plan base = solved.Solve(r);
  ASSERT_EQ(base.status, PlanStatus::kSolved) << base.message;
  const Plan w = planner.SolveWarm(r, base);
  EXPECT_EQ(w.status, PlanStatus::kFailed);
  EXPECT_EQ(w.attempts, 1);
  EXPECT_EQ(w.message.rfind("CPU-time budget of the request spent", 0), 0u) << w.message;
}

TEST(PlannerBudget, CountsEveryAttemptOfBothSolvers) {
  PlannerSetup s = testing::UnlimitedPlannerSetup();
  s.planner.max_iterations = 1;  // every attempt ends at its iteration limit (not infeasible)
  JumpPlanner planner{s};
  const Plan p = planner.Solve(Ball(0.0, 1.56, 0.0, 0.0, 1.0));
  EXPECT_EQ(p.status, PlanStatus::kFailed);
  EXPECT_EQ(p.solver, "ipopt");  // so the fallback ran
  EXPECT_EQ(p.attempts, 2 * (1 + s.planner.retries));
  EXPECT_GT(p.cpu_ms, 0.0);
  EXPECT_GE(p.solve_ms, 0.0);
}

// A re-plan without the cold fallback (control.replan.cold_fallback false): a failed warm
// attempt is the answer, one attempt; with it, the cold attempts of both solvers follow.
TEST(PlannerBudget, AWarmStartWithoutColdFallbackMakesOneAttempt) {
  const JumpRequest r = Ball(0.0, 1.56, 0.0, 0.0, 1.0);
  JumpPlanner solved{testing::UnlimitedPlannerSetup()};
  const Plan base = solved.Solve(r);
  ASSERT_EQ(base.status, PlanStatus::kSolved) << base.message;
  PlannerSetup s = testing::UnlimitedPlannerSetup();
  s.planner.max_iterations = 1;  // every attempt ends at its iteration limit
  JumpPlanner planner{s};
  const JumpRequest moved = Ball(0.05, 1.6, 0.0, 0.0, 1.2);
  const Plan once = planner.SolveWarm(moved, base, 0.0, /*cold_fallback=*/false);
  EXPECT_EQ(once.status, PlanStatus::kFailed);
  EXPECT_EQ(once.attempts, 1);
  EXPECT_EQ(once.message.rfind("warm start failed, no cold attempt", 0), 0u) << once.message;
  const Plan all = planner.SolveWarm(moved, base);
  EXPECT_EQ(all.status, PlanStatus::kFailed);
  EXPECT_EQ(all.attempts, 1 + 2 * (1 + s.planner.retries));
}

TEST(Planner, FallbackIsSkippedAfterTheFastSolversInfeasibilityCertificates) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  // Just beyond the feasible region (3.30 m is solved): the prechecks cannot tell.
  const JumpRequest r = Ball(0.0, 1.56, 0.0, 0.0, 3.6);
  ASSERT_EQ(InfeasibilityReason(planner.problem(), r), "");
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kInfeasible) << p.message;
  EXPECT_EQ(p.solver, "fast");  // IPOPT did not run
  EXPECT_EQ(p.attempts, 1 + testing::UnlimitedPlannerSetup().planner.retries);
  EXPECT_NE(p.message.find("locally infeasible"), std::string::npos) << p.message;
  EXPECT_GT(p.max_violation, 1e-3);
}

TEST(FastSolverVerdicts, ReportsLocalInfeasibilityWhenTheLineSearchStallsOnViolatedRows) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  JumpProblem problem(MakeProblemData(s));
  FastSolver fast(problem, s.planner);
  std::vector<double> w(problem.num_variables());
  problem.PaperGuess(w.data());
  NlpStart start;
  start.w = w.data();
  problem.SetRequest(Ball(0.0, 1.56, 0.0, 0.0, 3.6));
  const NlpResult bad = fast.Solve(problem, start, false);
  EXPECT_EQ(bad.status, NlpResult::Status::kInfeasible) << bad.message;
  EXPECT_GT(problem.MaxViolation(bad.w.data()), 1e-3);
  problem.SetRequest(Ball(0.0, 1.56, 0.0, 0.0, 3.0));  // feasible: still converges
  problem.PaperGuess(w.data());
  const NlpResult good = fast.Solve(problem, start, false);
  EXPECT_EQ(good.status, NlpResult::Status::kConverged) << good.message;
}

TEST(FastSolverVerdicts, HonoursTheCpuLimitOfTheStart) {
  const PlannerSetup s =
      testing::UnlimitedPlannerSetup();  // planner.max_cpu_s = 600 s: only the start's limit
  JumpProblem problem(MakeProblemData(s));
  FastSolver fast(problem, s.planner);
  std::vector<double> w(problem.num_variables());
  problem.SetRequest(Ball(0.0, 1.56, 0.0, 0.0, 1.0));
  problem.PaperGuess(w.data());
  NlpStart start;
  start.w = w.data();
  start.cpu_limit_ms = 0.0;
  const NlpResult r = fast.Solve(problem, start, false);
  EXPECT_EQ(r.status, NlpResult::Status::kTimeLimit) << r.message;
  EXPECT_EQ(r.iterations, 0);
}

}  // namespace
}  // namespace bbq
