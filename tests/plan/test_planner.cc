// The planner end to end: the paper's showcase case, bad and impossible requests, warm start,
// the independent check catching a corrupted plan, and the solvers plugged in through
// NlpSolver (the retry and fallback policy with stand-in back-ends).
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

#include "../test_setup.h"
#include "bbq/plan/fast_solver.h"
#include "bbq/plan/nlp_solver.h"
#include "bbq/plan/planner.h"

namespace bbq {
namespace {

using testing::Showcase;  // tests/test_setup.h

TEST(Planner, SolvesThePaperShowcaseAndPassesTheIndependentCheck) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  const Plan p = planner.Solve(Showcase());
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  EXPECT_LE(p.max_violation, 1e-6);
  EXPECT_LE(p.landing_error, 1e-3);
  EXPECT_NEAR(p.predicted_landing[0], 1.0, 1e-3);
  EXPECT_FALSE(p.early_contact);
  // Ordering of the events and the take-off bounds.
  const PlannerParams& pp = planner.problem().data().params;
  EXPECT_GE(p.t_takeoff - p.t_jump, pp.stance_min - 1e-6);
  EXPECT_GE(p.t_hit - p.t_takeoff, pp.flight_min - 1e-6);
  EXPECT_GE(p.takeoff_state[4], pp.takeoff_vz_min - 1e-6);
  EXPECT_LE(std::abs(p.l_hit), planner.problem().data().hit_l_max + 1e-6);
  EXPECT_NEAR(planner.problem().data().hit_l_max, 0.22, 1e-3);  // Aliengo's 0.68 x 0.3235 m
  ASSERT_EQ(p.states.size(), size_t(pp.knots));
  ASSERT_EQ(p.inputs.size(), size_t(pp.knots - 1));
  // The ball goes up and forward after the hit.
  EXPECT_GT(p.ball_velocity_after_hit[0], 0.0);
  EXPECT_GT(p.ball_velocity_after_hit[1], 0.0);
}

TEST(Planner, IndependentCheckCatchesACorruptedPlan) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  Plan p = planner.Solve(Showcase());
  ASSERT_EQ(p.status, PlanStatus::kSolved);
  p.inputs[3][1] += 5.0;  // 5 N more on one knot: the rollout no longer meets the ball exactly
  EXPECT_FALSE(VerifyPlan(planner.problem(), testing::Aliengo(), &p));
  EXPECT_GT(p.landing_error, 1e-3);
}

TEST(Planner, InvalidRequestsAreResultsNotCrashes) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  JumpRequest r = Showcase();
  r.ball_z = std::nan("");
  Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kFailed);
  EXPECT_NE(p.message.find("ball_z"), std::string::npos) << p.message;
  EXPECT_FALSE(ValidateRequest(r).empty());
}

TEST(Planner, BallReleasedUnderTheRobotIsAnInvalidRequest) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  JumpRequest r = Showcase();
  r.ball_z = 0.2;
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kFailed);
  EXPECT_NE(p.message.find("invalid request: "), std::string::npos) << p.message;
}

TEST(Planner, BallBesideTheRobotFallingBelowAnyHitIsInfeasible) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  JumpRequest r = Showcase();
  r.ball_x = 0.8;
  r.ball_z = 0.2;
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kInfeasible);
  EXPECT_FALSE(p.message.empty());
}

TEST(Planner, UnreachableTargetIsNotSolvedAndStopsWithinLimits) {
  PlannerSetup s = testing::UnlimitedPlannerSetup();
  JumpPlanner planner{s};
  JumpRequest r = Showcase();
  r.target_x = 40.0;  // needs a ball speed the bounded take-off cannot give
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kInfeasible);
  EXPECT_FALSE(p.message.empty());
  // Each solver makes at most 1 + retries attempts (fast, then IPOPT as its fallback).
  EXPECT_LE(p.attempts, (s.planner.solver == "fast" ? 2 : 1) * (1 + s.planner.retries));
}

TEST(Planner, WarmStartFromANeighbourConvergesFasterToTheSameKindOfPlan) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  const Plan base = planner.Solve(Showcase());
  ASSERT_EQ(base.status, PlanStatus::kSolved);
  JumpRequest next = Showcase();
  next.target_x = 1.0 + 1.0 / 9.0;  // one paper-grid step
  const Plan cold = planner.Solve(next);
  const Plan warm = planner.SolveWarm(next, base);
  ASSERT_EQ(cold.status, PlanStatus::kSolved);
  ASSERT_EQ(warm.status, PlanStatus::kSolved);
  EXPECT_EQ(warm.attempts, 1);
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_NEAR(warm.predicted_landing[0], next.target_x, 1e-3);
  EXPECT_NEAR(warm.cost, cold.cost, 1e-3 * cold.cost);
}

