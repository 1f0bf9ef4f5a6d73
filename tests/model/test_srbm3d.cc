// Tests of the 3D single-rigid-body model: equilibrium, signs of the angular response, the
// linearisation against finite differences of the full nonlinear rigid body, and the
// discretisations against fine numerical integration of the continuous model.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "../test_setup.h"
#include "bbq/control/robot_state.h"
#include "bbq/model/srbm3d.h"

namespace bbq {
namespace {

using State = Srbm3d::State;
using Input = Srbm3d::Input;
using StateMatrix = Srbm3d::StateMatrix;
using InputMatrix = Srbm3d::InputMatrix;

constexpr double kG = 9.81;  // m/s^2

// Nominal feet relative to the CoM (W, m): a standing Aliengo, about 0.24 m fore/aft,
// 0.14 m to the side, 0.35 m below the CoM. Order FR, FL, RR, RL.
Srbm3d::FootVectors StandingFeet() {
  return {Eigen::Vector3d(0.24, -0.14, -0.35), Eigen::Vector3d(0.24, 0.14, -0.35),
          Eigen::Vector3d(-0.24, -0.14, -0.35), Eigen::Vector3d(-0.24, 0.14, -0.35)};
}

State HoverState(double yaw) {
  State x = State::Zero();
  x.segment<3>(Srbm3d::kTheta) << 0.0, 0.0, yaw;
  x.segment<3>(Srbm3d::kPos) << 0.1, -0.2, 0.4;
  x(Srbm3d::kGravity) = kG;
  return x;
}

class Srbm3dTest : public ::testing::Test {
 protected:
  RobotParams robot_ = testing::Aliengo();
  Srbm3d model_{robot_, robot_.mass};
};

TEST_F(Srbm3dTest, HoverWithWeightOnFourFeetHasZeroAcceleration) {
  for (const double yaw : {0.0, 0.7, -2.0}) {
    const State x = HoverState(yaw);
    Input u = Input::Zero();
    for (int i = 0; i < kNumLegs; ++i) u(3 * i + 2) = robot_.mass * kG / kNumLegs;
    const State xdot = model_.Derivative(yaw, StandingFeet(), x, u);
    EXPECT_LT(xdot.norm(), 1e-12) << "yaw " << yaw << ": " << xdot.transpose();
  }
}

TEST_F(Srbm3dTest, NoForceIsFreeFall) {
  const State x = HoverState(0.3);
  const State xdot = model_.Derivative(0.3, StandingFeet(), x, Input::Zero());
  EXPECT_NEAR(xdot(Srbm3d::kVel + 2), -kG, 1e-12);  // z̈ = -g, gravity state positive
  EXPECT_NEAR(xdot.segment<2>(Srbm3d::kVel).norm(), 0.0, 1e-12);
  EXPECT_NEAR(xdot.segment<3>(Srbm3d::kOmega).norm(), 0.0, 1e-12);
}

TEST_F(Srbm3dTest, UpwardForceOnFrontFeetPitchesNoseUp) {
  // Extra 20 N up on FR and FL (r_x > 0): τ_y = -r_x f_z < 0, so ω̇_y < 0 and, integrated,
  // the pitch (about +y, positive nose down) becomes negative: nose up.
  constexpr double kExtraN = 20.0;  // N per front foot
  Input u = Input::Zero();
  u(3 * kFR + 2) = kExtraN;
  u(3 * kFL + 2) = kExtraN;
  const State x = HoverState(0.0);
  const State xdot = model_.Derivative(0.0, StandingFeet(), x, u);
  const double expected_wdot_y = -(2.0 * 0.24 * kExtraN) / robot_.inertia_yy;
  EXPECT_NEAR(xdot(Srbm3d::kOmega + 1), expected_wdot_y, 1e-12);
  EXPECT_NEAR(xdot(Srbm3d::kOmega + 0), 0.0, 1e-12);  // symmetric left/right: no roll
  EXPECT_NEAR(xdot(Srbm3d::kOmega + 2), 0.0, 1e-12);

  StateMatrix A, Ad;
  InputMatrix B, Bd;
  model_.Continuous(0.0, StandingFeet(), &A, &B);
  Srbm3d::DiscretizeZoh(A, B, 0.05, &Ad, &Bd);
  const State x_next = Ad * x + Bd * u;
  EXPECT_LT(x_next(Srbm3d::kTheta + 1), 0.0);  // pitch < 0: nose up
}

TEST_F(Srbm3dTest, UpwardForceOnLeftFeetRollsPositive) {
  // FL and RL (r_y > 0) pushed up: τ_x = r_y f_z > 0, positive roll (left side up).
  Input u = Input::Zero();
  u(3 * kFL + 2) = 10.0;  // N
  u(3 * kRL + 2) = 10.0;  // N
  const State xdot = model_.Derivative(0.0, StandingFeet(), HoverState(0.0), u);
  EXPECT_NEAR(xdot(Srbm3d::kOmega + 0), 2.0 * 0.14 * 10.0 / robot_.inertia_xx, 1e-12);
  EXPECT_NEAR(xdot(Srbm3d::kOmega + 1), 0.0, 1e-12);
}

TEST_F(Srbm3dTest, YawRotatesInertiaAndEulerRates) {
  // At ψ = 90° body x is world y and body y is world -x. A world-x torque is about body -y,
  // so it sees I_yy; a world-x angular velocity is a negative pitch rate.
  const double yaw = std::numbers::pi / 2.0;
  StateMatrix A;
  InputMatrix B;
  // Foot FR straight below the CoM: a unit f_y gives τ = (0, 0, -0.35) × (0, 1, 0) =
  // (0.35, 0, 0) N m per N, a world-x torque, so ω̇_x = 0.35 / I_yy (I_xx at yaw 0).
  Srbm3d::FootVectors r_W = StandingFeet();
  r_W[kFR] = Eigen::Vector3d(0.0, 0.0, -0.35);
  model_.Continuous(yaw, r_W, &A, &B);
  EXPECT_NEAR(B(Srbm3d::kOmega + 0, 3 * kFR + 1), 0.35 / robot_.inertia_yy, 1e-12);
  EXPECT_NEAR(B(Srbm3d::kOmega + 1, 3 * kFR + 1), 0.0, 1e-12);
  model_.Continuous(0.0, r_W, &A, &B);
  EXPECT_NEAR(B(Srbm3d::kOmega + 0, 3 * kFR + 1), 0.35 / robot_.inertia_xx, 1e-12);
  model_.Continuous(yaw, r_W, &A, &B);
  // Θ̇ = R_z^T ω: ω_W = (1, 0, 0) gives (roll, pitch, yaw) rates (0, -1, 0).
  const Eigen::Vector3d theta_dot =
      A.block<3, 3>(Srbm3d::kTheta, Srbm3d::kOmega) * Eigen::Vector3d::UnitX();
  EXPECT_LT((theta_dot - Eigen::Vector3d(0.0, -1.0, 0.0)).norm(), 1e-12);
}

TEST_F(Srbm3dTest, ModelMassIsIndependentOfRobotMass) {
  constexpr double kMpcMass = 35.0;  // kg, as in the paper's Cheetah 3 MPC
  const Srbm3d heavy(robot_, kMpcMass);
  StateMatrix A;
  InputMatrix B;
  heavy.Continuous(0.0, StandingFeet(), &A, &B);
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Matrix3d B_vel = B.block<3, 3>(Srbm3d::kVel, 3 * i);
    EXPECT_TRUE(B_vel.isApprox(Eigen::Matrix3d::Identity() / kMpcMass, 1e-14));
  }
  EXPECT_DOUBLE_EQ(heavy.mass(), kMpcMass);
  EXPECT_DOUBLE_EQ(heavy.inertia_B()(1, 1), robot_.inertia_yy);
}

// The full nonlinear single rigid body with the same state layout (ZYX Euler, ω in W):
//   Θ̇ = E(Θ)^-1 ω,  ω̇ = I_W^-1 (Σ r_i × f_i - ω × I_W ω),  I_W = R I_B R^T,  p̈ = Σ f_i/m - g e_z.
State NonlinearDerivative(const Srbm3d& model, const Srbm3d::FootVectors& r_W, const State& x,
                          const Input& u) {
  const double roll = x(0), pitch = x(1), yaw = x(2);
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  // ω_W = E Θ̇ with columns R_z R_y e_x, R_z e_y, e_z.
  Eigen::Matrix3d E;
  E << std::cos(pitch) * std::cos(yaw), -std::sin(yaw), 0.0,  //
      std::cos(pitch) * std::sin(yaw), std::cos(yaw), 0.0,    //
      -std::sin(pitch), 0.0, 1.0;
  const Eigen::Matrix3d I_W = R * model.inertia_B() * R.transpose();
  const Eigen::Vector3d w_W = x.segment<3>(Srbm3d::kOmega);
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero(), force_W = Eigen::Vector3d::Zero();
  for (int i = 0; i < kNumLegs; ++i) {
    torque_W += r_W[i].cross(u.segment<3>(3 * i));
    force_W += u.segment<3>(3 * i);
  }
  State xdot = State::Zero();
  xdot.segment<3>(Srbm3d::kTheta) = E.inverse() * w_W;
  xdot.segment<3>(Srbm3d::kPos) = x.segment<3>(Srbm3d::kVel);
  xdot.segment<3>(Srbm3d::kOmega) = I_W.inverse() * (torque_W - w_W.cross(I_W * w_W));
  xdot.segment<3>(Srbm3d::kVel) =
      force_W / model.mass() - x(Srbm3d::kGravity) * Eigen::Vector3d::UnitZ();
  return xdot;
}

TEST_F(Srbm3dTest, LinearModelIsJacobianOfRigidBodyAtLevelHover) {
  // Around roll = pitch = 0, ω = 0 and zero net torque (the hover), A and B must equal the
  // central finite-difference Jacobians of the nonlinear rigid body.
  constexpr double kStep = 1e-6;
  constexpr double kJacTol = 1e-6;  // relative to entries of order 1/I ~ 3
  const Srbm3d::FootVectors r_W = StandingFeet();
  for (const double yaw : {0.0, 0.9, -2.5}) {
    const State x = HoverState(yaw);
    Input u = Input::Zero();
    for (int i = 0; i < kNumLegs; ++i) u(3 * i + 2) = robot_.mass * kG / kNumLegs;
    StateMatrix A, A_num;
    InputMatrix B, B_num;
    model_.Continuous(yaw, r_W, &A, &B);
    for (int j = 0; j < Srbm3d::kNx; ++j) {
      const State dx = kStep * State::Unit(j);
      A_num.col(j) = (NonlinearDerivative(model_, r_W, x + dx, u) -
                      NonlinearDerivative(model_, r_W, x - dx, u)) /
                     (2.0 * kStep);
    }
    for (int j = 0; j < Srbm3d::kNu; ++j) {
      const Input du = kStep * Input::Unit(j);
      B_num.col(j) = (NonlinearDerivative(model_, r_W, x, u + du) -
                      NonlinearDerivative(model_, r_W, x, u - du)) /
                     (2.0 * kStep);
    }
    // The yaw column of the nonlinear model is zero here (yaw only rotates I_W, which
    // multiplies a zero net torque), as in A.
    EXPECT_LT((A - A_num).cwiseAbs().maxCoeff(), kJacTol) << "yaw " << yaw << "\nA =\n"
                                                          << A << "\nA_num =\n"
                                                          << A_num;
    EXPECT_LT((B - B_num).cwiseAbs().maxCoeff(), kJacTol) << "yaw " << yaw;
  }
}

// Integrates ẋ = A x + B u with u held constant over `dt`, by `n` RK4 steps.
State IntegrateRk4(const StateMatrix& A, const InputMatrix& B, const State& x0, const Input& u,
                   double dt, int n) {
  const double h = dt / n;
  State x = x0;
  const State Bu = B * u;
  for (int k = 0; k < n; ++k) {
    const State k1 = A * x + Bu;
    const State k2 = A * (x + 0.5 * h * k1) + Bu;
    const State k3 = A * (x + 0.5 * h * k2) + Bu;
    const State k4 = A * (x + h * k3) + Bu;
    x += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
  }
  return x;
}

struct RandomCase {
  double yaw;
  Srbm3d::FootVectors r_W;
  State x;
  Input u;
};

RandomCase MakeRandomCase(std::mt19937* rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  RandomCase c;
  c.yaw = 3.0 * u(*rng);
  for (auto& r : c.r_W) r = Eigen::Vector3d(0.3 * u(*rng), 0.2 * u(*rng), -0.3 + 0.05 * u(*rng));
  for (int i = 0; i < Srbm3d::kNx; ++i) c.x(i) = u(*rng);
  c.x(Srbm3d::kGravity) = kG;
  for (int i = 0; i < Srbm3d::kNu; ++i) c.u(i) = 50.0 * u(*rng) + (i % 3 == 2 ? 60.0 : 0.0);
  return c;
}

TEST_F(Srbm3dTest, ZohMatchesFineIntegrationOfContinuousModel) {
  constexpr double kDt = 0.04;  // s, a typical MPC knot spacing
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const RandomCase c = MakeRandomCase(&rng);
    StateMatrix A, Ad;
    InputMatrix B, Bd;
    model_.Continuous(c.yaw, c.r_W, &A, &B);
    Srbm3d::DiscretizeZoh(A, B, kDt, &Ad, &Bd);
    const State x_ref = IntegrateRk4(A, B, c.x, c.u, kDt, 1000);
    EXPECT_LT((Ad * c.x + Bd * c.u - x_ref).cwiseAbs().maxCoeff(), 1e-12) << "trial " << trial;
  }
}

