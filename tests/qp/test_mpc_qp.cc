// MpcQp (condensed convex-MPC QP on the 3D SRBM) and its solution by DenseQpSolver.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <random>
#include <stdexcept>

#include "../test_setup.h"
#include "bbq/model/params.h"
#include "bbq/model/srbm3d.h"
#include "bbq/qp/dense_qp_solver.h"
#include "bbq/qp/ipopt_qp.h"
#include "bbq/qp/mpc_qp.h"
#include "bbq/qp/mpc_scenario.h"

namespace bbq::qp {
namespace {

constexpr double kG = 9.81;     // m/s²
constexpr double kMass = 24.9;  // kg

// Standing robot: CoM at height z, feet under the hips on the ground.
Srbm3d::FootVectors FeetRelativeToCom(double z) {
  const RobotParams robot = testing::Aliengo();
  Srbm3d::FootVectors r;
  for (int i = 0; i < 4; ++i) {
    const double sx = i < 2 ? 1.0 : -1.0, sy = (i % 2 == 1) ? 1.0 : -1.0;
    r[i] = Eigen::Vector3d(sx * robot.hip_x, sy * (robot.hip_y + robot.thigh_offset_y), -z);
  }
  return r;
}

MpcQp::StateVector StandingState(double z) {
  MpcQp::StateVector x = MpcQp::StateVector::Zero();
  x(Srbm3d::kPos + 2) = z;
  x(Srbm3d::kGravity) = kG;
  return x;
}

// Knots of a standing robot with the reference `x_ref` at every knot, dt per knot.
void FillStanding(MpcQp* mpc, int h, double dt, const MpcQp::StateVector& x_ref) {
  const Srbm3d model(testing::Aliengo(), kMass);
  Srbm3d::StateMatrix A;
  Srbm3d::InputMatrix B;
  model.Continuous(0.0, FeetRelativeToCom(x_ref(Srbm3d::kPos + 2)), &A, &B);
  for (int k = 0; k < h; ++k) {
    Srbm3d::DiscretizeZoh(A, B, dt, &mpc->knot(k).A, &mpc->knot(k).B);
    mpc->knot(k).x_ref = x_ref;
    mpc->knot(k).contact = {true, true, true, true};
  }
}

double TotalFz(const MpcQp::InputVector& u) {
  return u(2) + u(5) + u(8) + u(11);
}

TEST(MpcQp, CondensedCostEqualsStageCost) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  const Srbm3d model(testing::Aliengo(), kMass);
  MpcQp mpc(12);
  const int h = 9;
  for (int k = 0; k < h; ++k) {
    Srbm3d::FootVectors r = FeetRelativeToCom(0.3);
    for (auto& ri : r) ri += 0.05 * Eigen::Vector3d(unit(rng), unit(rng), unit(rng));
    Srbm3d::StateMatrix A;
    Srbm3d::InputMatrix B;
    model.Continuous(0.4 * unit(rng), r, &A, &B);
    Srbm3d::DiscretizeZoh(A, B, 0.02 + 0.01 * unit(rng), &mpc.knot(k).A, &mpc.knot(k).B);
    for (int i = 0; i < MpcQp::kNx; ++i) mpc.knot(k).x_ref(i) = unit(rng);
    mpc.knot(k).contact = {unit(rng) > -0.5, true, unit(rng) > 0.0, unit(rng) > -0.5};
  }
  MpcQp::Weights w;
  for (int i = 0; i < MpcQp::kNx; ++i) {
    w.Q(i) = 1.0 + unit(rng);
    w.Q_terminal(i) = w.Q(i) * 3.0;
    w.terminal_directions(i, 0) = 0.7 * unit(rng);  // the low-rank part of Q_h (e.g. landing)
    w.terminal_directions(i, 1) = 0.3 * unit(rng);
  }
  MpcQp::StateVector x0;
  for (int i = 0; i < MpcQp::kNx; ++i) x0(i) = unit(rng);
  mpc.Build(x0, h, w, 0.6, 200.0);
  int contacts = 0;
  for (int k = 0; k < h; ++k)
    for (bool c : mpc.knot(k).contact) contacts += c;
  ASSERT_EQ(mpc.num_variables(), 3 * contacts);
  ASSERT_EQ(mpc.num_constraints(), 5 * contacts);
  EXPECT_LE((mpc.H() - mpc.H().transpose()).lpNorm<Eigen::Infinity>(), 1e-12);
  for (int trial = 0; trial < 5; ++trial) {
    Eigen::VectorXd z(mpc.num_variables());
    for (int i = 0; i < z.size(); ++i) z(i) = unit(rng);
    const double condensed = 0.5 * z.dot(mpc.H() * z) + mpc.g().dot(z) + mpc.constant();
    const double direct = mpc.StageCost(z, x0, w);
    EXPECT_NEAR(condensed, direct, 1e-9 * (1.0 + std::abs(direct)));
  }
  // Feet out of contact get no force.
  Eigen::VectorXd z = Eigen::VectorXd::Ones(mpc.num_variables());
  for (int k = 0; k < h; ++k) {
    const MpcQp::InputVector u = mpc.Force(z, k);
    for (int f = 0; f < 4; ++f) {
      const double expected = mpc.knot(k).contact[f] ? 200.0 : 0.0;
      for (int a = 0; a < 3; ++a) EXPECT_EQ(u(3 * f + a), expected);
    }
  }
}

TEST(MpcQp, HoverForcesCarryTheWeight) {
  const int h = 10;
  MpcQp mpc(h);
  const MpcQp::StateVector x = StandingState(0.3);
  FillStanding(&mpc, h, 0.02, x);
  mpc.Build(x, h, JumpQpScenario::DefaultWeights(), 0.6, 250.0);
  DenseQpSolver solver(mpc.num_variables(), mpc.num_constraints());
  const QpInfo info = solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
  ASSERT_EQ(info.status, QpStatus::kSolved);
  EXPECT_LE(info.kkt_residual, 1e-9);
  // The last knots trade force cost against a small state error (their force acts on x_h
  // only through one step), so hold the applied half of the horizon to 1 %, the rest to 10 %.
  for (int k = 0; k < h; ++k) {
    const MpcQp::InputVector u = mpc.Force(solver.solution(), k);
    EXPECT_NEAR(TotalFz(u), kMass * kG, (k < h / 2 ? 0.01 : 0.1) * kMass * kG) << "knot " << k;
    EXPECT_NEAR(u(0) + u(3) + u(6) + u(9), 0.0, 1e-6);  // no net x force
    EXPECT_NEAR(u(1) + u(4) + u(7) + u(10), 0.0, 1e-6);
  }
}

TEST(MpcQp, ReferenceAboveAsksForMoreUpwardForce) {
  const int h = 10;
  MpcQp mpc(h);
  const MpcQp::StateVector x = StandingState(0.3);
  FillStanding(&mpc, h, 0.02, StandingState(0.35));
  mpc.Build(x, h, JumpQpScenario::DefaultWeights(), 0.6, 250.0);
  DenseQpSolver solver(mpc.num_variables(), mpc.num_constraints());
  ASSERT_EQ(solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper()).status,
            QpStatus::kSolved);
  EXPECT_GT(TotalFz(mpc.Force(solver.solution(), 0)), 1.2 * kMass * kG);
}

