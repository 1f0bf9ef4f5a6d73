// JumpMpc without a simulator: dynamic horizon, discretisation, hover, push, torque mapping.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <stdexcept>

#include "../test_setup.h"
#include "bbq/control/jump_mpc.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"
#include "bbq/model/srbm3d.h"
#include "bbq/qp/ipopt_qp.h"

namespace bbq {
namespace {

constexpr double kHeight = 0.30;  // m, hip-to-foot height of the test stance

// Standing still, level, feet under the thigh joints and on the ground, all in contact.
RobotState Standing(const RobotParams& robot) {
  const LegKinematics kin(robot);
  RobotState s;
  s.t = 1.0;
  const Eigen::Vector3d q_leg = kin.StandJoints(kHeight);
  for (int i = 0; i < kNumLegs; ++i) s.q.segment<3>(3 * i) = q_leg;
  s.p_WB = Eigen::Vector3d(0.0, 0.0, kHeight + robot.foot_radius);
  s.contact = {true, true, true, true};
  return s;
}

JumpReference Constant(const Srbm3d::State& x, double t0, double t_takeoff) {
  JumpReference ref;
  ref.t = {t0, t_takeoff};
  ref.x = {x, x};
  ref.t_takeoff = t_takeoff;
  return ref;
}

double TotalFz(const JointCommand& c) {
  double f = 0.0;
  for (const auto& g : c.grf_W) f += g.z();
  return f;
}

TEST(JumpMpc, DynamicHorizonLandsOnTakeoff) {
  int h = 0;
  double dt = 0.0;
  JumpMpc::DynamicHorizon(0.2, 10, 0.01, &h, &dt);
  EXPECT_EQ(h, 10);
  EXPECT_DOUBLE_EQ(dt, 0.02);
  JumpMpc::DynamicHorizon(0.05, 10, 0.01, &h, &dt);
  EXPECT_EQ(h, 5);
  EXPECT_NEAR(dt, 0.01, 1e-15);
  JumpMpc::DynamicHorizon(0.057, 10, 0.01, &h, &dt);
  EXPECT_EQ(h, 5);
  EXPECT_NEAR(h * dt, 0.057, 1e-15);  // last knot exactly on t_t
  EXPECT_GE(dt, 0.01);
  JumpMpc::DynamicHorizon(0.004, 10, 0.01, &h, &dt);  // less than one knot left: still on t_t
  EXPECT_EQ(h, 1);
  EXPECT_DOUBLE_EQ(dt, 0.004);
  JumpMpc::DynamicHorizon(0.0002, 10, 0.01, &h, &dt);  // but never shorter than 1 ms
  EXPECT_EQ(h, 1);
  EXPECT_DOUBLE_EQ(dt, 1e-3);
  JumpMpc::DynamicHorizon(-0.1, 10, 0.01, &h, &dt);
  EXPECT_EQ(h, 1);
  EXPECT_DOUBLE_EQ(dt, 1e-3);
}

TEST(JumpMpc, LinkFeedforwardHoldsTheLegsWeightOnAStillReference) {
  // A still reference: no joint motion, so the feedforward is the weight of the thigh and the
  // calf carried by the joints, Σ J_cᵀ R_WBᵀ m g ẑ, and nothing for rotors or friction.
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  JumpMpcParams with, without;
  without.link_feedforward = false;
  JumpMpc a(with, robot, world), b(without, robot, world);
  RobotState s = Standing(robot);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));
  const Srbm3d::State x = a.MeasuredState(s);
  const JointCommand ca = a.Compute(s, Constant(x, s.t, s.t + 0.2), s.t);
  const JointCommand cb = b.Compute(s, Constant(x, s.t, s.t + 0.2), s.t);
  const LegKinematics kin(robot);
  const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d q = s.q.segment<3>(3 * i);
    Eigen::Vector3d expected = Eigen::Vector3d::Zero();
    const Eigen::Vector3d g_B = R_WB.transpose() * Eigen::Vector3d(0, 0, world.gravity);
    Eigen::Matrix3d J;
    kin.LinkPoint(i, 1, q, Eigen::Vector3d(robot.thigh_com_x, 0, robot.thigh_com_z), &J);
    expected += J.transpose() * (robot.thigh_mass * g_B);
    kin.LinkPoint(i, 2, q, Eigen::Vector3d(robot.calf_com_x, 0, robot.calf_com_z), &J);
    expected += J.transpose() * (robot.calf_mass * g_B);
    // Same QP in both (same state and reference): the difference is the feedforward alone.
    EXPECT_LE((ca.grf_W[i] - cb.grf_W[i]).norm(), 1e-9);
    EXPECT_LE((ca.tau.segment<3>(3 * i) - cb.tau.segment<3>(3 * i) - expected).norm(), 1e-6)
        << "leg " << i;
    EXPECT_GT(expected.norm(), 0.1);  // N m: the legs' weight is not negligible
  }
}

