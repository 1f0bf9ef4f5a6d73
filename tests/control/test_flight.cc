// Flight controller: the joint freeze, the impedance law (frames, sign via the Jacobian,
// equilibrium at the target, damping) and the target's velocity against finite differences.
#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "../test_setup.h"
#include "bbq/control/base_state.h"
#include "bbq/control/flight.h"
#include "states.h"

namespace bbq {
namespace {

using testing::PoseState;
using testing::Turn;

// Take-off: legs nearly extended, trunk pitched nose-up by 0.15 rad and yawed by 0.3 rad.
RobotState TakeoffState() {
  RobotState s = PoseState(1.0, 0.38);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(-0.15, Eigen::Vector3d::UnitY()));
  s.contact = {false, false, false, false};
  s.q[1] += 0.1;  // FR thigh: the legs are not all alike
  s.q[8] -= 0.2;  // RR calf
  return s;
}

TEST(Flight, FreezeGivesZeroTorqueAtTheCapturedPoseAndRestoresAwayFromIt) {
  FlightParams p;
  FlightController flight(p, testing::Aliengo());
  const RobotState takeoff = TakeoffState();
  flight.Begin(takeoff, 1.2, FlightAim{/*t_hit=*/takeoff.t});  // no attitude servo
  RobotState s = takeoff;
  s.t = 1.05;
  s.q_WB = Turn(takeoff.q_WB, Eigen::Vector3d(0.0, 0.5, 0.0), 0.05);  // the trunk turns
  EXPECT_EQ(flight.Compute(s).tau.norm(), 0.0);
  EXPECT_EQ(flight.Phase(), "freeze");

  for (int k = 0; k < kNumJoints; ++k) {
    RobotState d = s;
    d.q[k] += 0.05;
    const Vector12d tau = flight.Compute(d).tau;
    EXPECT_NEAR(tau[k], -p.freeze_kp[k % 3] * 0.05, 1e-12) << "joint " << k;
    EXPECT_NEAR(tau.norm(), std::abs(tau[k]), 1e-12);  // only that joint is pushed
    d = s;
    d.dq[k] = 2.0;
    EXPECT_NEAR(flight.Compute(d).tau[k], -p.freeze_kd[k % 3] * 2.0, 1e-12);
  }
}

TEST(Flight, WithLatencyTheFreezeHoldsTheJointsPredictedForWhenItsTorquesArrive) {
  FlightParams p;
  const double latency = 0.012;  // s
  FlightController flight(p, testing::Aliengo(), latency);
  RobotState takeoff = TakeoffState();
  for (int k = 0; k < kNumJoints; ++k) takeoff.dq[k] = 4.0 * std::cos(0.5 + k);  // still extending
  flight.Begin(takeoff, 1.2, FlightAim{/*t_hit=*/takeoff.t});  // no attitude servo
  const Vector12d expected = takeoff.q + latency * takeoff.dq;
  EXPECT_LE((flight.frozen_joints() - expected).norm(), 1e-12);
  RobotState s = takeoff;
  s.q = expected;
  s.dq.setZero();
  s.t += 0.02;
  EXPECT_EQ(flight.Compute(s).tau.norm(), 0.0);  // no torque at the predicted joints
  EXPECT_THROW(FlightController(p, testing::Aliengo(), -0.001), std::invalid_argument);
}

TEST(Flight, LandingTargetsAreHeldInTheHeadingFrameWithTheTakeoffHeight) {
  FlightParams p;
  ASSERT_FALSE(p.swing_follows_roll);  // the frame H itself (the roll-following one: below)
  const RobotParams robot = testing::Aliengo();
  const LegKinematics kin(robot);
  FlightController flight(p, robot);
  const RobotState takeoff = TakeoffState();
  flight.Begin(takeoff, 1.2, FlightAim{/*t_hit=*/takeoff.t});  // no attitude servo
  const Eigen::Matrix3d R_WB0 = takeoff.q_WB.toRotationMatrix();
  // H: vertical z, heading of the trunk.
  EXPECT_NEAR((flight.R_WH() * Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ()).norm(), 0.0,
              1e-12);
  EXPECT_NEAR(EulerZyx(flight.R_WH())[2], 0.3, 1e-12);
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d foot_W = R_WB0 * kin.FootPosition(i, takeoff.q.segment<3>(3 * i));
    const Eigen::Vector3d p0 = flight.landing_offset_H(i);
    EXPECT_NEAR(p0.z(), foot_W.z(), 1e-12) << "z as at take-off, leg " << i;
    EXPECT_EQ(p0.x(), (i < 2 ? 1.0 : -1.0) * robot.hip_x);
    EXPECT_EQ(p0.y(), LegKinematics::SignY(i) * (robot.hip_y + robot.thigh_offset_y));
  }
  // After the swing, whatever the trunk's pitch, the target in W is R_WH p0 from the base.
  RobotState s = takeoff;
  s.t = 1.2;
  flight.Compute(s);  // latches the swing start
  s.t = 1.2 + p.swing_time + 0.01;
  s.q_WB = Turn(takeoff.q_WB, Eigen::Vector3d(0.1, 0.6, 0.0), 0.3);
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d target_W = s.q_WB.toRotationMatrix() * flight.FootTarget_B(i, s);
    EXPECT_NEAR((target_W - flight.R_WH() * flight.landing_offset_H(i)).norm(), 0.0, 1e-12);
  }
}