TEST(MpcQp, ForceBoundsAndFrictionHoldWhenActive) {
  // A reference far above and ahead: normal-force and friction bounds must bind.
  const int h = 10;
  MpcQp mpc(h);
  MpcQp::StateVector ref = StandingState(0.6);
  ref(Srbm3d::kPos) = 0.5;
  FillStanding(&mpc, h, 0.02, ref);
  const double mu = 0.6, f_max = 150.0;
  MpcQp::Weights w = JumpQpScenario::DefaultWeights();
  w.W.setConstant(1e-5);  // 1/N²: with this force cost the optimum sits on both kinds of bound
  mpc.Build(StandingState(0.3), h, w, mu, f_max);
  DenseQpSolver solver(mpc.num_variables(), mpc.num_constraints());
  const QpInfo info = solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
  ASSERT_EQ(info.status, QpStatus::kSolved);
  EXPECT_LE(info.kkt_residual, 1e-8);
  EXPECT_GT(info.active_constraints, 10);
  const double tol = 1e-7;  // N
  bool at_f_max = false, at_friction = false;
  for (int k = 0; k < h; ++k) {
    const MpcQp::InputVector u = mpc.Force(solver.solution(), k);
    for (int f = 0; f < 4; ++f) {
      const double fx = u(3 * f), fy = u(3 * f + 1), fz = u(3 * f + 2);
      EXPECT_GE(fz, -tol);
      EXPECT_LE(fz, f_max + tol);
      EXPECT_LE(std::abs(fx), mu * fz + tol);
      EXPECT_LE(std::abs(fy), mu * fz + tol);
      at_f_max |= fz > f_max - 1e-6;
      at_friction |= std::abs(fx) > mu * fz - 1e-6 && fz > 1.0;
    }
  }
  EXPECT_TRUE(at_f_max);
  EXPECT_TRUE(at_friction);
}

