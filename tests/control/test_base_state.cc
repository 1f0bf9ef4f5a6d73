// Euler angles, their rates and the planar state of a trunk point, against rotations built
// independently and against finite differences of a moving trunk.
#include <gtest/gtest.h>

#include "bbq/control/base_state.h"
#include "states.h"

namespace bbq {
namespace {

using testing::Turn;

Eigen::Quaterniond FromEuler(double roll, double pitch, double yaw) {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

TEST(BaseState, EulerZyxRecoversTheAngles) {
  for (double r : {-0.4, 0.0, 0.3})
    for (double p : {-1.0, -0.2, 0.0, 0.5})
      for (double y : {-2.5, 0.0, 1.0}) {
        const Eigen::Vector3d e = EulerZyx(FromEuler(r, p, y).toRotationMatrix());
        EXPECT_NEAR((e - Eigen::Vector3d(r, p, y)).norm(), 0.0, 1e-12);
      }
}

TEST(BaseState, PitchIsPositiveNoseDown) {
  // A nose-down trunk: body x points below the horizon.
  const Eigen::Matrix3d R = FromEuler(0.0, 0.2, 0.0).toRotationMatrix();
  EXPECT_LT((R * Eigen::Vector3d::UnitX()).z(), 0.0);
  EXPECT_NEAR(EulerZyx(R)[1], 0.2, 1e-12);
}

TEST(BaseState, EulerRatesMatchFiniteDifferences) {
  const Eigen::Quaterniond q0 = FromEuler(0.2, -0.3, 0.7);
  const Eigen::Vector3d w_B(0.5, -1.2, 0.8);
  const double h = 1e-6;
  const Eigen::Vector3d fd = (EulerZyx(Turn(q0, w_B, h).toRotationMatrix()) -
                              EulerZyx(Turn(q0, w_B, -h).toRotationMatrix())) /
                             (2.0 * h);
  const Eigen::Vector3d rates = EulerZyxRates(EulerZyx(q0.toRotationMatrix()), w_B);
  EXPECT_NEAR((rates - fd).norm(), 0.0, 1e-7);
}

TEST(BaseState, PlanarStateOfAnOffsetPointMatchesFiniteDifferences) {
  RobotState s;
  s.p_WB = Eigen::Vector3d(0.1, 0.02, 0.4);
  s.v_WB = Eigen::Vector3d(0.8, 0.1, 1.6);
  s.q_WB = FromEuler(0.05, -0.1, 0.02);
  s.w_B = Eigen::Vector3d(0.1, 0.5, -0.2);
  const Eigen::Vector3d c_B(0.01, 0.003, -0.03);
  auto at = [&](double tau) {
    RobotState r = s;
    r.p_WB = s.p_WB + tau * s.v_WB;
    r.q_WB = Turn(s.q_WB, s.w_B, tau);
    return r;
  };
  const Vector6d x = PlanarState(s, c_B);
  const double h = 1e-6;
  const Vector6d fd = (PlanarState(at(h), c_B) - PlanarState(at(-h), c_B)) / (2.0 * h);
  // Positions: x and z of p_WB + R c_B; pitch; rates are the derivatives of the first three.
  const Eigen::Vector3d p_c = s.p_WB + s.q_WB.toRotationMatrix() * c_B;
  EXPECT_NEAR(x[0], p_c.x(), 1e-12);
  EXPECT_NEAR(x[1], p_c.z(), 1e-12);
  EXPECT_NEAR(x[2], -0.1, 1e-12);
  EXPECT_NEAR((x.tail<3>() - fd.head<3>()).norm(), 0.0, 1e-7);
  // With c_B = 0 it is the base origin itself.
  const Vector6d x0 = PlanarState(s, Eigen::Vector3d::Zero());
  EXPECT_EQ(x0[0], s.p_WB.x());
  EXPECT_EQ(x0[4], s.v_WB.z());
}

}  // namespace
}  // namespace bbq
