// The trunk's sideways motion of a jump (README "Lateral offsets"): the planar plan stays in
// the robot's sagittal plane (x, z, pitch), and the CoM's y is shaped separately, so that the
// trunk top's centre is under a ball that comes down beside the robot. Pure math, shared by the
// planner (which chooses it and checks the reach) and the jump MPC (which tracks it).
//
// Stance, s = t − t_j ∈ [0, T], T = t_t − t_j, the feet fixed: the sideways ground force a fixed
// share κ of the normal one, f_y = κ Σ f_z, so it stays inside the friction cone (|κ| <= μ) all
// through the push and vanishes with the normal force at take-off. The planar plan has
// m (z̈ + g) = Σ f_z, so ÿ = κ (z̈ + g), and from the start (y_0, ẏ_0) with the plan's CoM
// height z(s) (z_0, ż_0 at t_j):
//   y(s) = y_0 + ẏ_0 s + κ (z(s) − z_0 − ż_0 s + ½ g s²),   ẏ(s) = ẏ_0 + κ (ż(s) − ż_0 + g s).
// At take-off y_T = y_0 + ẏ_0 T + κ A, ẏ_T = ẏ_0 + κ B, with A = z_T − z_0 − ż_0 T + ½ g T² and
// B = ż_T − ż_0 + g T (both > 0 for a push upwards). Flight, u = t − t_t: y = y_T + ẏ_T u (no
// sideways force). At the hit, u = t_f = t_h − t_t:
//   y_h = y_0 + ẏ_0 (T + t_f) + κ (A + B t_f),
// so the one κ that puts the CoM at y_h = Y is κ = (Y − y_0 − ẏ_0 (T + t_f)) / (A + B t_f).
// A sideways landing is the risk of it (the robot lands moving sideways), so the motion is the
// least that brings the ball within `deadband` of the top's centre: Y = the CoM's coasting hit
// y_c = y_0 + ẏ_0 (T + t_f) if the wanted one is within deadband of it, else the wanted one
// less deadband towards y_c.
// Limits (LateralLimits), each linear in κ, so together an interval κ is clamped to (the reach
// falls short of Y there):
//   friction   |κ| <= force_ratio_max,
//   speed      |ẏ_T| <= speed_max,
//   hip reach  |y_T − y_feet| <= shift_max (y_feet: the middle of the stance feet, W).
// Should the start itself break the speed or reach limit (a re-plan mid-stance), those two are
// dropped and only the friction limit holds.
#pragma once

#include <algorithm>
#include <cmath>

namespace bbq {

struct LateralLimits {
  double force_ratio_max = 0.3;  // -, |f_y| / Σ f_z (a share of the friction coefficient)
  double speed_max = 0.6;        // m/s, |ẏ| at take-off
  double shift_max = 0.06;       // m, |y_T − y_feet| (hip abduction)
  double deadband = 0.0;         // m, the ball off the top's centre that needs no motion
  bool enabled() const { return force_ratio_max > 0.0 && speed_max > 0.0 && shift_max > 0.0; }
};

// The robot's sideways start, measured (or the configured crouch: all 0). W.
struct LateralStart {
  double y = 0.0, vy = 0.0;  // m, m/s: the whole-robot CoM's y and ẏ
  double y_feet = 0.0;       // m, the middle of the stance feet's y
  double base_offset = 0.0;  // m, the base origin's y minus the CoM's (the trunk top's centre)
};

struct LateralMotion {
  double y0 = 0.0, vy0 = 0.0;                // m, m/s: the CoM's start at t_j (W)
  double z0 = 0.0, vz0 = 0.0;                // m, m/s: the plan's CoM height and its rate at t_j
  double gravity = 9.81;                     // m/s²
  double T = 0.0;                            // s, the stance t_t − t_j
  double kappa = 0.0;                        // -, κ = f_y / Σ f_z (0: coast at ẏ_0)
  double takeoff_y = 0.0, takeoff_vy = 0.0;  // m, m/s: y_T, ẏ_T
  double wanted = 0.0;   // m: the CoM y at the hit that puts the ball at the top's centre
  double aim = 0.0;      // m, Y: the one aimed at (wanted within the deadband)
  double hit_y = 0.0;    // m, y_h: the one made (= aim unless a limit bound)
  bool limited = false;  // a limit kept y_h from Y

  // The stance at s = t − t_j ∈ [0, T], where the plan's CoM height is z and its rate ż.
  void AtStance(double s, double z, double vz, double* y, double* vy) const {
    *y = y0 + vy0 * s + kappa * (z - z0 - vz0 * s + 0.5 * gravity * s * s);
    *vy = vy0 + kappa * (vz - vz0 + gravity * s);
  }
  // The flight at u = t − t_t >= 0.
  void AtFlight(double u, double* y, double* vy) const {
    *y = takeoff_y + takeoff_vy * u;
    *vy = takeoff_vy;
  }
};

// The motion from (y0, vy0) over the plan's stance (T > 0, its CoM height z0, ż0 at t_j and
// zT, żT at take-off) and a flight t_f (s, >= 0) to the hit that brings the CoM to `wanted`
// there, within `limits` around the feet's middle y_feet. Disabled limits: coast (κ = 0).
inline LateralMotion PlanLateralMotion(const LateralLimits& limits, double gravity, double y0,
                                       double vy0, double y_feet, double z0, double vz0, double zT,
                                       double vzT, double T, double t_f, double wanted) {
  LateralMotion m;
  m.y0 = y0, m.vy0 = vy0, m.z0 = z0, m.vz0 = vz0, m.gravity = gravity, m.T = T;
  m.wanted = wanted;
  const double A = zT - z0 - vz0 * T + 0.5 * gravity * T * T;
  const double B = vzT - vz0 + gravity * T;
  const double coast = y0 + vy0 * (T + t_f), off = wanted - coast;
  m.aim = std::abs(off) <= limits.deadband ? coast : wanted - std::copysign(limits.deadband, off);
  if (limits.speed_max > 0.0 && limits.shift_max > 0.0 && T > 0.0 && A > 0.0 && B > 0.0) {
    const double want = (m.aim - coast) / (A + B * t_f);
    double lo = -limits.force_ratio_max, hi = limits.force_ratio_max;
    // ẏ_T = ẏ_0 + κ B within ±speed_max; y_T − y_feet = y_0 − y_feet + ẏ_0 T + κ A within
    // ±shift_max.
    const double d0 = y0 - y_feet + vy0 * T;
    const double lo2 = std::max({lo, (-limits.speed_max - vy0) / B, (-limits.shift_max - d0) / A});
    const double hi2 = std::min({hi, (limits.speed_max - vy0) / B, (limits.shift_max - d0) / A});
    if (lo2 <= hi2) lo = lo2, hi = hi2;
    m.kappa = std::clamp(want, lo, hi);
  }
  m.takeoff_y = y0 + vy0 * T + m.kappa * A;
  m.takeoff_vy = vy0 + m.kappa * B;
  m.hit_y = m.takeoff_y + m.takeoff_vy * t_f;
  m.limited = std::abs(m.hit_y - m.aim) > 1e-9;
  return m;
}

}  // namespace bbq