TEST(JumpMpc, ClosedFormZohMatchesMatrixExponential) {
  const Srbm3d model(testing::Aliengo(), testing::Aliengo().mass);
  Srbm3d::FootVectors r;
  for (int i = 0; i < 4; ++i)
    r[i] = Eigen::Vector3d(0.2 * (i < 2 ? 1 : -1), 0.1 * (i % 2 ? 1 : -1), -0.3);
  Srbm3d::StateMatrix A, Ad, Ad_ref;
  Srbm3d::InputMatrix B, Bd, Bd_ref;
  model.Continuous(0.7, r, &A, &B);
  JumpMpc::DiscretizeSrbm(A, B, 0.02, &Ad, &Bd);
  Srbm3d::DiscretizeZoh(A, B, 0.02, &Ad_ref, &Bd_ref);
  EXPECT_LE((Ad - Ad_ref).lpNorm<Eigen::Infinity>(), 1e-12);
  EXPECT_LE((Bd - Bd_ref).lpNorm<Eigen::Infinity>(), 1e-12);
}

TEST(JumpMpc, HoverCarriesTheModelWeightAndTorquesAreMinusJtRtF) {
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  JumpMpcParams params;
  // The leg feedforward off: the pure force-to-torque map (its terms are tested below).
  params.rotor_feedforward = false;
  params.link_feedforward = false;
  params.joint_damping = params.joint_friction = 0.0;
  JumpMpc mpc(params, robot, world);
  RobotState s = Standing(robot);
  // A slightly rotated trunk, so that R_WB matters in τ = −Jᵀ R_WBᵀ f.
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitY()));
  const Srbm3d::State x = mpc.MeasuredState(s);
  const JointCommand cmd = mpc.Compute(s, Constant(x, s.t, s.t + 0.2), s.t);
  ASSERT_EQ(mpc.last().qp.status, qp::QpStatus::kSolved);
  EXPECT_EQ(mpc.last().horizon, 10);
  EXPECT_NEAR(TotalFz(cmd), robot.mass * world.gravity, 0.01 * robot.mass * world.gravity);
  // Torques against a finite-difference Jacobian of the foot position.
  const LegKinematics kin(robot);
  const Eigen::Matrix3d R_WB = s.q_WB.toRotationMatrix();
  constexpr double kStep = 1e-6;  // rad
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d q = s.q.segment<3>(3 * i);
    Eigen::Matrix3d J;
    for (int j = 0; j < 3; ++j) {
      Eigen::Vector3d dq = Eigen::Vector3d::Zero();
      dq(j) = kStep;
      J.col(j) = (kin.FootPosition(i, q + dq) - kin.FootPosition(i, q - dq)) / (2 * kStep);
    }
    const Eigen::Vector3d expected = -J.transpose() * R_WB.transpose() * cmd.grf_W[i];
    EXPECT_LE((cmd.tau.segment<3>(3 * i) - expected).lpNorm<Eigen::Infinity>(), 1e-5)
        << "leg " << i;
    // Extending the leg (foot 1 cm lower in B) against an upward ground force is positive
    // work done by the motors: τ · Δq > 0.
    Eigen::Vector3d q_ext;
    ASSERT_TRUE(
        kin.InverseKinematics(i, kin.FootPosition(i, q) - Eigen::Vector3d(0, 0, 0.01), &q_ext));
    EXPECT_GT(cmd.tau.segment<3>(3 * i).dot(q_ext - q), 0.0) << "leg " << i;
  }
}