TEST_F(Srbm3dTest, ZohEqualsClosedFormSinceAIsNilpotent) {
  // A³ = 0 and A² B = 0 for this model, so exp gives I + A dt + A² dt²/2 and B dt + A B dt²/2.
  constexpr double kDt = 0.03;  // s
  std::mt19937 rng(11);
  const RandomCase c = MakeRandomCase(&rng);
  StateMatrix A, Ad;
  InputMatrix B, Bd;
  model_.Continuous(c.yaw, c.r_W, &A, &B);
  Srbm3d::DiscretizeZoh(A, B, kDt, &Ad, &Bd);
  EXPECT_LT((A * A * A).norm(), 1e-15);
  const StateMatrix Ad_cf = StateMatrix::Identity() + A * kDt + A * A * (kDt * kDt / 2.0);
  const InputMatrix Bd_cf = B * kDt + A * B * (kDt * kDt / 2.0);
  EXPECT_LT((Ad - Ad_cf).cwiseAbs().maxCoeff(), 1e-14);
  EXPECT_LT((Bd - Bd_cf).cwiseAbs().maxCoeff(), 1e-14);
  // The second-order terms are really there (gravity into z, force into position).
  EXPECT_NEAR(Ad(Srbm3d::kPos + 2, Srbm3d::kGravity), -kDt * kDt / 2.0, 1e-15);
  EXPECT_NEAR(Bd(Srbm3d::kPos + 2, 2), kDt * kDt / (2.0 * robot_.mass), 1e-15);
}

