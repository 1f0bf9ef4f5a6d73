// The planner end to end: the paper's showcase case, bad and impossible requests, warm start,
// and the independent check catching a corrupted plan.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_setup.h"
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

}  // namespace
}  // namespace bbq
