// Landing controller: damping on touchdown (torque opposes joint velocity), gravity
// compensation on the stance feet only, and the squat to the rest pose.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_setup.h"
#include "bbq/control/land.h"
#include "states.h"

namespace bbq {
namespace {

using testing::PoseState;

RobotState Touchdown() {
  RobotState s = PoseState(2.0, 0.36);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitY()));
  s.v_WB = Eigen::Vector3d(0.6, 0.0, -1.5);
  s.contact = {true, true, false, false};  // front feet first
  return s;
}

TEST(Land, DampingOpposesJointVelocityAndHoldsTheTouchdownJoints) {
  LandParams p;
  p.damp_gravity_compensation = false;
  LandController land(p, JumpMpcParams{}, testing::Aliengo(), WorldParams{});
  const RobotState td = Touchdown();
  land.Begin(td);
  RobotState s = td;
  s.t += 0.01;
  for (int k = 0; k < kNumJoints; ++k) s.dq[k] = 3.0 * std::sin(1.0 + k);  // mixed signs
  const JointCommand cmd = land.Compute(s);
  EXPECT_EQ(land.Phase(), "land");
  for (int k = 0; k < kNumJoints; ++k) {
    EXPECT_NEAR(cmd.tau[k], -p.damp_kd[k % 3] * s.dq[k], 1e-12) << "joint " << k;
    EXPECT_LT(cmd.tau[k] * s.dq[k], 0.0) << "joint " << k;
  }
  // Away from the touchdown joints, the PD pulls back.
  s.dq.setZero();
  s.q[4] += 0.1;
  EXPECT_NEAR(land.Compute(s).tau[4], -p.damp_kp[1] * 0.1, 1e-12);
}

TEST(Land, GravityCompensationCarriesTheWeightOnTheStanceFeetOnly) {
  const LandParams p;
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  const LegKinematics kin(robot);
  LandController land(p, JumpMpcParams{}, robot, world);
  const RobotState td = Touchdown();
  land.Begin(td);
  const JointCommand cmd = land.Compute(td);  // at the touchdown joints, at rest: only f
  double fz = 0.0;
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d tau = cmd.tau.segment<3>(3 * i);
    if (!td.contact[i]) {
      EXPECT_EQ(tau.norm(), 0.0) << "leg " << i;
      EXPECT_EQ(cmd.grf_W[i].norm(), 0.0);
      continue;
    }
    fz += cmd.grf_W[i].z();
    const Eigen::Matrix3d J = kin.FootJacobian(i, td.q.segment<3>(3 * i));
    const Eigen::Matrix3d R_WB = td.q_WB.toRotationMatrix();
    // τ = −Jᵀ Rᵀ f: the leg pushes the foot down (in W) to hold the trunk up.
    EXPECT_NEAR((tau + J.transpose() * R_WB.transpose() * cmd.grf_W[i]).norm(), 0.0, 1e-12);
    EXPECT_LT((R_WB * (J * tau)).z(), 0.0) << "leg " << i;
  }
  EXPECT_NEAR(fz, robot.mass * world.gravity, 1e-9);
}

