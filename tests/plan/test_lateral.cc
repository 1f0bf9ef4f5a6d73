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

// Without the sideways motion (a lateral limit 0) the reach is the trunk top's own.
TEST(Lateral, ABallBeyondTheTrunkTopIsRefusedBeforeAnySolverWithTheReason) {
  PlannerSetup setup = testing::UnlimitedPlannerSetup();
  setup.planner.lateral_speed_max = 0.0;
  JumpPlanner planner{setup};
  const double reach = LateralReach(planner.problem().data());
  EXPECT_NEAR(reach, 0.5 * setup.robot.trunk_width - setup.planner.lateral_margin, 1e-15);
  JumpRequest r = Showcase();
  r.ball_y = -0.061;
  const Plan p = planner.Solve(r);
  EXPECT_EQ(p.status, PlanStatus::kInfeasible);
  EXPECT_EQ(p.attempts, 0) << "refused by the precheck, no solver ran";
  EXPECT_NE(p.message.find("the ball is 6.1 cm to the side; the trunk top reaches 5.0 cm "
                           "(trunk_width / 2 - planner.lateral_margin: the robot does not move "
                           "sideways)"),
            std::string::npos)
      << p.message;
  EXPECT_FALSE(planner.Solve(Showcase()).lateral_moves);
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

// The sideways motion (model/lateral_motion.h): a ball beyond the trunk top is met by moving
// the trunk under it; the motion respects its limits and the plan's friction; a ball beyond
// what the motion can reach is refused by the precheck, one it falls short of by the plan.
TEST(Lateral, ABallBesideTheRobotIsMetByMovingTheTrunkSideways) {
  const PlannerSetup setup = testing::UnlimitedPlannerSetup();
  const PlannerParams& pp = setup.planner;
  JumpPlanner planner{setup};
  JumpRequest r = Showcase();
  r.ball_y = -0.09;  // 4 cm beyond the trunk top's own reach
  const Plan p = planner.Solve(r);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  ASSERT_TRUE(p.lateral_moves);
  const LateralMotion& m = p.lateral;
  // Aimed at the ball less the deadband (the least motion), and made.
  EXPECT_NEAR(m.wanted - m.aim, -pp.lateral_deadband, 1e-12);
  EXPECT_FALSE(m.limited);
  EXPECT_NEAR(m.hit_y, m.aim, 1e-12);
  EXPECT_LE(std::abs(m.wanted - m.hit_y), LateralReach(planner.problem().data()));
  EXPECT_LT(m.kappa, 0.0);  // pushed towards −y
  // Within its limits: the push inside the friction cone left by the plan's forward force.
  EXPECT_LE(std::abs(m.takeoff_vy), pp.lateral_speed_max + 1e-12);
  EXPECT_LE(std::abs(m.takeoff_y), pp.lateral_shift_max + 1e-12);
  for (const Eigen::Vector4d& u : p.inputs) {
    for (int pair = 0; pair < 2; ++pair) {
      if (u(2 * pair + 1) <= 1.0) continue;
      EXPECT_LE(std::hypot(u(2 * pair), m.kappa * u(2 * pair + 1)),
                setup.world.friction * u(2 * pair + 1) * (1 + 1e-12));
    }
  }
  // The stance starts from the (crouched, still) start and ends at the take-off values.
  double y, vy;
  const Vector6d& x0 = p.states.front();
  const Vector6d& xt = p.states.back();
  m.AtStance(0.0, x0(1), x0(4), &y, &vy);
  EXPECT_EQ(y, 0.0);
  EXPECT_EQ(vy, 0.0);
  m.AtStance(p.t_takeoff - p.t_jump, xt(1), xt(4), &y, &vy);
  EXPECT_NEAR(y, m.takeoff_y, 1e-12);
  EXPECT_NEAR(vy, m.takeoff_vy, 1e-12);
  // A ball within the deadband: no motion.
  r.ball_y = 0.5 * pp.lateral_deadband;
  EXPECT_EQ(planner.Solve(r).lateral.kappa, 0.0);
  // Far beyond: refused before any solver, with what limits the reach.
  r.ball_y = 0.4;
  const Plan far = planner.Solve(r);
  EXPECT_EQ(far.status, PlanStatus::kInfeasible);
  EXPECT_EQ(far.attempts, 0);
  EXPECT_NE(far.message.find("the ball is 40.0 cm to the side; the trunk top reaches"),
            std::string::npos)
      << far.message;
  EXPECT_NE(far.message.find("planner.lateral_shift_max"), std::string::npos) << far.message;
  // Beyond what this jump's motion reaches (at most shift_max + speed_max t_f, the planar plan
  // being the same) by 9 cm: inside the precheck's bound, solved by the NLP, refused by the rule.
  r.ball_y = -0.09 - (pp.lateral_speed_max * (p.t_hit - p.t_takeoff) + pp.lateral_shift_max);
  const Plan beyond = planner.Solve(r);
  EXPECT_EQ(beyond.status, PlanStatus::kInfeasible) << beyond.message;
  EXPECT_NE(beyond.message.find("to the side of the trunk top's centre at the hit"),
            std::string::npos)
      << beyond.message;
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