// swing_follows_roll: the swing's frame is H turned by the trunk's roll about H's x axis, so a
// rolled trunk's targets turn with it (its legs do not swing sideways against the roll) while
// its pitch and yaw still leave them where H has them.
TEST(Flight, WithTheRollFollowedTheTargetsTurnWithTheTrunksRollOnly) {
  FlightParams p;
  p.swing_follows_roll = true;
  const RobotParams robot = testing::Aliengo();
  FlightController flight(p, robot);
  const RobotState takeoff = TakeoffState();
  flight.Begin(takeoff, 1.2, FlightAim{/*t_hit=*/takeoff.t});
  RobotState s = takeoff;
  s.t = 1.2;
  flight.Compute(s);
  s.t = 1.2 + p.swing_time + 0.01;
  const double roll = 0.2;
  const double yaw = EulerZyx(flight.R_WH())[2];
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(yaw + 0.1, Eigen::Vector3d::UnitZ()) *
                              Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitY()) *
                              Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  const Eigen::Matrix3d R_WL =
      flight.R_WH() * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d target_W = s.q_WB.toRotationMatrix() * flight.FootTarget_B(i, s);
    EXPECT_NEAR((target_W - R_WL * flight.landing_offset_H(i)).norm(), 0.0, 1e-12) << i;
    // Not H's: the check can fail (0.2 rad of roll moves a foot by ~5 cm).
    EXPECT_GT((target_W - flight.R_WH() * flight.landing_offset_H(i)).norm(), 0.03) << i;
  }
}

TEST(Flight, ImpedanceTorqueDrivesADisplacedFootBackAndVanishesAtTheTarget) {
  FlightParams p;
  const RobotParams robot = testing::Aliengo();
  const LegKinematics kin(robot);
  FlightController flight(p, robot);
  const RobotState takeoff = TakeoffState();
  flight.Begin(takeoff, 1.2, FlightAim{/*t_hit=*/takeoff.t});  // no attitude servo
  RobotState s = takeoff;
  s.t = 1.2;
  flight.Compute(s);
  EXPECT_EQ(flight.Phase(), "impedance");
  s.t = 1.2 + p.swing_time;  // the target has reached p0 and is at rest in H
  const JointCommand cmd = flight.Compute(s);
  const Eigen::Vector3d kp(p.impedance_kp[0], p.impedance_kp[1], p.impedance_kp[2]);
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d q = s.q.segment<3>(3 * i);
    const Eigen::Vector3d tau = cmd.tau.segment<3>(3 * i);
    const Eigen::Vector3d target = flight.FootTarget_B(i, s);
    ASSERT_GT((target - kin.FootPosition(i, q)).norm(), 0.01) << "foot displaced, leg " << i;
    // τ = −∂V/∂q for V = ½ eᵀ K_p e, e = p_des − FK(q): a small step along τ lowers V.
    auto V = [&](const Eigen::Vector3d& qq) {
      const Eigen::Vector3d e = target - kin.FootPosition(i, qq);
      return 0.5 * e.dot(kp.cwiseProduct(e));
    };
    const double eps = 1e-4;
    EXPECT_LT(V(q + eps * tau), V(q)) << "leg " << i;
    // And τ is the gradient itself (central differences of V).
    Eigen::Vector3d grad;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d h = Eigen::Vector3d::Zero();
      h[j] = 1e-6;
      grad[j] = (V(q + h) - V(q - h)) / 2e-6;
    }
    EXPECT_NEAR((tau + grad).norm(), 0.0, 1e-5 * (1.0 + tau.norm())) << "leg " << i;
    // At the target (foot placed there by IK) the torque vanishes.
    RobotState at = s;
    Eigen::Vector3d q_target;
    ASSERT_TRUE(kin.InverseKinematics(i, target, &q_target)) << "leg " << i;
    at.q.segment<3>(3 * i) = q_target;
    EXPECT_NEAR(flight.Compute(at).tau.segment<3>(3 * i).norm(), 0.0, 1e-9) << "leg " << i;
  }
}