// The plan's work record counts every solve and its iterations; a warm request's iteration
// budget (a re-plan's, control.replan.max_iterations) bounds them all, and when it is spent the
// request fails with the solver's iteration limit, its work within the budget.
TEST(Planner, WorkIsCountedAndAnIterationBudgetBoundsAWarmRequest) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  const Plan base = planner.Solve(Showcase());
  ASSERT_EQ(base.status, PlanStatus::kSolved);
  EXPECT_EQ(base.work.solves, base.attempts);
  EXPECT_EQ(base.work.ipopt_solves, 0);
  EXPECT_GE(base.work.fast_iterations, base.iterations);
  JumpRequest next = Showcase();
  next.target_x = 1.0 + 2.0 / 9.0;
  const PlanStart start = CrouchedStartOf(planner.setup());
  const Plan free = planner.SolveWarm(next, start, base, 0.0, false);
  ASSERT_EQ(free.status, PlanStatus::kSolved) << free.message;
  EXPECT_EQ(free.work.solves, 1);
  EXPECT_EQ(free.work.fast_iterations, free.iterations);
  ASSERT_GE(free.iterations, 3);
  const Plan enough = planner.SolveWarm(next, start, base, 0.0, false, free.iterations);
  EXPECT_EQ(enough.status, PlanStatus::kSolved) << enough.message;
  EXPECT_EQ(enough.solution, free.solution);  // the budget changes nothing when it suffices
  const Plan short_of = planner.SolveWarm(next, start, base, 0.0, false, free.iterations - 2);
  EXPECT_EQ(short_of.status, PlanStatus::kFailed);
  EXPECT_NE(short_of.message.find("iteration limit"), std::string::npos) << short_of.message;
  EXPECT_LE(short_of.work.fast_iterations, free.iterations - 2);
}

// A stand-in back-end: every solve ends with `status`, its iterate the start, and is counted.
class StandIn final : public NlpSolver {
 public:
  StandIn(NlpResult::Status status, const char* name, int* solves)
      : status_(status), name_(name), solves_(solves) {}
  NlpResult Solve(const JumpProblem& problem, const NlpStart& start, bool) override {
    ++*solves_;
    NlpResult r;
    r.status = status_;
    r.message = "stand-in";
    r.w.assign(start.w, start.w + problem.num_variables());
    r.lambda.assign(problem.num_constraints(), 0.0);
    r.z_lo.assign(problem.num_variables(), 0.0);
    r.z_hi = r.z_lo;
    return r;
  }
  const char* name() const override { return name_; }
  const char* label() const override { return "the stand-in"; }

 private:
  NlpResult::Status status_;
  const char* name_;
  int* solves_;
};

TEST(PlannerSolvers, TheFallbackRepeatsTheColdAttemptsTheSolverFailed) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  const int per_solver = 1 + s.planner.retries;
  int first = 0, second = 0;
  JumpPlanner planner(s, std::make_unique<StandIn>(NlpResult::Status::kMaxIterations, "a", &first),
                      std::make_unique<StandIn>(NlpResult::Status::kMaxIterations, "b", &second));
  const Plan p = planner.Solve(Showcase());
  EXPECT_EQ(p.status, PlanStatus::kFailed);
  EXPECT_EQ(first, per_solver);
  EXPECT_EQ(second, per_solver);
  EXPECT_EQ(p.attempts, 2 * per_solver);
  EXPECT_EQ(p.solver, "b");  // the plan is the fallback's
  EXPECT_EQ(p.message, "solver did not converge: stand-in");
}

TEST(PlannerSolvers, InfeasibilityFromEveryStartSkipsTheFallback) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  const int per_solver = 1 + s.planner.retries;
  int first = 0, second = 0;
  JumpPlanner planner(s, std::make_unique<StandIn>(NlpResult::Status::kInfeasible, "a", &first),
                      std::make_unique<StandIn>(NlpResult::Status::kConverged, "b", &second));
  const Plan p = planner.Solve(Showcase());
  EXPECT_EQ(p.status, PlanStatus::kInfeasible) << p.message;
  EXPECT_EQ(first, per_solver);
  EXPECT_EQ(second, 0);
  EXPECT_EQ(p.solver, "a");
  const std::string from = "the stand-in from " + std::to_string(per_solver) + " starts";
  EXPECT_NE(p.message.find(from), std::string::npos) << p.message;
}

TEST(PlannerSolvers, WithoutAFallbackTheSolversAttemptsAreTheAnswer) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  int first = 0;
  JumpPlanner planner(s, std::make_unique<StandIn>(NlpResult::Status::kMaxIterations, "a", &first),
                      nullptr);
  const Plan p = planner.Solve(Showcase());
  EXPECT_EQ(p.status, PlanStatus::kFailed);
  EXPECT_EQ(first, 1 + s.planner.retries);
  EXPECT_EQ(p.attempts, 1 + s.planner.retries);
  EXPECT_EQ(p.solver, "a");
  EXPECT_THROW(JumpPlanner(s, nullptr, nullptr), std::invalid_argument);
}

// planner.solver = "fast" is FastSolver plugged in with IPOPT behind it: the same plan, to the
// bit, as FastSolver given by the caller.
TEST(PlannerSolvers, TheConfiguredFastSolverIsTheOneACallerPlugsIn) {
  const PlannerSetup s = testing::UnlimitedPlannerSetup();
  ASSERT_EQ(s.planner.solver, "fast");
  JumpPlanner configured{s};
  const JumpProblem structure(MakeProblemData(s));
  JumpPlanner plugged(s, std::make_unique<FastSolver>(structure, s.planner), nullptr);
  const Plan a = configured.Solve(Showcase());
  const Plan b = plugged.Solve(Showcase());
  ASSERT_EQ(a.status, PlanStatus::kSolved) << a.message;
  ASSERT_EQ(b.status, PlanStatus::kSolved) << b.message;
  EXPECT_EQ(b.solver, "fast");
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.cost, b.cost);
  EXPECT_EQ(a.solution, b.solution);
  PlannerSetup unknown = s;
  unknown.planner.solver = "newton";
  EXPECT_THROW(JumpPlanner{unknown}, std::invalid_argument);
}

}  // namespace
}  // namespace bbq
