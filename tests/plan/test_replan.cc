// Re-planning: a request on its own clock (origin, t_j, the stance left), warm-started from the
// previous plan retimed (JumpPlanner::SolveWarm with a shift, RetimedSolution).
#include <gtest/gtest.h>

#include <cmath>

#include "../test_setup.h"
#include "bbq/plan/planner.h"

namespace bbq {
namespace {

JumpRequest Showcase() {
  JumpRequest r;
  r.ball_x = 0.1;
  r.ball_z = 1.7;
  r.target_x = 1.0;
  r.target_z = 0.0;
  return r;
}

// `r`'s ball (vacuum) at `shift` s after its origin: the request of an estimate at that time.
JumpRequest Later(const JumpRequest& r, double shift, double g) {
  JumpRequest n = r;
  n.ball_x = r.ball_x + r.ball_vx * shift;
  n.ball_z = r.ball_z + r.ball_vz * shift - 0.5 * g * shift * shift;
  n.ball_vx = r.ball_vx;
  n.ball_vz = r.ball_vz - g * shift;
  return n;
}

class Replan : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = planner_.Solve(Showcase());
    ASSERT_EQ(base_.status, PlanStatus::kSolved) << base_.message;
  }
  const double g_ = PlannerSetup{}.world.gravity;
  JumpPlanner planner_{testing::UnlimitedPlannerSetup()};
  Plan base_;
  // The robot at knot k of base_ on its stance feet (a mid-stance re-plan's start).
  PlanStart StartAt(int k) const {
    PlanStart s;
    s.state = base_.states[k];
    s.foot_front_x = base_.foot_front.x();
    s.foot_rear_x = base_.foot_rear.x();
    return s;
  }
};

TEST_F(Replan, BeforeTheJumpTheSameBallOnALaterClockIsTheSamePlan) {
  const double shift = 0.03;  // s: the estimate 30 ms after the release
  JumpRequest r = Later(Showcase(), shift, g_);
  r.t_jump = base_.t_jump - shift;  // the jump start already decided
  const Plan p = planner_.SolveWarm(r, base_, shift);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  EXPECT_EQ(p.attempts, 1);
  EXPECT_NEAR(p.t_jump + shift, base_.t_jump, 1e-12);
  EXPECT_NEAR(p.t_takeoff + shift, base_.t_takeoff, 1e-5);
  EXPECT_NEAR(p.t_hit + shift, base_.t_hit, 1e-5);
  EXPECT_LE((p.takeoff_state - base_.takeoff_state).norm(), 1e-4);
}

TEST_F(Replan, MidStanceFromAStateOnThePlanReproducesItsRemainingTrajectory) {
  // At knot 8 of 20, an estimate 5 ms old: X_0 = the plan's state there, t_j = 5 ms.
  const int k = 8;
  const double t_now = base_.t[k], shift = t_now - 0.005;
  JumpRequest r = Later(Showcase(), shift, g_);
  r.t_jump = t_now - shift;
  r.stance_done = t_now - base_.t_jump;
  const Plan p = planner_.SolveWarm(r, StartAt(k), base_, shift);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  EXPECT_EQ(p.attempts, 1);
  EXPECT_NEAR(p.t_takeoff + shift, base_.t_takeoff, 2e-3);  // s
  EXPECT_NEAR(p.t_hit + shift, base_.t_hit, 2e-3);
  const Vector6d d = p.takeoff_state - base_.takeoff_state;
  EXPECT_LE(std::hypot(d[0], d[1]), 5e-3) << d.transpose();  // m
  EXPECT_LE(std::hypot(d[3], d[4]), 0.03) << d.transpose();  // m/s
  EXPECT_LE(std::abs(d[2]), 0.01);                           // rad
  // Along the remaining stance: the old plan's states at the new knots.
  for (size_t i = 0; i < p.t.size(); ++i) {
    const double t_old = p.t[i] + shift;
    const double s = (t_old - base_.t.front()) / (base_.t[1] - base_.t[0]);
    const int j = std::clamp(static_cast<int>(s), 0, static_cast<int>(base_.t.size()) - 2);
    const double f = std::clamp(s - j, 0.0, 1.0);
    const Vector6d x_old = (1 - f) * base_.states[j] + f * base_.states[j + 1];
    EXPECT_LE(std::hypot(p.states[i][0] - x_old[0], p.states[i][1] - x_old[1]), 5e-3) << i;
  }
  EXPECT_NEAR(p.predicted_landing[0], Showcase().target_x, 1e-3);
}