TEST(Flight, ImpedanceDampsFootVelocityRelativeToTheTarget) {
  FlightParams p;
  const RobotParams robot = testing::Aliengo();
  const LegKinematics kin(robot);
  FlightController flight(p, robot);
  RobotState s = TakeoffState();
  flight.Begin(s, 1.0, FlightAim{/*t_hit=*/s.t});  // no attitude servo
  s.t = 1.0 + p.swing_time + 0.05;
  flight.Compute(s);
  // Put each foot exactly at its target so only the damping acts; move the joints.
  for (int i = 0; i < kNumLegs; ++i) {
    Eigen::Vector3d q_target;
    ASSERT_TRUE(kin.InverseKinematics(i, flight.FootTarget_B(i, s), &q_target));
    s.q.segment<3>(3 * i) = q_target;
  }
  s.dq.setConstant(1.5);
  const Vector12d tau = flight.Compute(s).tau;
  const Eigen::Vector3d kd(p.impedance_kd[0], p.impedance_kd[1], p.impedance_kd[2]);
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Matrix3d J = kin.FootJacobian(i, s.q.segment<3>(3 * i));
    const Eigen::Vector3d dq = s.dq.segment<3>(3 * i);
    const Eigen::Vector3d expected = -J.transpose() * kd.cwiseProduct(J * dq);
    EXPECT_NEAR((tau.segment<3>(3 * i) - expected).norm(), 0.0, 1e-9);
    EXPECT_LT(tau.segment<3>(3 * i).dot(dq), 0.0) << "damping dissipates, leg " << i;
  }
}

TEST(Flight, TargetVelocityMatchesFiniteDifferencesOfTheTarget) {
  for (const bool follow : {false, true}) {
    SCOPED_TRACE(follow ? "swing follows the roll" : "swing in H");
    FlightParams p;
    p.swing_time = 0.2;
    p.swing_follows_roll = follow;
    FlightController flight(p, testing::Aliengo());
    RobotState s = TakeoffState();
    flight.Begin(s, 1.0, FlightAim{/*t_hit=*/s.t});  // no attitude servo
    s.t = 1.0;
    flight.Compute(s);  // latch the swing start
    // Mid-swing, the trunk turning about all three body axes.
    s.w_B = Eigen::Vector3d(0.4, -1.1, 0.7);
    const double t_mid = 1.0 + 0.37 * p.swing_time;
    auto at = [&](double tau) {
      RobotState r = s;
      r.t = t_mid + tau;
      r.q_WB = Turn(s.q_WB, s.w_B, tau);
      return r;
    };
    for (int i = 0; i < kNumLegs; ++i) {
      Eigen::Vector3d v_des;
      flight.FootTarget_B(i, at(0.0), &v_des);
      const double h = 1e-6;
      const Eigen::Vector3d fd =
          (flight.FootTarget_B(i, at(h)) - flight.FootTarget_B(i, at(-h))) / (2.0 * h);
      EXPECT_NEAR((v_des - fd).norm(), 0.0, 1e-7) << "leg " << i;
      EXPECT_GT(v_des.norm(), 0.05);  // the check is not vacuous
    }
  }
}