TEST(JumpMpc, ReferenceAbovePushesHarder) {
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  JumpMpcParams params;
  JumpMpc mpc(params, robot, world);
  const RobotState s = Standing(robot);
  const Srbm3d::State x = mpc.MeasuredState(s);
  const double hover = TotalFz(mpc.Compute(s, Constant(x, s.t, s.t + 0.2), s.t));
  Srbm3d::State above = x;
  above(Srbm3d::kPos + 2) += 0.1;
  above(Srbm3d::kVel + 2) = 1.0;
  const JointCommand push = mpc.Compute(s, Constant(above, s.t, s.t + 0.2), s.t);
  ASSERT_EQ(mpc.last().qp.status, qp::QpStatus::kSolved);
  EXPECT_GT(TotalFz(push), 1.3 * hover);
  for (const auto& f : push.grf_W) {
    EXPECT_LE(f.z(), params.force_max + 1e-6);
    EXPECT_LE(std::abs(f.x()), params.friction * f.z() + 1e-6);
  }
}

// The QP solver is a plug-in (qp/qp_solver.h): IPOPT, the reference, in place of the dense
// active-set solver gives the same forces and torques on a push whose force caps and friction
// rows are active (a forward push with force_max below the push's need).
TEST(JumpMpc, AnotherQpSolverPlugsIn) {
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  JumpMpcParams params;
  params.force_max = 0.4 * robot.mass * world.gravity;  // N, per foot: caps the push
  JumpMpc dense(params, robot, world);
  JumpMpc ipopt(params, robot, world, 0.0, std::make_unique<qp::IpoptQpSolver>());
  EXPECT_STREQ(dense.solver().name(), "dense_active_set");
  EXPECT_STREQ(ipopt.solver().name(), "ipopt");
  const RobotState s = Standing(robot);
  Srbm3d::State push = dense.MeasuredState(s);
  push(Srbm3d::kPos + 2) += 0.1;
  push(Srbm3d::kVel + 0) = 1.5;
  push(Srbm3d::kVel + 2) = 1.5;
  const JointCommand a = dense.Compute(s, Constant(push, s.t, s.t + 0.2), s.t);
  const JointCommand b = ipopt.Compute(s, Constant(push, s.t, s.t + 0.2), s.t);
  ASSERT_EQ(dense.last().qp.status, qp::QpStatus::kSolved);
  ASSERT_EQ(ipopt.last().qp.status, qp::QpStatus::kSolved);
  EXPECT_GT(dense.last().qp.active_constraints, 0);
  EXPECT_LT(ipopt.last().qp.kkt_residual, 1e-6);
  for (int i = 0; i < kNumLegs; ++i) {
    EXPECT_NEAR(a.grf_W[i].z(), params.force_max, 1e-3) << "leg " << i << ": the cap binds";
    EXPECT_LT((a.grf_W[i] - b.grf_W[i]).norm(), 1e-4) << "leg " << i;
  }
  EXPECT_LT((a.tau - b.tau).lpNorm<Eigen::Infinity>(), 1e-4);
}

