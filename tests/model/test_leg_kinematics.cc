// Tests of LegKinematics: known poses from the URDF numbers, Jacobian vs central finite
// differences, FK/IK round trips over the joint ranges, reach and limit failures.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <stdexcept>

#include "../test_setup.h"
#include "bbq/control/robot_state.h"
#include "bbq/model/leg_kinematics.h"

namespace bbq {
namespace {

constexpr double kPi = std::numbers::pi;
constexpr double kTol = 1e-12;  // m or rad; closed-form expressions, only rounding error

// Aliengo numbers typed in from aliengo.urdf (FR_hip_joint origin, FR_thigh_joint origin,
// calf and foot joint origins), independent of RobotParams so that a wrong default fails.
constexpr double kUrdfHipX = 0.2407;
constexpr double kUrdfHipY = 0.051;
constexpr double kUrdfThighOffsetY = 0.0868;
constexpr double kUrdfLink = 0.25;

class LegKinematicsTest : public ::testing::Test {
 protected:
  RobotParams robot_ = testing::Aliengo();
  LegKinematics kin_{robot_};
};

// Grid of n points strictly inside [lo, hi] (margin keeps the thigh wrap point out of the grid).
double GridPoint(double lo, double hi, int i, int n) {
  const double margin = 1e-3 * (hi - lo);
  return lo + margin + (hi - lo - 2.0 * margin) * i / (n - 1);
}

TEST_F(LegKinematicsTest, ZeroPoseFootBelowThighJoint) {
  // q = 0: leg straight down, foot at hip + (0, ±thigh_offset_y, -(l1 + l2)).
  const Eigen::Vector3d expected[kNumLegs] = {
      {kUrdfHipX, -kUrdfHipY - kUrdfThighOffsetY, -2.0 * kUrdfLink},   // FR
      {kUrdfHipX, kUrdfHipY + kUrdfThighOffsetY, -2.0 * kUrdfLink},    // FL
      {-kUrdfHipX, -kUrdfHipY - kUrdfThighOffsetY, -2.0 * kUrdfLink},  // RR
      {-kUrdfHipX, kUrdfHipY + kUrdfThighOffsetY, -2.0 * kUrdfLink},   // RL
  };
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Eigen::Vector3d p_B = kin_.FootPosition(leg, Eigen::Vector3d::Zero());
    EXPECT_TRUE(p_B.isApprox(expected[leg], kTol)) << kLegNames[leg] << ": " << p_B.transpose();
  }
}

TEST_F(LegKinematicsTest, BentPoseThighHorizontalCalfDown) {
  // q = (0, π/2, -π/2): thigh rotated +90° about +y points backward (-x), the calf then hangs
  // straight down, so the foot is at thigh joint + (-l1, 0, -l2).
  const Eigen::Vector3d q(0.0, kPi / 2.0, -kPi / 2.0);
  const Eigen::Vector3d p_FR = kin_.FootPosition(kFR, q);
  EXPECT_NEAR(p_FR.x(), 0.2407 - 0.25, kTol);
  EXPECT_NEAR(p_FR.y(), -0.051 - 0.0868, kTol);
  EXPECT_NEAR(p_FR.z(), -0.25, kTol);
  const Eigen::Vector3d p_RL = kin_.FootPosition(kRL, q);
  EXPECT_NEAR(p_RL.x(), -0.2407 - 0.25, kTol);
  EXPECT_NEAR(p_RL.y(), 0.051 + 0.0868, kTol);
  EXPECT_NEAR(p_RL.z(), -0.25, kTol);
}

TEST_F(LegKinematicsTest, StandingPoseHandComputed) {
  // q = (0, π/3, -2π/3) with l1 = l2 = 0.25: knee at (-l1 sin 60°, -l1 cos 60°) below the thigh
  // joint, calf at absolute angle -60° brings the foot back to x = 0, at depth 2 l1 cos 60°.
  const Eigen::Vector3d q(0.0, kPi / 3.0, -2.0 * kPi / 3.0);
  const Eigen::Vector3d p_FL = kin_.FootPosition(kFL, q);
  EXPECT_NEAR(p_FL.x(), 0.2407, kTol);
  EXPECT_NEAR(p_FL.y(), 0.051 + 0.0868, kTol);
  EXPECT_NEAR(p_FL.z(), -0.25, kTol);
}

TEST_F(LegKinematicsTest, HipAbductionMovesFootOutwardForLeftLeg) {
  // Positive hip angle rotates about +x: the straight leg (0, d, -0.5) of FL goes to
  // (0, d cos a + 0.5 sin a, d sin a - 0.5 cos a), i.e. the foot moves to +y (outward for FL).
  const double a = kPi / 6.0;
  const Eigen::Vector3d p_FL = kin_.FootPosition(kFL, Eigen::Vector3d(a, 0.0, 0.0));
  EXPECT_NEAR(p_FL.x(), 0.2407, kTol);
  EXPECT_NEAR(p_FL.y(), 0.051 + 0.0868 * std::sqrt(3.0) / 2.0 + 0.5 * 0.5, kTol);
  EXPECT_NEAR(p_FL.z(), 0.0868 * 0.5 - 0.5 * std::sqrt(3.0) / 2.0, kTol);
  // Same angle on FR (mirror): the foot moves to +y too, i.e. inward for the right leg.
  const Eigen::Vector3d p_FR = kin_.FootPosition(kFR, Eigen::Vector3d(a, 0.0, 0.0));
  EXPECT_NEAR(p_FR.y(), -0.051 - 0.0868 * std::sqrt(3.0) / 2.0 + 0.5 * 0.5, kTol);
}

TEST_F(LegKinematicsTest, FootDistanceFromThighJointIsLawOfCosines) {
  // |foot - thigh joint| depends on the calf angle only: l1² + l2² + 2 l1 l2 cos(q_calf).
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int k = 0; k < 20; ++k) {
      const Eigen::Vector3d q(1.2 * u(rng), 1.0 + 2.5 * u(rng), -1.7 + 1.0 * u(rng));
      const Eigen::Vector3d p_B = kin_.FootPosition(leg, q);
      const double s_y = LegKinematics::SignY(leg);
      const Eigen::Vector3d thigh_B =
          kin_.HipPosition(leg) + Eigen::Vector3d(0.0, s_y * kUrdfThighOffsetY * std::cos(q(0)),
                                                  s_y * kUrdfThighOffsetY * std::sin(q(0)));
      const double expected_sq = 2.0 * kUrdfLink * kUrdfLink * (1.0 + std::cos(q(2)));
      EXPECT_NEAR((p_B - thigh_B).squaredNorm(), expected_sq, 1e-12);
    }
  }
}

