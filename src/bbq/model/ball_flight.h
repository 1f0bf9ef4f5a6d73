// The ball's free flight in 3D, through air: one model for the simulation check, the planner's
// drag correction and the ball estimator.
//
//   ṗ = v,   v̇ = g + a_d(v),   g = (0, 0, −gravity),   a_d(v) = −k |v| v,
//   k = ρ C_d A / (2 m),  A = π r²   (quadratic drag of a sphere; 1/m)
//
// The Reynolds number of a tennis ball at 2–8 m/s is 9e3–3.6e4, deep in the quadratic regime
// (C_d ≈ 0.55 for a new tennis ball, Mehta & Pallis 2001, "Sports ball aerodynamics"); the linear
// (Stokes) part 3π μ d v is ~1 % of it at 3 m/s and is left out. k = 0 is vacuum, and then
// PropagateBall is exact: RK4 integrates a quadratic in t without error.
//
// Jacobian of the drag (for the EKF): ∂a_d/∂v = −k (|v| I + v vᵀ / |v|)  (0 at v = 0).
#pragma once

#include <Eigen/Core>
#include <cmath>

namespace bbq {

struct BallFlight {
  double gravity = 9.81;  // m/s²
  double drag_k = 0.0;    // 1/m, k above (0: vacuum)

  // k from the air and the ball: density ρ (kg/m³), drag coefficient C_d, radius (m), mass (kg).
  static BallFlight FromAir(double gravity, double density, double drag_coefficient,
                            double radius, double mass) {
    BallFlight f;
    f.gravity = gravity;
    f.drag_k = density * drag_coefficient * M_PI * radius * radius / (2.0 * mass);
    return f;
  }
};

inline Eigen::Vector3d BallAcceleration(const BallFlight& f, const Eigen::Vector3d& v) {
  return Eigen::Vector3d(0.0, 0.0, -f.gravity) - f.drag_k * v.norm() * v;
}

// ∂v̇/∂v (3×3).
inline Eigen::Matrix3d BallDragJacobian(const BallFlight& f, const Eigen::Vector3d& v) {
  const double s = v.norm();
  if (s == 0.0 || f.drag_k == 0.0) return Eigen::Matrix3d::Zero();
  return -f.drag_k * (s * Eigen::Matrix3d::Identity() + v * v.transpose() / s);
}

// Advances (p, v) by dt (s, either sign) with RK4 steps no longer than max_step.
inline void PropagateBall(const BallFlight& f, double dt, Eigen::Vector3d* p, Eigen::Vector3d* v,
                          double max_step = 2e-3) {
  if (dt == 0.0) return;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(dt) / max_step)));
  const double h = dt / n;
  for (int i = 0; i < n; ++i) {
    const Eigen::Vector3d p0 = *p, v0 = *v;
    const Eigen::Vector3d a1 = BallAcceleration(f, v0);
    const Eigen::Vector3d v2 = v0 + 0.5 * h * a1, a2 = BallAcceleration(f, v2);
    const Eigen::Vector3d v3 = v0 + 0.5 * h * a2, a3 = BallAcceleration(f, v3);
    const Eigen::Vector3d v4 = v0 + h * a3, a4 = BallAcceleration(f, v4);
    *p = p0 + h / 6.0 * (v0 + 2.0 * v2 + 2.0 * v3 + v4);
    *v = v0 + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  }
}

// The first time t in (0, t_max] at which the ball, starting at (p, v), descends through height
// z (p_z crosses z from above with v_z < 0). On success *p and *v are the state there and *t
// the time (s, to ~1e-9 s); returns false (p, v unspecified) if it does not within t_max.
inline bool BallDescendsThrough(const BallFlight& f, double z, double t_max, Eigen::Vector3d* p,
                                Eigen::Vector3d* v, double* t, double step = 2e-3) {
  double time = 0.0;
  while (time < t_max) {
    const double h = std::min(step, t_max - time);
    Eigen::Vector3d p1 = *p, v1 = *v;
    PropagateBall(f, h, &p1, &v1, h);
    if (p1.z() <= z && v1.z() < 0.0 && p->z() > z) {
      // Bisection on the step: the crossing is in (time, time + h].
      double lo = 0.0, hi = h;
      for (int i = 0; i < 60 && hi - lo > 1e-10; ++i) {
        const double mid = 0.5 * (lo + hi);
        Eigen::Vector3d pm = *p, vm = *v;
        PropagateBall(f, mid, &pm, &vm, mid);
        (pm.z() > z ? lo : hi) = mid;
      }
      PropagateBall(f, hi, p, v, hi);
      *t = time + hi;
      return true;
    }
    *p = p1;
    *v = v1;
    time += h;
  }
  return false;
}

}  // namespace bbq