TEST(MpcQp, DegenerateZeroForcesMatchIpopt) {
  // A reference far below: the robot should let itself fall, f_z = 0 at many knots. There
  // the friction rows z_x ∓ μ z_z and z_z ≥ 0 meet in a point (three normals in a plane):
  // degenerate, linearly dependent active sets.
  const int h = 10;
  MpcQp mpc(h);
  MpcQp::StateVector ref = StandingState(0.1);
  ref(Srbm3d::kVel + 2) = -2.0;
  ref(Srbm3d::kPos) = 0.05;  // and a little forward: x forces want to be nonzero
  FillStanding(&mpc, h, 0.02, ref);
  mpc.Build(StandingState(0.3), h, JumpQpScenario::DefaultWeights(), 0.6, 250.0);
  DenseQpSolver solver(mpc.num_variables(), mpc.num_constraints());
  const QpInfo info = solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
  ASSERT_EQ(info.status, QpStatus::kSolved);
  EXPECT_LE(info.kkt_residual, 1e-9);
  int zero_feet = 0;
  for (int k = 0; k < h; ++k) {
    const MpcQp::InputVector u = mpc.Force(solver.solution(), k);
    for (int f = 0; f < 4; ++f) zero_feet += u(3 * f + 2) < 1e-9;
  }
  EXPECT_GT(zero_feet, 8);
  IpoptQpReference ipopt;
  const IpoptQpResult r =
      ipopt.Solve(mpc.H(), mpc.g(), mpc.DenseConstraints(), mpc.lower(), mpc.upper());
  ASSERT_TRUE(r.solved);
  EXPECT_LE((solver.solution() - r.z).lpNorm<Eigen::Infinity>(), 1e-6);
  EXPECT_LE(info.objective, r.objective + 1e-9 * (1.0 + std::abs(r.objective)));
}

TEST(MpcQp, JumpQpsMatchIpopt) {
  std::mt19937 rng(42);
  const JumpQpScenario scenario;
  MpcQp mpc(scenario.horizon);
  DenseQpSolver solver(MpcQp::kNu * scenario.horizon, 20 * scenario.horizon);
  IpoptQpReference ipopt;
  int active = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const MpcQp::StateVector x0 = SampleJumpQp(scenario, testing::Aliengo(), rng, &mpc);
    mpc.Build(x0, scenario.horizon, scenario.weights, scenario.mu, scenario.f_max);
    ASSERT_EQ(mpc.num_variables(), 120);
    const QpInfo info = solver.Solve(mpc.H(), mpc.g(), mpc.constraints(), mpc.lower(), mpc.upper());
    ASSERT_EQ(info.status, QpStatus::kSolved);
    EXPECT_LE(info.kkt_residual, 1e-6);
    const Eigen::MatrixXd H = mpc.H(), C = mpc.DenseConstraints();
    const Eigen::VectorXd g = mpc.g(), l = mpc.lower(), u = mpc.upper();
    const IpoptQpResult ref = ipopt.Solve(H, g, C, l, u);
    ASSERT_TRUE(ref.solved) << "IPOPT status " << ref.status;
    const double diff = (solver.solution() - ref.z).lpNorm<Eigen::Infinity>();
    const double rel = 1e-9 * (1.0 + std::abs(ref.objective));
    EXPECT_TRUE(diff <= 1e-6 || info.objective <= ref.objective + rel)
        << "trial " << trial << " diff " << diff;
    EXPECT_LE(info.objective, ref.objective + rel);
    active += info.active_constraints;
  }
  EXPECT_GT(active, 0);
}

TEST(MpcQp, BadArgumentsThrow) {
  MpcQp mpc(4);
  const MpcQp::StateVector x = StandingState(0.3);
  FillStanding(&mpc, 4, 0.02, x);
  const MpcQp::Weights w;
  EXPECT_THROW(mpc.Build(x, 5, w, 0.6, 100.0), std::invalid_argument);
  EXPECT_THROW(mpc.Build(x, 0, w, 0.6, 100.0), std::invalid_argument);
  EXPECT_THROW(mpc.Build(x, 4, w, 0.0, 100.0), std::invalid_argument);
  EXPECT_THROW(mpc.Build(x, 4, w, 0.6, -1.0), std::invalid_argument);
  for (int k = 0; k < 4; ++k) mpc.knot(k).contact = {false, false, false, false};
  EXPECT_THROW(mpc.Build(x, 4, w, 0.6, 100.0), std::invalid_argument);
  EXPECT_THROW(MpcQp(0), std::invalid_argument);
}

}  // namespace
}  // namespace bbq::qp