TEST(Land, PdSquatsFromTheEndOfDampingToTheRestPoseAndHoldsIt) {
  LandParams p;
  p.squat_level_feedback = false;
  p.squat_mpc = false;
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  const LegKinematics kin(robot);
  LandController land(p, JumpMpcParams{}, robot, world);
  RobotState s = Touchdown();
  s.q_WB = Eigen::Quaterniond::Identity();
  s.contact = {true, true, true, true};
  land.Begin(s);
  const double t_td = s.t;
  EXPECT_EQ(land.StageAt(t_td + p.damp_time - 1e-6), LandController::Stage::kDamp);
  EXPECT_EQ(land.StageAt(t_td + p.damp_time), LandController::Stage::kSquat);
  EXPECT_EQ(land.StageAt(land.RestTime()), LandController::Stage::kRest);
  EXPECT_DOUBLE_EQ(land.RestTime(), t_td + p.damp_time + p.squat_time);

  // First squat tick: the reference starts at the joints of that tick, so only gravity acts.
  s.t = t_td + p.damp_time;
  s.q[2] -= 0.05;  // the joints moved during the damping
  const Eigen::Vector3d f_W(0.0, 0.0, robot.mass * world.gravity / 4.0);
  auto gravity_only = [&](const RobotState& r, int i) {
    return Eigen::Vector3d(-kin.FootJacobian(i, r.q.segment<3>(3 * i)).transpose() * f_W);
  };
  JointCommand cmd = land.Compute(s);
  EXPECT_EQ(land.Phase(), "squat");
  for (int i = 0; i < kNumLegs; ++i)
    EXPECT_NEAR((cmd.tau.segment<3>(3 * i) - gravity_only(s, i)).norm(), 0.0, 1e-9);

  // After the squat the rest joints are the reference: zero PD torque there, restoring away.
  s.t = land.RestTime() + 0.5;
  for (int i = 0; i < kNumLegs; ++i) s.q.segment<3>(3 * i) = land.rest_joints();
  cmd = land.Compute(s);
  EXPECT_EQ(land.Phase(), "rest");
  for (int i = 0; i < kNumLegs; ++i)
    EXPECT_NEAR((cmd.tau.segment<3>(3 * i) - gravity_only(s, i)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((land.rest_joints() - kin.StandJoints(p.RestHeight(robot))).norm(), 0.0, 1e-12);
  s.q[3 * kRR + 1] += 0.1;  // RR thigh
  cmd = land.Compute(s);
  EXPECT_NEAR(cmd.tau[3 * kRR + 1] - gravity_only(s, kRR)[1], -p.squat_kp[1] * 0.1, 1e-9);
}

TEST(Land, MpcSquatCarriesTheWeightThenThePdHoldsTheRestPose) {
  const LandParams p;  // squat_mpc
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  const LegKinematics kin(robot);
  LandController land(p, JumpMpcParams{}, robot, world);
  // Level, at rest, all feet down, already at the rest height: the squat's reference is still.
  RobotState s = PoseState(2.0, p.RestHeight(robot));
  s.contact = {true, true, true, true};
  land.Begin(s);
  s.t += p.damp_time;
  JointCommand cmd = land.Compute(s);
  EXPECT_EQ(land.Phase(), "squat");
  double fz = 0.0;
  for (int i = 0; i < kNumLegs; ++i) fz += cmd.grf_W[i].z();
  EXPECT_NEAR(fz, robot.mass * world.gravity, 0.02 * robot.mass * world.gravity);
  // At rest after the squat: the PD hold (gravity only at the rest joints).
  s.t = land.RestTime() + 0.01;
  for (int i = 0; i < kNumLegs; ++i) s.q.segment<3>(3 * i) = land.rest_joints();
  cmd = land.Compute(s);
  EXPECT_EQ(land.Phase(), "rest");
  const Eigen::Vector3d f_W(0.0, 0.0, robot.mass * world.gravity / 4.0);
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d g = -kin.FootJacobian(i, s.q.segment<3>(3 * i)).transpose() * f_W;
    EXPECT_NEAR((cmd.tau.segment<3>(3 * i) - g).norm(), 0.0, 1e-9);
  }
}

TEST(Land, MpcSquatStartsWhenAFootIsDownEvenAfterAnAirborneFirstSquatTick) {
  // The first squat tick with no foot down (a bounce) falls back to the PD; the MPC squat then
  // starts from the first tick with contact, with a reference of its own.
  const LandParams p;
  const RobotParams robot = testing::Aliengo();
  LandController land(p, JumpMpcParams{}, robot, WorldParams{});
  RobotState s = PoseState(2.0, p.RestHeight(robot));
  land.Begin(s);
  s.t += p.damp_time;
  s.contact = {false, false, false, false};
  land.Compute(s);
  s.t += 0.001;
  s.contact = {true, true, true, true};
  EXPECT_NO_THROW(land.Compute(s));
  EXPECT_EQ(land.Phase(), "squat");
}

TEST(Land, ComputeBeforeBeginThrows) {
  LandController land(LandParams{}, JumpMpcParams{}, testing::Aliengo(), WorldParams{});
  EXPECT_THROW(land.Compute(PoseState(0.0, 0.3)), std::logic_error);
}

}  // namespace
}  // namespace bbq
