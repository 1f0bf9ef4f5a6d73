// The trunk's sideways motion (model/lateral_motion.h): the stance's y follows ÿ = κ (z̈ + g)
// from the start, the flight coasts, the hit lands where asked unless a limit binds, and the
// limits, the deadband and a start beyond the limits behave as the header says.
#include <gtest/gtest.h>

#include <cmath>

#include "bbq/model/lateral_motion.h"

namespace bbq {
namespace {

constexpr double kG = 9.81;
constexpr double kT = 0.3, kTf = 0.15;  // s: stance, take-off to hit

// A push's CoM height: from 0.27 m at rest up 0.12 m, leaving at 1.5 m/s (a cubic in s).
double Z(double s, double* vz = nullptr, double* az = nullptr) {
  const double z0 = 0.27, dz = 0.12, vT = 1.5;
  // z = z0 + a s² + b s³ with z(T) = z0 + dz, ż(T) = vT.
  const double b = (vT * kT - 2.0 * dz) / (kT * kT * kT), a = (dz - b * kT * kT * kT) / (kT * kT);
  if (vz) *vz = 2.0 * a * s + 3.0 * b * s * s;
  if (az) *az = 2.0 * a + 6.0 * b * s;
  return z0 + a * s * s + b * s * s * s;
}

LateralMotion Plan(const LateralLimits& limits, double y0, double vy0, double wanted) {
  double vz0, vzT;
  const double z0 = Z(0.0, &vz0), zT = Z(kT, &vzT);
  return PlanLateralMotion(limits, kG, y0, vy0, /*y_feet=*/0.0, z0, vz0, zT, vzT, kT, kTf, wanted);
}

TEST(LateralMotion, TheStanceFollowsTheForceShareAndTheHitLandsWhereAsked) {
  LateralLimits loose{1.0, 10.0, 1.0, 0.0};
  const LateralMotion m = Plan(loose, 0.01, -0.02, 0.12);
  EXPECT_FALSE(m.limited);
  EXPECT_NEAR(m.hit_y, 0.12, 1e-12);
  double y, vy;
  m.AtFlight(kTf, &y, &vy);
  EXPECT_NEAR(y, 0.12, 1e-12);
  // ẏ is y's derivative and ÿ = κ (z̈ + g) (central differences along the stance).
  const double h = 1e-5;
  for (const double s : {0.02, 0.1, 0.17, 0.29}) {
    double vz, az, vzp, vzm, yp, ym, vp, vm;
    const double z = Z(s, &vz, &az), zp = Z(s + h, &vzp), zm = Z(s - h, &vzm);
    m.AtStance(s, z, vz, &y, &vy);
    m.AtStance(s + h, zp, vzp, &yp, &vp);
    m.AtStance(s - h, zm, vzm, &ym, &vm);
    EXPECT_NEAR((yp - ym) / (2 * h), vy, 1e-8) << s;
    EXPECT_NEAR((vp - vm) / (2 * h), m.kappa * (az + kG), 1e-6) << s;
  }
  // It starts at the start and meets the flight at take-off.
  double vz0, vzT;
  Z(0.0, &vz0);
  m.AtStance(0.0, Z(0.0), vz0, &y, &vy);
  EXPECT_EQ(y, 0.01);
  EXPECT_EQ(vy, -0.02);
  Z(kT, &vzT);
  m.AtStance(kT, Z(kT), vzT, &y, &vy);
  EXPECT_NEAR(y, m.takeoff_y, 1e-12);
  EXPECT_NEAR(vy, m.takeoff_vy, 1e-12);
  m.AtFlight(0.0, &y, &vy);
  EXPECT_EQ(y, m.takeoff_y);
}

TEST(LateralMotion, EachLimitBindsWhereItShould) {
  const double far = 0.5;  // m: beyond every limit below
  {
    const LateralMotion m = Plan({0.1, 10.0, 1.0, 0.0}, 0.0, 0.0, far);
    EXPECT_TRUE(m.limited);
    EXPECT_NEAR(m.kappa, 0.1, 1e-15);  // friction
  }
  {
    const LateralMotion m = Plan({1.0, 0.25, 1.0, 0.0}, 0.0, 0.0, far);
    EXPECT_TRUE(m.limited);
    EXPECT_NEAR(m.takeoff_vy, 0.25, 1e-12);  // speed
  }
  {
    const LateralMotion m = Plan({1.0, 10.0, 0.04, 0.0}, 0.0, 0.0, -far);
    EXPECT_TRUE(m.limited);
    EXPECT_NEAR(m.takeoff_y, -0.04, 1e-12);  // hip reach, from the feet
  }
  // A start already beyond the speed limit (a re-plan mid-stance): only friction holds.
  const LateralMotion m = Plan({0.2, 0.25, 0.04, 0.0}, 0.0, 0.5, -0.3);
  EXPECT_NEAR(m.kappa, -0.2, 1e-15);
  EXPECT_TRUE(m.limited);
}

TEST(LateralMotion, TheDeadbandAsksForTheLeastMotion) {
  const LateralLimits l{1.0, 10.0, 1.0, 0.03};
  const double coast = 0.01 + 0.1 * (kT + kTf);  // y0 + ẏ0 (T + t_f)
  EXPECT_EQ(Plan(l, 0.01, 0.1, coast + 0.029).kappa, 0.0);
  const LateralMotion m = Plan(l, 0.01, 0.1, coast + 0.08);
  EXPECT_NEAR(m.aim, coast + 0.05, 1e-12);
  EXPECT_NEAR(m.hit_y, coast + 0.05, 1e-12);
  EXPECT_NEAR(Plan(l, 0.01, 0.1, coast - 0.08).hit_y, coast - 0.05, 1e-12);
}

}  // namespace
}  // namespace bbq