// Run at a lower rate than the loop (resolve_period): the ticks after a solve apply that solve's
// forces for their knot, mapped to torques at each tick's state; it solves again after a gap
// in the ticks, with another set of feet in contact, or past the solve's horizon.
TEST(JumpMpc, HeldTicksApplyTheLastSolvesForcesAtTheirKnot) {
  constexpr double kHold = 1.0;  // s, resolve_period: longer than the horizon
  const RobotParams robot = testing::Aliengo();
  JumpMpcParams params;
  JumpMpc mpc(params, robot, WorldParams{});
  RobotState s = Standing(robot);
  // A push from rest to 0.8 m/s up over the 0.1 s to take-off: 10 knots of 10 ms, each asking
  // for another force.
  const Srbm3d::State rest = mpc.MeasuredState(s);
  Srbm3d::State up = rest;
  up(Srbm3d::kPos + 2) += 0.04;
  up(Srbm3d::kVel + 2) = 0.8;
  JumpReference ref = Constant(rest, s.t, s.t + 0.1);
  ref.x.back() = up;
  const JointCommand solved = mpc.Compute(s, ref, s.t, kHold);  // nothing to hold: solves
  ASSERT_EQ(mpc.last().qp.status, qp::QpStatus::kSolved);
  EXPECT_FALSE(mpc.last().held);
  ASSERT_EQ(mpc.last().horizon, 10);
  const double t0 = s.t;
  // 3 ms later, another leg pose: knot 0's forces, at this state's Jacobians.
  RobotState later = s;
  later.t = t0 + 0.003;
  const LegKinematics kin(robot);
  for (int i = 0; i < kNumLegs; ++i) later.q.segment<3>(3 * i) = kin.StandJoints(kHeight - 0.01);
  const JointCommand held = mpc.Compute(later, ref, later.t, kHold);
  EXPECT_TRUE(mpc.last().held);
  for (int i = 0; i < kNumLegs; ++i) {
    EXPECT_EQ(held.grf_W[i], solved.grf_W[i]) << "leg " << i;
    const Eigen::Matrix3d J = kin.FootJacobian(i, later.q.segment<3>(3 * i));
    const Eigen::Vector3d minus_jt_f = -J.transpose() * held.grf_W[i];
    EXPECT_GT((held.tau.segment<3>(3 * i) - solved.tau.segment<3>(3 * i)).norm(), 1e-3);
    // The leg feedforward is small beside the force's torque on this still reference.
    EXPECT_LT((held.tau.segment<3>(3 * i) - minus_jt_f).norm(), 0.2 * minus_jt_f.norm() + 1.0)
        << "leg " << i;
  }
  // Held to the end of knot 0 (its 10 ms), then knot 1's forces: other ones on this push.
  JointCommand c;
  for (int k = 4; k <= 14; ++k) {
    later.t = t0 + 1e-3 * k;
    c = mpc.Compute(later, ref, later.t, kHold);
    ASSERT_TRUE(mpc.last().held) << k;
    if (k <= 9) {
      EXPECT_EQ(c.grf_W[kFR], solved.grf_W[kFR]) << k;
    }
  }
  EXPECT_GT((c.grf_W[kFR] - solved.grf_W[kFR]).norm(), 1e-3);
  // Another set of feet in contact: solved again.
  later.t += 1e-3;
  later.contact = {true, false, true, true};
  mpc.Compute(later, ref, later.t, kHold);
  EXPECT_FALSE(mpc.last().held);
  // A gap in the ticks: solved again.
  later.t += 0.05;
  mpc.Compute(later, ref, later.t, kHold);
  EXPECT_FALSE(mpc.last().held);
  // resolve_period 0 always solves.
  later.t += 1e-3;
  mpc.Compute(later, ref, later.t, 0.0);
  EXPECT_FALSE(mpc.last().held);
  EXPECT_EQ(mpc.last().qp.status, qp::QpStatus::kSolved);
}

TEST(JumpMpc, FeetOutOfContactGetNothing) {
  const RobotParams robot = testing::Aliengo();
  JumpMpc mpc(JumpMpcParams{}, robot, WorldParams{});
  RobotState s = Standing(robot);
  s.contact = {true, false, true, true};
  const Srbm3d::State x = mpc.MeasuredState(s);
  const JointCommand cmd = mpc.Compute(s, Constant(x, s.t, s.t + 0.1), s.t);
  ASSERT_EQ(mpc.last().qp.status, qp::QpStatus::kSolved);
  EXPECT_EQ(cmd.grf_W[kFL], Eigen::Vector3d::Zero());
  EXPECT_EQ(cmd.tau.segment<3>(3 * kFL), Eigen::Vector3d::Zero());
  EXPECT_GT(cmd.grf_W[kFR].z(), 0.0);
  s.contact = {false, false, false, false};
  const JointCommand none = mpc.Compute(s, Constant(x, s.t, s.t + 0.1), s.t);
  EXPECT_NE(mpc.last().qp.status, qp::QpStatus::kSolved);
  EXPECT_EQ(none.tau, Vector12d::Zero());
}