TEST_F(Srbm3dTest, EulerIsFirstOrderAccurate) {
  // Forward Euler's one-step error is O(dt²): halving dt quarters it; and it is larger than
  // ZOH's (which is exact).
  std::mt19937 rng(5);
  const RandomCase c = MakeRandomCase(&rng);
  StateMatrix A, Ad;
  InputMatrix B, Bd;
  model_.Continuous(c.yaw, c.r_W, &A, &B);
  double previous_error = 0.0;
  for (const double dt : {0.04, 0.02, 0.01}) {
    const State x_ref = IntegrateRk4(A, B, c.x, c.u, dt, 1000);
    Srbm3d::DiscretizeEuler(A, B, dt, &Ad, &Bd);
    const double error = (Ad * c.x + Bd * c.u - x_ref).norm();
    EXPECT_GT(error, 1e-8) << "Euler should not be exact, dt " << dt;
    if (previous_error > 0.0) {
      EXPECT_NEAR(previous_error / error, 4.0, 0.05) << "dt " << dt;
    }
    previous_error = error;
  }
  Srbm3d::DiscretizeEuler(A, B, 0.01, &Ad, &Bd);
  // Exactly the documented formula: no dt² terms (gravity does not reach position in a step).
  EXPECT_LT((Ad - (StateMatrix::Identity() + 0.01 * A)).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((Bd - 0.01 * B).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_EQ(Ad(Srbm3d::kPos + 2, Srbm3d::kGravity), 0.0);
}

TEST(Srbm3dConstruction, RejectsBadMassAndInertia) {
  const Eigen::Matrix3d I_B = Eigen::Vector3d(0.3, 1.0, 1.1).asDiagonal();
  EXPECT_THROW(Srbm3d(0.0, I_B), std::invalid_argument);
  EXPECT_THROW(Srbm3d(-1.0, I_B), std::invalid_argument);
  Eigen::Matrix3d not_pd = I_B;
  not_pd(0, 0) = -0.3;
  EXPECT_THROW(Srbm3d(25.0, not_pd), std::invalid_argument);
  Eigen::Matrix3d not_symmetric = I_B;
  not_symmetric(0, 1) = 0.1;
  EXPECT_THROW(Srbm3d(25.0, not_symmetric), std::invalid_argument);
  EXPECT_NO_THROW(Srbm3d(25.0, I_B));
}

}  // namespace
}  // namespace bbq