// The attitude servo (flight.h): δ̇_φ = k_φ (φ + λ ω_x − φ_h) on every hip and
// δ̇_θ = k_θ (θ + λ ω_y − θ_ref(t + λ)) on every thigh until the hit, clamped, then held. A trunk
// turned beyond the plan's turns the legs the same way (the trunk then turns back:
// tests/sim/lateral_test.cc and the Table I figures in the README show it in MuJoCo).
TEST(Flight, AttitudeServoTurnsHipsAndThighsByTheIntegratedErrorUntilTheHit) {
  FlightParams p;
  const double latency = 0.008;  // s
  const FlightAim aim{/*t_hit=*/1.1, /*roll=*/0.004, /*pitch=*/0.2, /*pitch_rate=*/1.5};
  FlightController flight(p, testing::Aliengo(), latency);
  RobotState takeoff = TakeoffState();  // t = 1.0, dq = 0: q0 = q
  const double roll = 0.01, pitch = 0.12;  // both above the aim (θ_ref ≈ 0.09 rad)
  takeoff.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) *
                                    Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                                    Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
  flight.Begin(takeoff, aim.t_hit + p.impedance_delay, aim);
  RobotState s = takeoff;
  s.w_B = Eigen::Vector3d(-0.05, 0.8, 0.0);
  const double lead = latency + p.attitude_servo_lag;
  Eigen::Vector2d expected = Eigen::Vector2d::Zero();
  for (int tick = 1; tick <= 5; ++tick) {
    s.t = takeoff.t + 0.002 * tick;
    const Vector12d tau = flight.Compute(s).tau;
    const double pitch_ref = aim.pitch - aim.pitch_rate * (aim.t_hit - s.t - lead);
    expected[0] += p.attitude_servo_gain[0] * 0.002 * (roll + lead * -0.05 - aim.roll);
    expected[1] += p.attitude_servo_gain[1] * 0.002 * (pitch + lead * 0.8 - pitch_ref);
    EXPECT_NEAR((flight.servo_offset() - expected).norm(), 0.0, 1e-12);
    for (int k = 0; k < kNumJoints; ++k) {
      const int j = k % 3;
      EXPECT_NEAR(tau[k], j < 2 ? p.freeze_kp[j] * expected[j] : 0.0, 1e-9) << "joint " << k;
    }
  }
  EXPECT_GT(expected[0], 0.0);  // φ above φ_h turns the hips towards +x
  EXPECT_GT(expected[1], 0.0);  // θ above its reference turns the thighs towards +y

  s.t = 1.09;  // a long tick saturates δ
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.5, Eigen::Vector3d::UnitX()));
  s.w_B.setZero();
  flight.Compute(s);
  EXPECT_DOUBLE_EQ(flight.servo_offset()[0], p.attitude_servo_max[0]);
  EXPECT_DOUBLE_EQ(flight.servo_offset()[1], -p.attitude_servo_max[1]);  // θ = 0 below its ref.
  const Eigen::Vector2d held = flight.servo_offset();
  s.t = 1.105;  // after the hit δ is held, whatever the attitude
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitX()));
  flight.Compute(s);
  EXPECT_EQ(flight.servo_offset(), held);

  p.attitude_servo_gain = {0.0, 0.0};  // off
  FlightController off(p, testing::Aliengo(), latency);
  off.Begin(takeoff, aim.t_hit + p.impedance_delay, aim);
  s.t = 1.05;
  off.Compute(s);
  EXPECT_EQ(off.servo_offset(), Eigen::Vector2d::Zero());
}

TEST(Flight, ComputeBeforeBeginThrows) {
  FlightController flight(FlightParams{}, testing::Aliengo());
  EXPECT_THROW(flight.Compute(PoseState(0.0, 0.3)), std::logic_error);
}

}  // namespace
}  // namespace bbq
