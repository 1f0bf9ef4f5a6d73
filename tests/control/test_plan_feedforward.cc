// The open-loop jump controller on a real plan: zero-order hold of the plan's inputs, pair
// split, and τ = −Jᵀ Rᵀ f.
#include <gtest/gtest.h>

#include "bbq/control/plan_feedforward.h"
#include "bbq/plan/planner.h"
#include "../test_setup.h"
#include "states.h"

namespace bbq {
namespace {

const Plan& ShowcasePlan() {
  static const Plan plan = [] {
    JumpPlanner planner{testing::UnlimitedPlannerSetup()};
    JumpRequest r;  // the paper's showcase: ball at (0, 1.56) at rest, target x = 1
    r.ball_x = 0.0;
    r.ball_z = 1.56;
    r.target_x = 1.0;
    return planner.Solve(r);
  }();
  return plan;
}

TEST(PlanFeedforward, HoldsEachKnotInputOverItsInterval) {
  const Plan& plan = ShowcasePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSolved) << plan.message;
  const int n = static_cast<int>(plan.inputs.size());
  const double dt = (plan.t_takeoff - plan.t_jump) / n;
  for (int k = 0; k < n; ++k) {
    const double t = plan.t_jump + (k + 0.5) * dt;
    EXPECT_EQ(PlanFeedforwardJump::PlanInput(plan, t), plan.inputs[k]) << "knot " << k;
    ASSERT_NEAR(plan.t[k], plan.t_jump + k * dt, 1e-12);
  }
  EXPECT_EQ(PlanFeedforwardJump::PlanInput(plan, plan.t_jump - 0.01), plan.inputs[0]);
  EXPECT_EQ(PlanFeedforwardJump::PlanInput(plan, plan.t_takeoff + 0.01), plan.inputs[n - 1]);
}

TEST(PlanFeedforward, SplitsEachPairsForceAndMapsItThroughTheJacobian) {
  const Plan& plan = ShowcasePlan();
  ASSERT_EQ(plan.status, PlanStatus::kSolved) << plan.message;
  const RobotParams robot = testing::Aliengo();
  const LegKinematics kin(robot);
  PlanFeedforwardJump jump(robot);
  RobotState s = testing::PoseState(0.0, 0.25);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(-0.1, Eigen::Vector3d::UnitY()));
  const double t = plan.t_jump + 0.4 * (plan.t_takeoff - plan.t_jump);
  jump.Start(s, plan, plan.t_jump);
  const JointCommand cmd = jump.Compute(s, plan, t);
  const Eigen::Vector4d u = PlanFeedforwardJump::PlanInput(plan, t);
  ASSERT_GT(u[1], 10.0);  // the plan pushes up
  EXPECT_NEAR((cmd.grf_W[kFR] + cmd.grf_W[kFL] - Eigen::Vector3d(u[0], 0, u[1])).norm(), 0, 1e-9);
  EXPECT_NEAR((cmd.grf_W[kRR] + cmd.grf_W[kRL] - Eigen::Vector3d(u[2], 0, u[3])).norm(), 0, 1e-9);
  const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Matrix3d J = kin.FootJacobian(i, s.q.segment<3>(3 * i));
    const Eigen::Vector3d tau = cmd.tau.segment<3>(3 * i);
    EXPECT_NEAR((tau + J.transpose() * R_WB.transpose() * cmd.grf_W[i]).norm(), 0.0, 1e-9);
    // Virtual work: the torque moves the foot against the ground force (pushes the ground).
    EXPECT_LT((R_WB * J * tau).dot(cmd.grf_W[i]), 0.0) << "leg " << i;
  }
}

}  // namespace
}  // namespace bbq
