// The ball: ballistic flight, the ball–trunk collision law, and the landing point.
//
// Ballistic (no drag): p(t) = p0 + v0 t + ½ (0, −g) t².
//
// Collision (DESIGN.md §3.1–3.2). At the hit the trunk is at planar state q = [x, z, θ, ẋ, ż, θ̇]
// and touches the ball at the contact point c = p_com + R(θ) [l, h] on the trunk top
// (l along the trunk from the CoM, h = CoM-to-top distance); the ball centre is at
// p_com + R(θ) [l, h + r]. Normal n = R(θ) ẑ = (sin θ, cos θ), tangent t = R(θ) x̂.
// Contact-point velocity v_p = v_com + θ̇ ŷ × (c − p_com) = v_com + θ̇ (r_z, −r_x).
// The normal relative velocity u = (v⁻ − v_p)·n is reversed and scaled, u⁺ = −e u, and the
// impulse is shared with the robot's recoil at the contact point, whose effective mass is
// m_eff = 1 / (1/m + l²/I) (a normal impulse along body z at lever arm l along the trunk):
//   v⁺·n = v⁻·n − (1 + e) u / (1 + m_b / m_eff),    v⁺·t = v_p·t + k_t (v⁻·t − v_p·t),
// which for m_b / m_eff → 0 (robot unchanged by the impact) is v⁺·n = −e v⁻·n + (1 + e) v_p·n.
// The recoil is ~0.5 % of the impulse for the tennis ball on Aliengo (l = 0.22 m: 0.46 %).
//
// Landing: after the hit the ball centre descends through z_land = target_z + r at
//   τ = (v_z + sqrt(v_z² + 2 g (z_h − z_land))) / g after the hit (the later root).
#pragma once

#include <cmath>
#include <limits>

#include "bbq/model/planar.h"

namespace bbq {

struct BallModel {
  double radius = 0.0335;       // m
  double gravity = 9.81;        // m/s^2
  double restitution = 0.8;     // e
  double tangential_keep = 1.0; // k_t
  // m, planar point (the CoM) to the trunk top (h): the robot's (plan/planner.h MakeProblemData)
  double contact_height = std::numeric_limits<double>::quiet_NaN();
  double recoil_mass_ratio = 0.0;     // m_b / m (0: immovable robot)
  double recoil_inertia_ratio = 0.0;  // m_b / I, 1/m² (pitch inertia I about the CoM)
};

template <class T>
void BallisticState(const double* p0, const double* v0, double gravity, const T& t, T* p, T* v) {
  p[0] = p0[0] + v0[0] * t;
  p[1] = p0[1] + v0[1] * t - 0.5 * gravity * t * t;
  v[0] = T(v0[0]);
  v[1] = v0[1] - gravity * t;
}

// Ball centre position relative to the CoM for a hit at l along the trunk with pitch θ.
template <class T>
void BallCentreOffset(const BallModel& b, const T& theta, const T& l, T* dx, T* dz) {
  RotatePlanar<T, T>(theta, l, T(b.contact_height + b.radius), dx, dz);
}

// Velocity of the trunk point at body offset (l, h) for trunk state q[6].
template <class T>
void ContactPointVelocity(const BallModel& b, const T* q, const T& l, T* vpx, T* vpz) {
  T rx, rz;
  RotatePlanar<T, T>(q[2], l, T(b.contact_height), &rx, &rz);
  *vpx = q[3] + q[5] * rz;
  *vpz = q[4] - q[5] * rx;
}

// Ball velocity after the hit from its velocity v_in before, trunk state q and contact l.
// Also returns the normal approach speed (v⁻ − v_p)·n (negative when approaching).
template <class T>
void CollideBall(const BallModel& b, const T* q, const T& l, const T* v_in, T* v_out,
                 T* approach) {
  using std::cos;
  using std::sin;
  T vpx, vpz;
  ContactPointVelocity(b, q, l, &vpx, &vpz);
  const T nx = sin(q[2]), nz = cos(q[2]);  // n = R ẑ
  const T tx = nz, tz = -nx;                // t = R x̂ = (cos θ, −sin θ)
  const T vn = v_in[0] * nx + v_in[1] * nz, vt = v_in[0] * tx + v_in[1] * tz;
  const T pn = vpx * nx + vpz * nz, pt = vpx * tx + vpz * tz;
  const T share = 1.0 / (1.0 + b.recoil_mass_ratio + b.recoil_inertia_ratio * l * l);
  const T out_n = vn - (1.0 + b.restitution) * (vn - pn) * share;
  const T out_t = pt + b.tangential_keep * (vt - pt);
  v_out[0] = out_n * nx + out_t * tx;
  v_out[1] = out_n * nz + out_t * tz;
  *approach = vn - pn;
}

// Time after the hit at which the ball centre, at height z with vertical speed vz, descends
// through z_land. Returns NaN when it never reaches that height (negative discriminant).
inline double LandingTime(double z, double vz, double z_land, double gravity) {
  const double disc = vz * vz + 2.0 * gravity * (z - z_land);
  if (disc < 0.0) return std::nan("");
  return (vz + std::sqrt(disc)) / gravity;
}

}  // namespace bbq