TEST_F(LegKinematicsTest, SideSigns) {
  EXPECT_EQ(LegKinematics::SignX(kFR), 1.0);
  EXPECT_EQ(LegKinematics::SignX(kFL), 1.0);
  EXPECT_EQ(LegKinematics::SignX(kRR), -1.0);
  EXPECT_EQ(LegKinematics::SignX(kRL), -1.0);
  EXPECT_EQ(LegKinematics::SignY(kFR), -1.0);
  EXPECT_EQ(LegKinematics::SignY(kFL), 1.0);
  EXPECT_EQ(LegKinematics::SignY(kRR), -1.0);
  EXPECT_EQ(LegKinematics::SignY(kRL), 1.0);
  EXPECT_THROW(LegKinematics::SignX(4), std::out_of_range);
  EXPECT_THROW(kin_.FootPosition(-1, Eigen::Vector3d::Zero()), std::out_of_range);
}

TEST_F(LegKinematicsTest, JacobianMatchesCentralDifferences) {
  constexpr double kStep = 1e-6;    // rad
  constexpr double kJacTol = 1e-8;  // m/rad; central difference error ~ step² and rounding
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const LegJointLimits& lim = kin_.limits();
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int k = 0; k < 50; ++k) {
      Eigen::Vector3d q;
      for (int j = 0; j < 3; ++j) q(j) = lim.lower(j) + (lim.upper(j) - lim.lower(j)) * u(rng);
      const Eigen::Matrix3d J_B = kin_.FootJacobian(leg, q);
      Eigen::Matrix3d J_num;
      for (int j = 0; j < 3; ++j) {
        const Eigen::Vector3d dq = kStep * Eigen::Vector3d::Unit(j);
        J_num.col(j) =
            (kin_.FootPosition(leg, q + dq) - kin_.FootPosition(leg, q - dq)) / (2.0 * kStep);
      }
      EXPECT_LT((J_B - J_num).cwiseAbs().maxCoeff(), kJacTol)
          << kLegNames[leg] << " q = " << q.transpose() << "\nJ =\n"
          << J_B << "\nJ_num =\n"
          << J_num;
    }
  }
}