TEST(JumpMpc, ReferenceFromPlanAndInterpolation) {
  Plan plan;
  plan.t = {0.08, 0.18, 0.28};
  plan.t_takeoff = 0.28;
  Vector6d a, b, c;
  a << 0.0, 0.30, 0.0, 0.0, 0.0, 0.0;
  b << 0.05, 0.38, 0.1, 0.5, 1.0, 0.4;
  c << 0.12, 0.46, 0.2, 0.9, 1.6, 0.5;
  plan.states = {a, b, c};
  const JumpReference ref = JumpReferenceFromPlan(plan, 2.0, 9.81);
  EXPECT_DOUBLE_EQ(ref.t_takeoff, 2.28);
  const Srbm3d::State mid = ref.At(2.13);  // halfway between knots 0 and 1
  EXPECT_NEAR(mid(Srbm3d::kPos + 0), 0.025, 1e-12);
  EXPECT_NEAR(mid(Srbm3d::kPos + 2), 0.34, 1e-12);
  EXPECT_NEAR(mid(Srbm3d::kTheta + 1), 0.05, 1e-12);
  EXPECT_NEAR(mid(Srbm3d::kOmega + 1), 0.2, 1e-12);
  EXPECT_NEAR(mid(Srbm3d::kVel + 2), 0.5, 1e-12);
  EXPECT_DOUBLE_EQ(mid(Srbm3d::kGravity), 9.81);
  EXPECT_EQ(ref.At(0.0), ref.x.front());
  EXPECT_EQ(ref.At(5.0), ref.x.back());
  JumpReference bad = ref;
  bad.t[1] = bad.t[0];
  EXPECT_THROW(bad.Validate(), std::invalid_argument);
  EXPECT_THROW(JumpReferenceFromPlan(Plan{}, 0.0, 9.81), std::invalid_argument);
}

TEST(JumpMpc, MeasuredStateIsTheCom) {
  JumpMpcParams p;
  p.com_offset = {0.01, -0.02, 0.03};
  const JumpMpc mpc(p, testing::Aliengo(), WorldParams{});
  RobotState s;
  const double roll = 0.1, pitch = -0.2, yaw = 0.3;
  s.q_WB = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX());
  s.p_WB = Eigen::Vector3d(1.0, 2.0, 0.3);
  s.v_WB = Eigen::Vector3d(0.5, 0.0, 1.0);
  s.w_B = Eigen::Vector3d(0.0, 2.0, 0.0);
  const Srbm3d::State x = mpc.MeasuredState(s);
  EXPECT_NEAR(x(Srbm3d::kTheta + 0), roll, 1e-12);
  EXPECT_NEAR(x(Srbm3d::kTheta + 1), pitch, 1e-12);
  EXPECT_NEAR(x(Srbm3d::kTheta + 2), yaw, 1e-12);
  const Eigen::Matrix3d R = s.q_WB.toRotationMatrix();
  const Eigen::Vector3d c_B(0.01, -0.02, 0.03);
  EXPECT_LE((x.segment<3>(Srbm3d::kPos) - (s.p_WB + R * c_B)).norm(), 1e-12);
  EXPECT_LE((x.segment<3>(Srbm3d::kOmega) - R * s.w_B).norm(), 1e-12);
  // Velocity of the CoM point by finite differences of its position along the motion.
  constexpr double kDt = 1e-7;  // s
  const Eigen::Matrix3d R_next =
      R * Eigen::AngleAxisd(kDt * s.w_B.norm(), s.w_B.normalized()).toRotationMatrix();
  const Eigen::Vector3d v_fd = ((s.p_WB + kDt * s.v_WB + R_next * c_B) - (s.p_WB + R * c_B)) / kDt;
  EXPECT_LE((x.segment<3>(Srbm3d::kVel) - v_fd).norm(), 1e-6);
  EXPECT_DOUBLE_EQ(x(Srbm3d::kGravity), WorldParams{}.gravity);
}

TEST(JumpMpc, BadParametersThrow) {
  JumpMpcParams p;
  p.terminal_scale = 0.5;
  EXPECT_THROW(JumpMpc(p, testing::Aliengo(), WorldParams{}), std::invalid_argument);
  p = JumpMpcParams{};
  p.horizon = 0;
  EXPECT_THROW(JumpMpc(p, testing::Aliengo(), WorldParams{}), std::invalid_argument);
}

