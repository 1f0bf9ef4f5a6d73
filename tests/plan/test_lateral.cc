// The lateral part of a request (plan/prechecks.h, the lateral rule): the planar plan is the
// same; the plan carries where the ball meets the trunk top across it and the hit roll that
// lands it at target_y; a ball beyond the trunk top or a shift beyond planner.max_hit_roll is
// refused as infeasible with the reason, before any jump.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_setup.h"
#include "bbq/plan/planner.h"
#include "bbq/plan/prechecks.h"

namespace bbq {
namespace {

using testing::Showcase;  // tests/test_setup.h

TEST(Lateral, ThePlanarPlanIsTheSameAndTheHitRollMakesTheShift) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  const Plan flat = planner.Solve(Showcase());
  ASSERT_EQ(flat.status, PlanStatus::kSolved) << flat.message;
  EXPECT_EQ(flat.hit_roll, 0.0);
  EXPECT_EQ(flat.lateral_shift, 0.0);
  EXPECT_EQ(flat.ball_hit_y, 0.0);
  ASSERT_LT(flat.lateral_landing_gain, -1.0);  // m/rad: a level hit's sensitivity to the roll

  // Ball 3 cm to the left (+y), target on the axis: the shift is −3 cm, the roll positive
  // (a roll φ tilts the trunk's normal to −y).
  JumpRequest r = Showcase();
  r.ball_y = 0.03;
  const Plan left = planner.Solve(r);
  ASSERT_EQ(left.status, PlanStatus::kSolved) << left.message;
  EXPECT_EQ(left.t_hit, flat.t_hit);  // the planar NLP does not see y
  EXPECT_EQ(left.takeoff_state, flat.takeoff_state);
  EXPECT_DOUBLE_EQ(left.ball_hit_y, 0.03);
  EXPECT_DOUBLE_EQ(left.level_landing_y, 0.03);
  EXPECT_DOUBLE_EQ(left.lateral_shift, -0.03);
  EXPECT_GT(left.hit_roll, 0.0);
  EXPECT_NEAR(left.hit_roll * left.lateral_landing_gain, -0.03, 1e-12);

  // Ball on the axis, target 5 cm to the left: the roll is negative and 5/3 of the above.
  r = Showcase();
  r.target_y = 0.05;
  const Plan right = planner.Solve(r);
  ASSERT_EQ(right.status, PlanStatus::kSolved) << right.message;
  EXPECT_NEAR(right.hit_roll, -5.0 / 3.0 * left.hit_roll, 1e-12);

  // A lateral speed: the ball drifts v_y t_h to the hit and k_t v_y τ after it.
  r = Showcase();
  r.ball_vy = 0.02;
  const Plan drift = planner.Solve(r);
  ASSERT_EQ(drift.status, PlanStatus::kSolved) << drift.message;
  EXPECT_DOUBLE_EQ(drift.ball_hit_y, 0.02 * drift.t_hit);
  const double shift = drift.hit_roll * drift.lateral_landing_gain;  // target_y 0 − level
  EXPECT_NEAR(-shift, drift.level_landing_y, 1e-12);
  EXPECT_GT(drift.level_landing_y, drift.ball_hit_y + 0.02 * 0.1);  // flies ≥ 0.1 s after the hit
}

TEST(Lateral, ABallBeyondTheTrunkTopIsRefusedBeforeAnySolverWithTheReason) {
  const PlannerSetup setup = testing::UnlimitedPlannerSetup();
  JumpPlanner planner{setup};
  const double reach = LateralReach(planner.problem().data());
  EXPECT_NEAR(reach, 0.5 * setup.robot.trunk_width - setup.planner.lateral_margin, 1e-15);
  JumpRequest r = Showcase();
  r.ball_y = -0.061;
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kInfeasible);
  EXPECT_EQ(p.attempts, 0) << "refused by the precheck, no solver ran";
  EXPECT_NE(p.message.find("the ball is 6.1 cm to the side; the trunk top reaches 5.0 cm"),
            std::string::npos)
      << p.message;
  // At the reach (as written, 5 cm) and just inside: planned.
  r.ball_y = -0.05;
  EXPECT_EQ(planner.Solve(r).status, PlanStatus::kSolved) << planner.Solve(r).message;
  r.ball_y = reach - 1e-3;
  EXPECT_EQ(planner.Solve(r).status, PlanStatus::kSolved);
  // Moving sideways: inside at the release, beyond the reach over every possible hit time.
  r.ball_y = 0.0;
  r.ball_vy = 0.5;  // m/s: ≥ 0.1 m by the earliest hit
  const Plan moving = planner.Solve(r);
  EXPECT_EQ(moving.status, PlanStatus::kInfeasible);
  EXPECT_NE(moving.message.find("to the side while it is at a height a hit can have"),
            std::string::npos)
      << moving.message;
}

TEST(Lateral, AShiftBeyondTheHitRollBoundIsRefusedWithTheReason) {
  PlannerSetup setup = testing::UnlimitedPlannerSetup();
  JumpPlanner planner{setup};
  JumpRequest r = Showcase();
  r.target_y = 0.05;
  const Plan ok = planner.Solve(r);
  ASSERT_EQ(ok.status, PlanStatus::kSolved) << ok.message;
  // The bound just below the roll this shift needs: refused, with the figures.
  setup.planner.max_hit_roll = 0.9 * std::abs(ok.hit_roll);
  JumpPlanner tight{setup};
  const Plan p = tight.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kInfeasible);
  EXPECT_EQ(p.attempts, 1) << "a converged plan refused: no other start is tried";
  EXPECT_NE(p.message.find("target_y = 0.050 m is 5.0 cm to the side of where a level hit "
                           "lands the ball"),
            std::string::npos)
      << p.message;
  EXPECT_NE(p.message.find("beyond planner.max_hit_roll"), std::string::npos) << p.message;
  // The same refusal from a warm start (a re-plan).
  const Plan warm = tight.SolveWarm(r, ok);
  EXPECT_EQ(warm.status, PlanStatus::kInfeasible) << warm.message;
}

TEST(Lateral, ValidateRequestChecksTheLateralNumbers) {
  JumpRequest r = Showcase();
  r.ball_vy = std::nan("");
  EXPECT_NE(ValidateRequest(r).find("ball_vy is not a finite number"), std::string::npos);
  r = Showcase();
  r.target_y = 1e3;
  EXPECT_NE(ValidateRequest(r).find("target_y = 1000 is outside [-100, 100] m"), std::string::npos)
      << ValidateRequest(r);
}

}  // namespace
}  // namespace bbq
