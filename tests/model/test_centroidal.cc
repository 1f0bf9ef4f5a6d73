// model/centroidal.h without a simulator: the CoM velocity is the derivative of the CoM along a
// motion (central differences), the angular momentum of the locked robot turning rigidly is
// Ic ω, neither depends on where the robot is or how fast it translates, and a bad description
// is refused. (tests/sim/centroidal_vs_mujoco_test.cc compares the figures with MuJoCo's.)
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <random>
#include <stdexcept>

#include "../test_setup.h"
#include "bbq/model/centroidal.h"

namespace bbq {
namespace {

const CentroidalModel& Model() {
  static const CentroidalModel model(testing::Aliengo().bodies);
  return model;
}

BaseJointState RandomState(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  BaseJointState x;
  x.p_WB = Eigen::Vector3d(u(rng), u(rng), 0.5 + u(rng));
  x.q_WB = Eigen::Quaterniond(u(rng), u(rng), u(rng), u(rng)).normalized();
  x.v_WB = 2.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  x.w_B = 5.0 * Eigen::Vector3d(u(rng), u(rng), u(rng));
  for (int k = 0; k < 12; ++k) {
    x.q[k] = 2.0 * u(rng);
    x.dq[k] = 10.0 * u(rng);
  }
  return x;
}

// The state after moving for `t` at the constant rates of `x`: the base origin along v_WB, the
// trunk turning at w_B (body frame: q(t) = q exp(w_B t)), the joints at dq.
BaseJointState Advance(const BaseJointState& x, double t) {
  BaseJointState y = x;
  y.p_WB = x.p_WB + t * x.v_WB;
  const double a = x.w_B.norm() * t;
  y.q_WB = x.q_WB * Eigen::Quaterniond(Eigen::AngleAxisd(a, x.w_B.normalized()));
  y.q = x.q + t * x.dq;
  return y;
}

TEST(Centroidal, ComVelocityIsTheDerivativeOfTheCom) {
  std::mt19937 rng(3);
  const double h = 1e-6;  // s
  for (int n = 0; n < 50; ++n) {
    const BaseJointState x = RandomState(rng);
    const Eigen::Vector3d fd =
        (Model().Compute(Advance(x, h)).com_W - Model().Compute(Advance(x, -h)).com_W) / (2 * h);
    const Eigen::Vector3d vcom = Model().Compute(x).vcom_W;
    EXPECT_LT((vcom - fd).norm(), 1e-7) << vcom.transpose() << " vs " << fd.transpose();
    EXPECT_GT((vcom - x.v_WB).norm(), 1e-3);  // the legs and the turn count: not the base's
  }
}

// The locked robot (dq = 0) turning as one rigid body at ω about any point: L = Ic ω, and the
// CoM's velocity is the rigid-body velocity of the CoM point, v_WB + ω × (c − p_WB).
TEST(Centroidal, LockedRobotTurningRigidlyHasLEqualIcOmega) {
  std::mt19937 rng(5);
  for (int n = 0; n < 50; ++n) {
    BaseJointState x = RandomState(rng);
    x.dq.setZero();
    const CentroidalState c = Model().Compute(x);
    const Eigen::Vector3d w_W = x.q_WB.normalized() * x.w_B;
    EXPECT_LT((c.L_W - c.Ic_W * w_W).norm(), 1e-12 * (1.0 + c.L_W.norm()));
    EXPECT_LT((c.vcom_W - (x.v_WB + w_W.cross(c.com_W - x.p_WB))).norm(), 1e-12);
    EXPECT_GT(c.L_W.norm(), 0.1);
  }
}

// About the CoM, L and Ic do not depend on where the robot is or on a uniform translation
// velocity; the CoM moves with the base.
TEST(Centroidal, InvariantUnderTranslation) {
  std::mt19937 rng(9);
  const Eigen::Vector3d dp(3.0, -2.0, 1.0), dv(1.5, 0.5, -2.0);
  for (int n = 0; n < 20; ++n) {
    const BaseJointState x = RandomState(rng);
    BaseJointState y = x;
    y.p_WB += dp;
    y.v_WB += dv;
    const CentroidalState a = Model().Compute(x), b = Model().Compute(y);
    EXPECT_LT((b.com_W - a.com_W - dp).norm(), 1e-12);
    EXPECT_LT((b.vcom_W - a.vcom_W - dv).norm(), 1e-12);
    EXPECT_LT((b.L_W - a.L_W).norm(), 1e-12);
    EXPECT_LT((b.Ic_W - a.Ic_W).norm(), 1e-12);
  }
}

// At q = 0, level, at rest: the CoM is the mass-weighted mean of the bodies' CoMs (the frames
// are parallel, each body's origin the sum of the origins above it), L = 0.
TEST(Centroidal, StandingStillAtZeroJoints) {
  const CentroidalModel& m = Model();
  const CentroidalState c = m.Compute(BaseJointState{});
  Eigen::Vector3d mc = Eigen::Vector3d::Zero();
  double mass = 0.0;
  for (int k = 0; k < CentroidalModel::kNumBodies; ++k) {
    Eigen::Vector3d p = Eigen::Vector3d::Zero();
    for (int b = k; b > 0; b = m.body(b).parent) p += m.body(b).origin;
    mc += m.body(k).mass * (p + m.body(k).com);
    mass += m.body(k).mass;
  }
  EXPECT_NEAR(mass, testing::Aliengo().mass, 1e-9);
  EXPECT_NEAR(m.mass(), mass, 1e-12);
  EXPECT_LT((c.com_W - mc / mass).norm(), 1e-15);
  EXPECT_EQ(c.L_W, Eigen::Vector3d::Zero());
  EXPECT_EQ(c.vcom_W, Eigen::Vector3d::Zero());
}

TEST(Centroidal, RefusesABadDescription) {
  const RobotBodiesParams good = testing::Aliengo().bodies;
  RobotBodiesParams b = good;
  b.links[4].axis = {0.0, 1.1, 0.0};
  EXPECT_THROW(CentroidalModel{b}, std::invalid_argument);
  b = good;
  b.links[7].body.com[1] = RobotBodyParams::kUnset;
  EXPECT_THROW(CentroidalModel{b}, std::invalid_argument);
  b = good;
  b.trunk.mass = -1.0;
  EXPECT_THROW(CentroidalModel{b}, std::invalid_argument);
  b = good;
  b.links[0].body.inertia[3] = 1.0;  // |Ixy| far above Ixx, Iyy: not positive definite
  try {
    CentroidalModel{b};
    ADD_FAILURE() << "not refused";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("FR_hip"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(CentroidalModel{good});
}

}  // namespace
}  // namespace bbq