TEST_F(Replan, MidStanceAChangedBallIsFollowed) {
  const int k = 6;
  const double t_now = base_.t[k], shift = t_now;
  JumpRequest r = Later(Showcase(), shift, g_);
  r.ball_x += 0.02;   // m: the estimate moved
  r.ball_vz += 0.05;  // m/s
  r.t_jump = 0.0;
  r.stance_done = t_now - base_.t_jump;
  const Plan p = planner_.SolveWarm(r, StartAt(k), base_, shift);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  // The new ball is hit (the independent check is on the new request) and sent to the target.
  EXPECT_NEAR(p.predicted_landing[0], r.target_x, 1e-3);
  const double zb = r.ball_z + r.ball_vz * p.t_hit - 0.5 * g_ * p.t_hit * p.t_hit;
  EXPECT_NEAR(p.ball_hit_position[1], zb, 1e-9);
  EXPECT_NEAR(p.ball_hit_position[0], r.ball_x, 1e-9);
  // And the plan did change: the old plan would miss the new ball.
  const double t_hit_old = base_.t_hit - shift;
  const double zb_old = r.ball_z + r.ball_vz * t_hit_old - 0.5 * g_ * t_hit_old * t_hit_old;
  EXPECT_GT(std::abs(zb_old - base_.ball_hit_position[1]) + std::abs(p.l_hit - base_.l_hit), 5e-3);
  EXPECT_GE(p.t_takeoff - p.t_jump,
            JumpProblem::kStanceLeftMin - 1e-9);  // the stance left, however short
}

TEST_F(Replan, RetimedSolutionShiftsTimesAndKeepsTheStart) {
  const double shift = 0.1;
  JumpRequest r = Later(Showcase(), shift, g_);
  r.t_jump = base_.t[5] - shift;
  r.stance_done = base_.t[5] - base_.t_jump;
  JumpProblem problem = planner_.problem();
  problem.SetStart(base_.states[5].data(), base_.foot_front.x(), base_.foot_rear.x());
  problem.SetRequest(r);
  std::vector<double> w;
  RetimedSolution(problem, base_, shift, &w);
  ASSERT_EQ(w.size(), base_.solution.size());
  EXPECT_NEAR(w[problem.G(JumpProblem::kTt)], base_.t_takeoff - shift, 1e-12);
  EXPECT_NEAR(w[problem.G(JumpProblem::kTh)], base_.t_hit - shift, 1e-12);
  for (int i = 0; i < 6; ++i) EXPECT_EQ(w[problem.X(0) + i], base_.states[5][i]);
  // The last knot is the old take-off.
  for (int i = 0; i < 6; ++i)
    EXPECT_NEAR(w[problem.X(problem.knots() - 1) + i], base_.takeoff_state[i], 1e-9);
  Plan small;
  EXPECT_THROW(RetimedSolution(problem, small, shift, &w), std::invalid_argument);
}

TEST(ReplanRequest, InvalidTimingIsRefused) {
  JumpRequest r;
  r.t_jump = -0.1;
  EXPECT_NE(ValidateRequest(r), "");
  r.t_jump = 0.01;
  r.stance_done = -1.0;
  EXPECT_NE(ValidateRequest(r), "");
  r = JumpRequest{};
  r.stance_done = 0.05;  // mid-stance needs its t_j
  EXPECT_NE(ValidateRequest(r), "");
  r.t_jump = 0.0;
  EXPECT_EQ(ValidateRequest(r), "");
}

}  // namespace
}  // namespace bbq