TEST_F(LegKinematicsTest, InverseKinematicsRoundTripOverJointGrid) {
  constexpr int kN = 9;  // grid points per joint
  const LegJointLimits& lim = kin_.limits();
  int exact_branch = 0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    for (int i = 0; i < kN; ++i) {
      for (int j = 0; j < kN; ++j) {
        for (int k = 0; k < kN; ++k) {
          const Eigen::Vector3d q(GridPoint(lim.lower(0), lim.upper(0), i, kN),
                                  GridPoint(lim.lower(1), lim.upper(1), j, kN),
                                  GridPoint(lim.lower(2), lim.upper(2), k, kN));
          const Eigen::Vector3d p_B = kin_.FootPosition(leg, q);
          Eigen::Vector3d q_ik;
          ASSERT_TRUE(kin_.InverseKinematics(leg, p_B, &q_ik))
              << kLegNames[leg] << " q = " << q.transpose();
          EXPECT_TRUE(lim.Contains(q_ik));
          EXPECT_LT((kin_.FootPosition(leg, q_ik) - p_B).norm(), 1e-10)
              << kLegNames[leg] << " q = " << q.transpose() << " q_ik = " << q_ik.transpose();
          // With the foot below the thigh joint (the robot's branch) the solution is unique.
          const double z_H = -kUrdfLink * (std::cos(q(1)) + std::cos(q(1) + q(2)));
          if (z_H < -1e-6) {
            EXPECT_LT((q_ik - q).cwiseAbs().maxCoeff(), 1e-9)
                << kLegNames[leg] << " q = " << q.transpose() << " q_ik = " << q_ik.transpose();
            ++exact_branch;
          }
        }
      }
    }
  }
  EXPECT_GT(exact_branch, kNumLegs * kN * kN * kN / 2);  // most of the grid is the main branch
}

TEST_F(LegKinematicsTest, InverseKinematicsRejectsUnreachable) {
  const Eigen::Vector3d sentinel(7.0, 8.0, 9.0);
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Eigen::Vector3d thigh_B =
        kin_.HipPosition(leg) + Eigen::Vector3d(0.0, LegKinematics::SignY(leg) * 0.0868, 0.0);
    Eigen::Vector3d q = sentinel;
    // Beyond the fully stretched leg (0.5 m).
    EXPECT_FALSE(kin_.InverseKinematics(leg, thigh_B + Eigen::Vector3d(0.0, 0.0, -0.51), &q));
    // Nearly stretched: needs a calf angle of about -0.09 rad, above the URDF limit -0.646.
    EXPECT_FALSE(kin_.InverseKinematics(leg, thigh_B + Eigen::Vector3d(0.0, 0.0, -0.499), &q));
    // On the hip axis: closer than thigh_offset_y to it, no solution.
    EXPECT_FALSE(kin_.InverseKinematics(leg, kin_.HipPosition(leg), &q));
    // Needs a hip angle of ~90° (foot level with the hip, out to the side): beyond ±1.22 rad.
    EXPECT_FALSE(kin_.InverseKinematics(
        leg, kin_.HipPosition(leg) + Eigen::Vector3d(0.0, LegKinematics::SignY(leg) * 0.4, 0.0),
        &q));
    EXPECT_EQ(q, sentinel) << "q must be left untouched on failure";
  }
}

