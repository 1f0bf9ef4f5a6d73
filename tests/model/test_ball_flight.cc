// The ball's 3D flight through air (model/ball_flight.h).
#include <gtest/gtest.h>

#include <cmath>

#include "bbq/model/ball.h"
#include "bbq/model/ball_flight.h"

namespace bbq {
namespace {

TEST(BallFlight, VacuumIsTheBallisticParabolaExactly) {
  const BallFlight f;  // k = 0
  Eigen::Vector3d p(0.1, -0.2, 1.8), v(0.4, 0.3, 1.0);
  const Eigen::Vector3d p0 = p, v0 = v;
  const double t = 0.77;
  PropagateBall(f, t, &p, &v);
  const Eigen::Vector3d g(0, 0, -f.gravity);
  EXPECT_LT((p - (p0 + v0 * t + 0.5 * g * t * t)).norm(), 1e-12);
  EXPECT_LT((v - (v0 + g * t)).norm(), 1e-12);
  PropagateBall(f, -t, &p, &v);  // and back
  EXPECT_LT((p - p0).norm(), 1e-12);
}

TEST(BallFlight, DragCoefficientGivesTheTennisBallsK) {
  // k = ρ C_d π r² / (2 m) = 1.204 · 0.55 · π 0.0335² / (2 · 0.057) = 0.020480 1/m.
  const BallFlight f = BallFlight::FromAir(9.81, 1.204, 0.55, 0.0335, 0.057);
  EXPECT_NEAR(f.drag_k, 0.020480, 1e-6);
}

TEST(BallFlight, DropReachesTheTerminalSpeed) {
  // Straight down: v̇ = −g + k v², terminal speed sqrt(g / k); closed form v(t) = v_t tanh(g t / v_t).
  BallFlight f;
  f.drag_k = 0.05;
  const double vt = std::sqrt(f.gravity / f.drag_k);
  for (double t : {0.3, 1.0, 5.0}) {
    Eigen::Vector3d p(0, 0, 100), v = Eigen::Vector3d::Zero();
    PropagateBall(f, t, &p, &v);
    EXPECT_NEAR(-v.z(), vt * std::tanh(f.gravity * t / vt), 1e-9) << t;
    // z(t) = z0 − (v_t² / g) ln cosh(g t / v_t)
    EXPECT_NEAR(p.z(), 100 - vt * vt / f.gravity * std::log(std::cosh(f.gravity * t / vt)), 1e-9);
  }
}

TEST(BallFlight, JacobianMatchesFiniteDifferences) {
  BallFlight f;
  f.drag_k = 0.02;
  const Eigen::Vector3d v(1.5, -0.7, -4.0);
  const Eigen::Matrix3d J = BallDragJacobian(f, v);
  const double h = 1e-6;
  for (int j = 0; j < 3; ++j) {
    Eigen::Vector3d vp = v, vm = v;
    vp(j) += h;
    vm(j) -= h;
    const Eigen::Vector3d fd = (BallAcceleration(f, vp) - BallAcceleration(f, vm)) / (2 * h);
    EXPECT_LT((J.col(j) - fd).norm(), 1e-8) << j;
  }
}

TEST(BallFlight, DescentCrossingMatchesTheBallisticLandingTime) {
  const BallFlight f;
  Eigen::Vector3d p(0.0, 0.0, 0.6), v(2.0, 0.0, 3.0);
  const double z_land = 0.0335;
  double t = 0.0;
  ASSERT_TRUE(BallDescendsThrough(f, z_land, 5.0, &p, &v, &t));
  EXPECT_NEAR(t, LandingTime(0.6, 3.0, z_land, f.gravity), 1e-8);
  EXPECT_NEAR(p.z(), z_land, 1e-7);
  EXPECT_NEAR(p.x(), 2.0 * t, 1e-8);
  // Drag shortens the flight and the throw.
  BallFlight air = f;
  air.drag_k = 0.0205;
  Eigen::Vector3d pa(0.0, 0.0, 0.6), va(2.0, 0.0, 3.0);
  double ta = 0.0;
  ASSERT_TRUE(BallDescendsThrough(air, z_land, 5.0, &pa, &va, &ta));
  EXPECT_LT(ta, t);
  EXPECT_LT(pa.x(), p.x());
  // Never crossing: a ball already below.
  Eigen::Vector3d pb(0, 0, 0.01), vb(0, 0, -1);
  EXPECT_FALSE(BallDescendsThrough(f, z_land, 1.0, &pb, &vb, &t));
}

}  // namespace
}  // namespace bbq