// The hit roll (plan.h hit_roll, the lateral rule): the reference's roll rises over the stance
// from 0 to φ_h, at rest at both ends, its rate the derivative of its angle; the first-order
// lateral landing of the reference at take-off is the plan's lateral shift.
TEST(JumpMpc, ReferenceFromPlanCarriesTheHitRoll) {
  Plan plan;
  Vector6d s;
  s << 0.0, 0.30, 0.0, 0.0, 0.0, 0.0;
  for (int k = 0; k <= 10; ++k) {
    plan.t.push_back(0.08 + 0.03 * k);
    plan.states.push_back(s);
  }
  plan.t_takeoff = plan.t.back();
  plan.t_hit = plan.t_takeoff + 0.2;
  plan.lateral_landing_gain = -6.0;  // m/rad
  plan.lateral_shift = 0.05;         // m
  plan.hit_roll = plan.lateral_shift / plan.lateral_landing_gain;
  const JumpReference ref = JumpReferenceFromPlan(plan, 1.0, 9.81);
  const Srbm3d::State first = ref.x.front(), last = ref.x.back();
  EXPECT_EQ(first(Srbm3d::kTheta + 0), 0.0);
  EXPECT_EQ(first(Srbm3d::kOmega + 0), 0.0);
  EXPECT_NEAR(last(Srbm3d::kTheta + 0), plan.hit_roll, 1e-15);
  EXPECT_NEAR(last(Srbm3d::kOmega + 0), 0.0, 1e-15);
  EXPECT_NEAR(ref.lateral_landing_gradient.dot(last), plan.lateral_shift, 1e-12);
  // ω_x is the derivative of Θ_x (finite differences of the smoothstep at the inner knots).
  for (size_t k = 1; k + 1 < ref.x.size(); ++k) {
    const double slope = (ref.x[k + 1](Srbm3d::kTheta) - ref.x[k - 1](Srbm3d::kTheta)) /
                         (ref.t[k + 1] - ref.t[k - 1]);
    EXPECT_NEAR(ref.x[k](Srbm3d::kOmega), slope, 0.03 * std::abs(plan.hit_roll) / 0.3)
        << "knot " << k;
  }
  // No roll wanted: the reference is the planar plan's exactly (the sagittal plane).
  plan.hit_roll = 0.0;
  const JumpReference flat = JumpReferenceFromPlan(plan, 1.0, 9.81);
  for (const Srbm3d::State& x : flat.x) {
    EXPECT_EQ(x(Srbm3d::kTheta + 0), 0.0);
    EXPECT_EQ(x(Srbm3d::kOmega + 0), 0.0);
    EXPECT_EQ(x(Srbm3d::kPos + 1), 0.0);
    EXPECT_EQ(x(Srbm3d::kVel + 1), 0.0);
  }
  EXPECT_EQ(flat.stance_lateral_shift, 0.0);
  // A sideways motion (model/lateral_motion.h): y and ẏ at every knot are the motion's, from
  // the plan's t_jump, with the plan's CoM height; the MPC's roll weight sees how far it moves.
  plan.lateral_moves = true;
  plan.t_jump = plan.t.front();
  const Vector6d& x0 = plan.states.front();
  const Vector6d& xt = plan.states.back();
  plan.lateral =
      PlanLateralMotion(LateralLimits{}, 9.81, 0.002, 0.0, 0.0, x0(1), x0(4), xt(1), xt(4),
                        plan.t_takeoff - plan.t_jump, plan.t_hit - plan.t_takeoff, 0.08);
  ASSERT_GT(std::abs(plan.lateral.takeoff_y - 0.002), 0.005);
  const JumpReference side = JumpReferenceFromPlan(plan, 1.0, 9.81);
  for (size_t k = 0; k < side.x.size(); ++k) {
    double y, vy;
    plan.lateral.AtStance(plan.t[k] - plan.t_jump, plan.states[k](1), plan.states[k](4), &y, &vy);
    EXPECT_EQ(side.x[k](Srbm3d::kPos + 1), y) << k;
    EXPECT_EQ(side.x[k](Srbm3d::kVel + 1), vy) << k;
  }
  EXPECT_NEAR(side.x.back()(Srbm3d::kPos + 1), plan.lateral.takeoff_y, 1e-12);
  EXPECT_NEAR(side.stance_lateral_shift, std::abs(plan.lateral.takeoff_y - 0.002), 1e-15);
}

