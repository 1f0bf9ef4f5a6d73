// The planar (sagittal x–z) single-rigid-body model of the jump planner (paper eq. 1).
//
// State  x = [x, z, θ, ẋ, ż, θ̇]: CoM position in W (m), pitch θ (rad, rotation about +y, so
// positive θ is nose down), and their rates. Input u = [f_fx, f_fz, f_rx, f_rz]: the ground's
// force on the front leg pair and on the rear leg pair (N, W). Feet are fixed in W during
// stance at p_f, p_r.
//
//   m ẍ = f_fx + f_rx,   m z̈ = f_fz + f_rz − m g,
//   I θ̈ = Σ_i (r_i,z f_i,x − r_i,x f_i,z),   r_i = p_i − p_com   (y-component of r × f).
//
// Rotation (DESIGN.md §2): R(θ) maps a body vector (b_x, b_z) to W as
//   R(θ) b = (cos θ b_x + sin θ b_z, −sin θ b_x + cos θ b_z),
// so body x̂ ↦ (cos θ, −sin θ) and body ẑ ↦ (sin θ, cos θ), and d/dθ (R b) = (r_z, −r_x).
//
// Discretisation (the planner's f(x, u, δt)): the acceleration a(x_k, u_k) is held constant
// over the interval, exact for the translation under constant force:
//   p_{k+1} = p_k + δt v_k + ½ δt² a_k,   v_{k+1} = v_k + δt a_k.
// Every function is templated on the scalar so the solver can differentiate it (model/jet.h).
#pragma once

#include <cmath>
#include <limits>

namespace bbq {

// The robot's numbers come from its description (plan/planner.h MakeProblemData).
struct PlanarModel {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double mass = kUnset;                              // kg
  double inertia = kUnset;                           // kg m^2, pitch inertia about the CoM
  double gravity = 9.81;                             // m/s^2, magnitude
  double foot_front_x = kUnset, foot_front_z = 0.0;  // m, front foot pair in W
  double foot_rear_x = kUnset, foot_rear_z = 0.0;    // m, rear foot pair in W
};

// (wx, wz) = R(θ) (bx, bz).
template <class T, class B>
void RotatePlanar(const T& theta, const B& bx, const B& bz, T* wx, T* wz) {
  using std::cos;
  using std::sin;
  const T c = cos(theta), s = sin(theta);
  *wx = c * bx + s * bz;
  *wz = c * bz - s * bx;
}

// a = [ẍ, z̈, θ̈] for state x[6] and input u[4].
template <class T>
void PlanarAcceleration(const PlanarModel& m, const T* x, const T* u, T* a) {
  const T rfx = m.foot_front_x - x[0], rfz = m.foot_front_z - x[1];
  const T rrx = m.foot_rear_x - x[0], rrz = m.foot_rear_z - x[1];
  a[0] = (u[0] + u[2]) * (1.0 / m.mass);
  a[1] = (u[1] + u[3]) * (1.0 / m.mass) - m.gravity;
  a[2] = (rfz * u[0] - rfx * u[1] + rrz * u[2] - rrx * u[3]) * (1.0 / m.inertia);
}

// x_next = f(x, u, δt).
template <class T, class D>
void PlanarStep(const PlanarModel& m, const T* x, const T* u, const D& dt, T* x_next) {
  T a[3];
  PlanarAcceleration(m, x, u, a);
  for (int i = 0; i < 3; ++i) {
    x_next[i] = x[i] + dt * x[i + 3] + 0.5 * dt * dt * a[i];
    x_next[i + 3] = x[i + 3] + dt * a[i];
  }
}

// Ballistic flight of the trunk for a time τ after take-off (no torque: θ̇ constant).
template <class T, class D>
void PlanarFlight(const T* x, const D& tau, double gravity, T* x_out) {
  x_out[0] = x[0] + x[3] * tau;
  x_out[1] = x[1] + x[4] * tau - 0.5 * gravity * tau * tau;
  x_out[2] = x[2] + x[5] * tau;
  x_out[3] = x[3];
  x_out[4] = x[4] - gravity * tau;
  x_out[5] = x[5];
}

// Squared sagittal distance from the hip at body offset (hip_x, 0) to a foot at (px, pz).
template <class T>
T HipToFootSquared(const T* x, double hip_x, double px, double pz) {
  T hx, hz;
  RotatePlanar<T, double>(x[2], hip_x, 0.0, &hx, &hz);
  const T dx = px - x[0] - hx, dz = pz - x[1] - hz;
  return dx * dx + dz * dz;
}

}  // namespace bbq