TEST_F(LegKinematicsTest, InverseKinematicsPicksKneeBackwardBranch) {
  // A foot 0.35 m below the thigh joint has two knee solutions (calf ±1.59); the robot's has
  // the calf negative and the thigh positive.
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Eigen::Vector3d p_B =
        kin_.HipPosition(leg) +
        Eigen::Vector3d(0.0, LegKinematics::SignY(leg) * kUrdfThighOffsetY, -0.35);
    Eigen::Vector3d q;
    ASSERT_TRUE(kin_.InverseKinematics(leg, p_B, &q));
    EXPECT_NEAR(q(0), 0.0, 1e-12);
    EXPECT_GT(q(1), 0.0);
    EXPECT_LT(q(2), 0.0);
    // Equal link lengths: the thigh is half the (negated) calf angle; law of cosines for calf.
    EXPECT_NEAR(q(1), -0.5 * q(2), 1e-12);
    EXPECT_NEAR(std::cos(q(2)), (0.35 * 0.35 - 2.0 * 0.0625) / (2.0 * 0.0625), 1e-12);
  }
}

TEST_F(LegKinematicsTest, StandJointsPutFootUnderThighJoint) {
  for (const double h : {0.2, 0.3, 0.35, 0.4, 0.45}) {
    const Eigen::Vector3d q = kin_.StandJoints(h);
    EXPECT_TRUE(kin_.limits().Contains(q)) << "h = " << h << " q = " << q.transpose();
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Eigen::Vector3d expected =
          kin_.HipPosition(leg) +
          Eigen::Vector3d(0.0, LegKinematics::SignY(leg) * kUrdfThighOffsetY, -h);
      EXPECT_LT((kin_.FootPosition(leg, q) - expected).norm(), 1e-12)
          << kLegNames[leg] << " h = " << h;
    }
  }
}

TEST_F(LegKinematicsTest, StandJointsRejectsUnreachableHeights) {
  EXPECT_THROW(kin_.StandJoints(0.6), std::invalid_argument);   // beyond 0.5 m reach
  EXPECT_THROW(kin_.StandJoints(0.49), std::invalid_argument);  // calf would be ~ -0.4 rad
  EXPECT_THROW(kin_.StandJoints(0.05), std::invalid_argument);  // calf would be < -2.775 rad
  EXPECT_THROW(kin_.StandJoints(-0.3), std::invalid_argument);  // not below the thigh joint
  EXPECT_THROW(kin_.StandJoints(0.0), std::invalid_argument);
}

TEST_F(LegKinematicsTest, LimitsAreTheUrdfOnes) {
  const LegJointLimits& lim = kin_.limits();
  // The URDF's ranges (models/aliengo/robot.yaml writes them to 12 digits).
  EXPECT_NEAR(lim.lower(0), -1.2217304763960306, 1e-10);
  EXPECT_NEAR(lim.upper(0), 1.2217304763960306, 1e-10);
  EXPECT_NEAR(lim.lower(2), -2.775073510670984, 1e-10);
  EXPECT_NEAR(lim.upper(2), -0.6457718232379019, 1e-10);
  EXPECT_EQ(lim.lower(1), -1.0);  // the thigh's window: Aliengo's thigh joint is continuous
  EXPECT_EQ(lim.upper(1), 3.5);
  EXPECT_LT(lim.upper(1) - lim.lower(1), 2.0 * kPi);  // thigh window unique modulo 2π
  EXPECT_TRUE(lim.Contains(Eigen::Vector3d(0.0, 0.8, -1.6)));
  EXPECT_FALSE(lim.Contains(Eigen::Vector3d(0.0, 0.8, -0.5)));
  EXPECT_FALSE(lim.Contains(Eigen::Vector3d(1.3, 0.8, -1.6)));
}

}  // namespace
}  // namespace bbq
