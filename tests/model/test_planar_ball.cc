// The planar SRBM, the ballistic ball, the collision law and the Jet AD they are differentiated
// with.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "bbq/model/ball.h"
#include "bbq/model/jet.h"
#include "bbq/model/planar.h"

namespace bbq {
namespace {

// A robot and a ball of round numbers (the structs hold no robot's numbers of their own).
PlanarModel TestRobot() {
  PlanarModel m;
  m.mass = 25.0;
  m.inertia = 1.0;
  m.foot_front_x = 0.24;
  m.foot_rear_x = -0.24;
  return m;
}

BallModel TestBall() {
  BallModel b;
  b.contact_height = 0.07;
  return b;
}

TEST(Planar, RotationMapsBodyAxesAsDesignSays) {
  const double th = 0.3;
  double x, z;
  RotatePlanar(th, 1.0, 0.0, &x, &z);  // body x̂ -> (cos θ, −sin θ)
  EXPECT_NEAR(x, std::cos(th), 1e-15);
  EXPECT_NEAR(z, -std::sin(th), 1e-15);
  RotatePlanar(th, 0.0, 1.0, &x, &z);  // body ẑ -> (sin θ, cos θ)
  EXPECT_NEAR(x, std::sin(th), 1e-15);
  EXPECT_NEAR(z, std::cos(th), 1e-15);
}

TEST(Planar, HoveringForceGivesZeroAcceleration) {
  const PlanarModel m = TestRobot();
  const double x[6] = {0, 0.3, 0, 0, 0, 0};
  const double f = 0.5 * m.mass * m.gravity;
  const double u[4] = {0, f, 0, f};  // symmetric feet: no torque
  double a[3];
  PlanarAcceleration(m, x, u, a);
  EXPECT_NEAR(a[0], 0.0, 1e-12);
  EXPECT_NEAR(a[1], 0.0, 1e-12);
  EXPECT_NEAR(a[2], 0.0, 1e-12);
}

TEST(Planar, FrontPushPitchesNoseUp) {
  const PlanarModel m = TestRobot();
  const double x[6] = {0, 0.3, 0, 0, 0, 0};
  const double u[4] = {0, 100.0, 0, 0};  // only the front feet push up
  double a[3];
  PlanarAcceleration(m, x, u, a);
  // Nose up is negative pitch (θ about +y): τ_y = −r_x f_z = −0.24·100.
  EXPECT_NEAR(a[2], -m.foot_front_x * 100.0 / m.inertia, 1e-12);
  EXPECT_LT(a[2], 0.0);
}

TEST(Planar, StepIsExactForConstantForceTranslation) {
  const PlanarModel m = TestRobot();
  const double x[6] = {0.1, 0.3, 0.0, 0.2, -0.1, 0.0};
  const double u[4] = {10.0, 200.0, 5.0, 180.0};
  double a[3], xn[6];
  PlanarAcceleration(m, x, u, a);
  const double dt = 0.01;
  PlanarStep(m, x, u, dt, xn);
  EXPECT_NEAR(xn[0], x[0] + x[3] * dt + 0.5 * a[0] * dt * dt, 1e-15);
  EXPECT_NEAR(xn[4], x[4] + a[1] * dt, 1e-15);
  // The translation under constant force in small sub-steps converges to the same point.
  double y[6];
  std::copy(x, x + 6, y);
  for (int i = 0; i < 1000; ++i) {
    double ya[3];
    PlanarAcceleration(m, y, u, ya);
    for (int j = 0; j < 2; ++j) {
      y[j] += y[j + 3] * dt / 1000 + 0.5 * ya[j] * (dt / 1000) * (dt / 1000);
      y[j + 3] += ya[j] * dt / 1000;
    }
  }
  EXPECT_NEAR(y[0], xn[0], 1e-12);
  EXPECT_NEAR(y[1], xn[1], 1e-12);
}

TEST(Ball, DropOnStillFlatTrunkBouncesToESquaredHeight) {
  BallModel b = TestBall();
  b.restitution = 0.8;
  const double drop = 1.0, g = b.gravity;
  const double q[6] = {0, 0.3, 0, 0, 0, 0};
  const double v_in[2] = {0, -std::sqrt(2 * g * drop)};
  double v_out[2], approach;
  CollideBall(b, q, 0.1, v_in, v_out, &approach);
  EXPECT_LT(approach, 0.0);
  EXPECT_NEAR(v_out[0], 0.0, 1e-12);
  EXPECT_NEAR(v_out[1] * v_out[1] / (2 * g), b.restitution * b.restitution * drop, 1e-12);
}

TEST(Ball, TiltedTrunkMirrorsTheDirection) {
  BallModel b = TestBall();
  b.restitution = 1.0;  // elastic: pure mirror about the normal
  const double th = 0.2;
  const double q[6] = {0, 0.3, th, 0, 0, 0};
  const double v_in[2] = {0, -3.0};
  double v_out[2], approach;
  CollideBall(b, q, 0.0, v_in, v_out, &approach);
  const double n[2] = {std::sin(th), std::cos(th)};
  const double vn = v_in[0] * n[0] + v_in[1] * n[1];
  EXPECT_NEAR(v_out[0], v_in[0] - 2 * vn * n[0], 1e-12);
  EXPECT_NEAR(v_out[1], v_in[1] - 2 * vn * n[1], 1e-12);
  // Nose down (θ > 0) tilts the normal forward: the ball goes forward.
  EXPECT_GT(v_out[0], 0.0);
}

TEST(Ball, MovingTrunkAddsOnePlusETimesItsNormalSpeed) {
  BallModel b = TestBall();
  b.restitution = 0.8;
  const double q[6] = {0, 0.3, 0, 0, 1.0, 0};  // rising at 1 m/s
  const double v_in[2] = {0, -2.0};
  double v_out[2], approach;
  CollideBall(b, q, 0.0, v_in, v_out, &approach);
  EXPECT_NEAR(v_out[1], 0.8 * 2.0 + 1.8 * 1.0, 1e-12);
  EXPECT_NEAR(approach, -3.0, 1e-12);
}

TEST(Ball, RecoilConservesMomentumAndKeepsTheRestitutionOfTheRelativeSpeed) {
  // A light robot (m = 2 kg, I = 0.05 kg m²) makes the recoil visible: the ball's normal
  // impulse J changes the robot's CoM velocity by −J n / m and its pitch rate by the moment
  // of −J n about the CoM over I; afterwards the contact point's normal speed relative to the
  // ball is −e times the speed before.
  BallModel b = TestBall();
  b.restitution = 0.7;
  const double m_b = 0.057, m = 2.0, I = 0.05;
  b.recoil_mass_ratio = m_b / m;
  b.recoil_inertia_ratio = m_b / I;
  const double l = 0.15, th = 0.1;
  const double q[6] = {0, 0.3, th, 0.2, 0.8, 0.5};
  const double v_in[2] = {0.3, -4.0};
  double v_out[2], approach;
  CollideBall(b, q, l, v_in, v_out, &approach);
  const double n[2] = {std::sin(th), std::cos(th)};
  const double J = m_b * ((v_out[0] - v_in[0]) * n[0] + (v_out[1] - v_in[1]) * n[1]);  // on ball
  // Tangential ball velocity unchanged (k_t = 1), so the impulse is along n.
  EXPECT_NEAR((v_out[0] - v_in[0]) * n[1] - (v_out[1] - v_in[1]) * n[0], 0.0, 1e-12);
  // Robot after: CoM velocity and pitch rate (body-z impulse −J n at (l, h): torque_y = −J l
  // about +y with this file's sign convention, d/dθ of R b = (r_z, −r_x)).
  double q_after[6];
  for (int i = 0; i < 6; ++i) q_after[i] = q[i];
  q_after[3] -= J * n[0] / m;
  q_after[4] -= J * n[1] / m;
  q_after[5] += J * l / I;
  double vp0[2], vp1[2];
  ContactPointVelocity(b, q, l, &vp0[0], &vp0[1]);
  ContactPointVelocity(b, q_after, l, &vp1[0], &vp1[1]);
  const double u0 = (v_in[0] - vp0[0]) * n[0] + (v_in[1] - vp0[1]) * n[1];
  const double u1 = (v_out[0] - vp1[0]) * n[0] + (v_out[1] - vp1[1]) * n[1];
  EXPECT_NEAR(u0, approach, 1e-12);
  EXPECT_NEAR(u1, -b.restitution * u0, 1e-9);
  // And the robot's recoil is what makes it differ from the immovable-robot law.
  BallModel rigid = b;
  rigid.recoil_mass_ratio = rigid.recoil_inertia_ratio = 0.0;
  double v_rigid[2];
  CollideBall(rigid, q, l, v_in, v_rigid, &approach);
  EXPECT_GT(std::hypot(v_rigid[0], v_rigid[1]), std::hypot(v_out[0], v_out[1]) + 0.05);
}

TEST(Ball, ContactPointVelocityIncludesRotation) {
  BallModel b = TestBall();
  const double q[6] = {0, 0.3, 0.1, 0.2, 0.5, 2.0};
  const double l = 0.15;
  double vx, vz;
  ContactPointVelocity(b, q, l, &vx, &vz);
  // Finite difference of the contact point position along the motion.
  auto point = [&](double t, double* px, double* pz) {
    double rx, rz;
    RotatePlanar(q[2] + q[5] * t, l, b.contact_height, &rx, &rz);
    *px = q[0] + q[3] * t + rx;
    *pz = q[1] + q[4] * t + rz;
  };
  const double h = 1e-6;
  double ax, az, bx, bz;
  point(h, &ax, &az);
  point(-h, &bx, &bz);
  EXPECT_NEAR(vx, (ax - bx) / (2 * h), 1e-8);
  EXPECT_NEAR(vz, (az - bz) / (2 * h), 1e-8);
}

TEST(Ball, LandingTimeIsTheDescendingRoot) {
  const double g = 9.81;
  const double tau = LandingTime(1.0, 2.0, 0.5, g);
  EXPECT_NEAR(1.0 + 2.0 * tau - 0.5 * g * tau * tau, 0.5, 1e-12);
  EXPECT_LT(2.0 - g * tau, 0.0);
  EXPECT_TRUE(std::isnan(LandingTime(0.1, 0.5, 1.0, g)));  // never gets that high
}

// f(a, b) = sin(a) b² / sqrt(a + 2) + cos(b) a: Jet derivatives against finite differences.
template <class T>
T TestFunction(const T& a, const T& b) {
  using std::cos;
  using std::sin;
  using std::sqrt;
  return sin(a) * b * b / sqrt(a + 2.0) + cos(b) * a - 3.0 / (b + 4.0);
}

TEST(Jet, GradientAndHessianMatchFiniteDifferences) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    const double a = U(rng), b = U(rng);
    using J = Jet<2>;
    const J f = TestFunction(J::Variable(a, 0), J::Variable(b, 1));
    EXPECT_NEAR(f.v, TestFunction(a, b), 1e-14);
    const double h = 1e-5;
    const double ga = (TestFunction(a + h, b) - TestFunction(a - h, b)) / (2 * h);
    const double gb = (TestFunction(a, b + h) - TestFunction(a, b - h)) / (2 * h);
    EXPECT_NEAR(f.g[0], ga, 1e-8);
    EXPECT_NEAR(f.g[1], gb, 1e-8);
    // Hessian by differencing the Jet gradient.
    const J fa = TestFunction(J::Variable(a + h, 0), J::Variable(b, 1));
    const J fa2 = TestFunction(J::Variable(a - h, 0), J::Variable(b, 1));
    const J fb = TestFunction(J::Variable(a, 0), J::Variable(b + h, 1));
    const J fb2 = TestFunction(J::Variable(a, 0), J::Variable(b - h, 1));
    EXPECT_NEAR(f.hess(0, 0), (fa.g[0] - fa2.g[0]) / (2 * h), 1e-7);
    EXPECT_NEAR(f.hess(0, 1), (fb.g[0] - fb2.g[0]) / (2 * h), 1e-7);
    EXPECT_NEAR(f.hess(1, 0), (fa.g[1] - fa2.g[1]) / (2 * h), 1e-7);
    EXPECT_NEAR(f.hess(1, 1), (fb.g[1] - fb2.g[1]) / (2 * h), 1e-7);
  }
}

}  // namespace
}  // namespace bbq