// The MPC in closed loop with the SRBM it models (no simulator): the robot stands on its four
// feet (fixed on the ground, the legs follow by inverse kinematics) through a 0.3 s "stance" to a
// take-off; the plan asks for the hit roll φ_h. The roll at the hit (φ_t + ω_x (t_h − t_t), the
// flight keeps the rate) must have φ_h's sign and size; without a hit roll it stays level.
double HitRollOfTheMpc(double hit_roll) {
  const RobotParams robot = testing::Aliengo();
  const WorldParams world;
  const JumpMpcParams params;
  JumpMpc mpc(params, robot, world);
  const LegKinematics kin(robot);
  const Srbm3d model(robot, robot.mass);
  RobotState s = Standing(robot);
  s.t = 0.0;
  s.has_centroidal = true;
  const Eigen::Matrix3d I_B =
      Eigen::Vector3d(robot.inertia_xx, robot.inertia_yy, robot.inertia_zz).asDiagonal();
  s.Ic_W = I_B;
  Srbm3d::FootVectors foot_centre;  // W, fixed
  for (int i = 0; i < kNumLegs; ++i)
    foot_centre[i] = s.p_WB + kin.FootPosition(i, s.q.segment<3>(3 * i));
  Srbm3d::State x = Srbm3d::State::Zero();
  x.segment<3>(Srbm3d::kPos) = s.p_WB;
  x(Srbm3d::kGravity) = world.gravity;

  Plan plan;  // standing still from t = 0 to the take-off at 0.3 s, the hit 0.2 s later
  Vector6d planar;
  planar << x(Srbm3d::kPos + 0), x(Srbm3d::kPos + 2), 0.0, 0.0, 0.0, 0.0;
  for (int k = 0; k <= 10; ++k) {
    plan.t.push_back(0.03 * k);
    plan.states.push_back(planar);
  }
  plan.t_takeoff = plan.t.back();
  plan.t_hit = plan.t_takeoff + 0.2;
  plan.lateral_landing_gain = -6.0;  // m/rad
  plan.hit_roll = hit_roll;
  plan.lateral_shift = hit_roll * plan.lateral_landing_gain;
  const JumpReference ref = JumpReferenceFromPlan(plan, 0.0, world.gravity);

  constexpr double kDt = 1e-3;  // s, the control tick
  constexpr int kSub = 10;      // Euler substeps of the model per tick
  for (double t = 0.0; t < plan.t_takeoff - 1e-9; t += kDt) {
    // The robot state of the SRBM state: trunk = CoM, legs to the fixed feet.
    const Eigen::Vector3d th = x.segment<3>(Srbm3d::kTheta);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(th.z(), Eigen::Vector3d::UnitZ()) *
                               Eigen::AngleAxisd(th.y(), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(th.x(), Eigen::Vector3d::UnitX()))
                                  .toRotationMatrix();
    s.t = t;
    s.q_WB = Eigen::Quaterniond(R);
    s.p_WB = s.com_W = x.segment<3>(Srbm3d::kPos);
    s.v_WB = s.vcom_W = x.segment<3>(Srbm3d::kVel);
    s.w_B = R.transpose() * x.segment<3>(Srbm3d::kOmega);
    s.Ic_W = R * I_B * R.transpose();
    s.L_W = s.Ic_W * x.segment<3>(Srbm3d::kOmega);
    for (int i = 0; i < kNumLegs; ++i) {
      Eigen::Vector3d q;
      EXPECT_TRUE(kin.InverseKinematics(i, R.transpose() * (foot_centre[i] - s.p_WB), &q));
      s.q.segment<3>(3 * i) = q;
    }
    const JointCommand cmd = mpc.Compute(s, ref, t);
    EXPECT_EQ(mpc.last().qp.status, qp::QpStatus::kSolved) << "t = " << t;
    Srbm3d::Input u;
    for (int i = 0; i < kNumLegs; ++i) u.segment<3>(3 * i) = cmd.grf_W[i];
    for (int k = 0; k < kSub; ++k) {
      Srbm3d::FootVectors r;
      for (int i = 0; i < kNumLegs; ++i)
        r[i] =
            foot_centre[i] - Eigen::Vector3d(0, 0, robot.foot_radius) - x.segment<3>(Srbm3d::kPos);
      x += (kDt / kSub) * model.Derivative(x(Srbm3d::kTheta + 2), r, x, u);
    }
  }
  return x(Srbm3d::kTheta + 0) + x(Srbm3d::kOmega + 0) * (plan.t_hit - plan.t_takeoff);
}

TEST(JumpMpc, LateralShiftRollsTheTrunkToTheHitRoll) {
  constexpr double kRoll = 0.02;  // rad: 12 cm of landing at 6 m/rad
  const double plus = HitRollOfTheMpc(kRoll), minus = HitRollOfTheMpc(-kRoll);
  const double level = HitRollOfTheMpc(0.0);
  EXPECT_NEAR(plus, kRoll, 0.15 * kRoll);
  EXPECT_NEAR(minus, -kRoll, 0.15 * kRoll);
  EXPECT_LT(std::abs(level), 0.05 * kRoll);
}

}  // namespace
}  // namespace bbq
