#include "bbq/plan/prechecks.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

namespace bbq {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A closed interval; empty when lo > hi.
struct Interval {
  double lo, hi;
  bool empty() const { return !(lo <= hi); }
};

Interval Add(Interval a, Interval b) {
  return {a.lo + b.lo, a.hi + b.hi};
}
Interval Neg(Interval a) {
  return {-a.hi, -a.lo};
}
Interval Mul(Interval a, Interval b) {
  const double p[4] = {a.lo * b.lo, a.lo * b.hi, a.hi * b.lo, a.hi * b.hi};
  return {*std::min_element(p, p + 4), *std::max_element(p, p + 4)};
}
Interval Meet(Interval a, Interval b) {
  return {std::max(a.lo, b.lo), std::min(a.hi, b.hi)};
}

// Range of a cos θ + b sin θ over θ ∈ t: the endpoints and the interior stationary points
// θ = atan2(b, a) + kπ (the derivative −a sin θ + b cos θ vanishes there).
Interval CosSinRange(double a, double b, Interval t) {
  auto f = [&](double th) { return a * std::cos(th) + b * std::sin(th); };
  Interval r{std::min(f(t.lo), f(t.hi)), std::max(f(t.lo), f(t.hi))};
  const double t0 = std::atan2(b, a);
  for (int k = -4; k <= 4; ++k) {
    const double th = t0 + k * kPi;
    if (th > t.lo && th < t.hi) r = {std::min(r.lo, f(th)), std::max(r.hi, f(th))};
  }
  return r;
}

// Range of a cos θ + b sin θ with a, b themselves in intervals: the expression is linear in (a, b)
// for fixed θ, so its extremes over the (a, b) box are at the box's corners.
Interval CosSinRange(Interval a, Interval b, Interval t) {
  Interval r{1e300, -1e300};
  for (double ai : {a.lo, a.hi})
    for (double bi : {b.lo, b.hi}) {
      const Interval c = CosSinRange(ai, bi, t);
      r = {std::min(r.lo, c.lo), std::max(r.hi, c.hi)};
    }
  return r;
}

// A set of times as at most a few disjoint closed intervals (what the hit-time window becomes
// after removing the times when the ball is too high).
struct TimeSet {
  std::vector<Interval> parts;
  void Meet(Interval t) {
    std::vector<Interval> out;
    for (const Interval& p : parts)
      if (const Interval m = bbq::Meet(p, t); !m.empty()) out.push_back(m);
    parts = out;
  }
  void Remove(double a, double b) {  // removes the open interval (a, b)
    std::vector<Interval> out;
    for (const Interval& p : parts) {
      if (p.lo <= a) out.push_back({p.lo, std::min(p.hi, a)});
      if (p.hi >= b) out.push_back({std::max(p.lo, b), p.hi});
    }
    parts = out;
  }
  bool empty() const { return parts.empty(); }
  Interval Hull() const { return {parts.front().lo, parts.back().hi}; }
};

// Roots t₁ ≤ t₂ of z0 + vz t − ½ g t² = level (g > 0); false if the ball never reaches it.
bool HeightRoots(double z0, double vz, double g, double level, double* t1, double* t2) {
  const double disc = vz * vz + 2.0 * g * (z0 - level);
  if (disc < 0.0) return false;
  const double s = std::sqrt(disc);
  *t1 = (vz - s) / g;
  *t2 = (vz + s) / g;
  return true;
}

std::string Fmt(const char* format, double a = 0, double b = 0, double c = 0, double d = 0,
                double e = 0, double f = 0) {
  char buf[512];
  std::snprintf(buf, sizeof buf, format, a, b, c, d, e, f);
  return buf;
}

// m: a ball exactly at the reach (5.0 cm written as 0.05) is within it, whatever the rounding of
// trunk_width / 2 − lateral_margin.
constexpr double kLateralSlack = 1e-9;

}  // namespace

HitEnvelope ComputeHitEnvelope(const JumpProblem& problem) {
  const JumpProblemData& d = problem.data();
  const BallModel& b = d.ball;
  const double g = b.gravity;
  std::vector<double> wlo(problem.num_variables()), whi(problem.num_variables());
  std::vector<double> glo(problem.num_constraints()), ghi(problem.num_constraints());
  problem.Bounds(wlo.data(), whi.data(), glo.data(), ghi.data());
  const int xt = problem.X(problem.knots() - 1);
  using E = EventConstraint;
  auto var = [&](int i) { return Interval{wlo[i], whi[i]}; };

  // Take-off state X_t = X_{N−1}: its variable bounds (pitch, rates; z above the CoM floor).
  const Interval pitch_t = var(xt + 2), vx_t = var(xt + 3), vz_t = var(xt + 4);
  const Interval rate_t = var(xt + 5);
  // Flight time Δ = t_h − t_t: kFlightTime bounds it, and kHitAboveTakeoff (hit no lower than
  // take-off, ż_t Δ − ½ g Δ² ≥ 0 with Δ ≥ 0) gives Δ ≤ 2 ż_t / g ≤ 2 max ż_t / g.
  const int flight_row = problem.event_row(E::kFlightTime);
  Interval flight =
      Meet({std::max(glo[flight_row], 0.0), ghi[flight_row]}, {0.0, 2.0 * vz_t.hi / g});
  // Hit time t_h: its own bounds, and t_t + Δ.
  const Interval t_hit =
      Meet(var(problem.G(JumpProblem::kTh)), Add(var(problem.G(JumpProblem::kTt)), flight));

  // Take-off CoM position from the leg reach at the take-off knot (rows |foot − hip|² ≤ ℓ_max²):
  // hip = CoM + R(θ)(h_x, h_z) = (x + c h_x + s h_z, z + c h_z − s h_x), so per leg
  //   |f_x − x − (c h_x + s h_z)| ≤ ℓ_max,   |f_z − z − (c h_z − s h_x)| ≤ ℓ_max
  // over |θ_t| within its bounds; both legs at once (their θ shared: a relaxation).
  const double lmax = d.leg_length_max;
  Interval x_t{-1e300, 1e300}, z_t = var(xt + 1);
  const double foot_x[2] = {d.robot.foot_front_x, d.robot.foot_rear_x};
  const double hip_x[2] = {d.hip_front_x, d.hip_rear_x};
  for (int leg = 0; leg < 2; ++leg) {
    const Interval hx = CosSinRange(hip_x[leg], d.hip_z, pitch_t);   // c h_x + s h_z
    const Interval hz = CosSinRange(d.hip_z, -hip_x[leg], pitch_t);  // c h_z − s h_x
    x_t = Meet(x_t, {foot_x[leg] - lmax - hx.hi, foot_x[leg] + lmax - hx.lo});
    z_t = Meet(z_t, {d.foot_center_z - lmax - hz.hi, d.foot_center_z + lmax - hz.lo});
  }

  // The CoM at the hit: x_h = x_t + ẋ_t Δ, ż_h = ż_t − g Δ, θ_h within its bounds and
  // θ_t + θ̇_t Δ (kHitPitch). Height: z_h = z_t + ż_t Δ − ½ g Δ² ≥ z_t (kHitAboveTakeoff), and at
  // most max z_t + max_Δ (max ż_t Δ − ½ g Δ²), the maximum at Δ* = clamp(max ż_t / g, Δ).
  const Interval x_h = Add(x_t, Mul(vx_t, flight));
  const double dstar = std::clamp(vz_t.hi / g, flight.lo, flight.hi);
  const Interval z_h{z_t.lo, z_t.hi + vz_t.hi * dstar - 0.5 * g * dstar * dstar};
  const Interval vz_h = Add(vz_t, Neg(Mul({g, g}, flight)));
  const Interval pitch_h =
      Meet(var(problem.G(JumpProblem::kThetaH)), Add(pitch_t, Mul(rate_t, flight)));
  const Interval l_h = var(problem.G(JumpProblem::kLh));

  HitEnvelope env;
  env.t_lo = t_hit.lo;
  env.t_hi = t_hit.hi;
  env.pitch_lo = pitch_h.lo, env.pitch_hi = pitch_h.hi;
  env.l_abs_max = std::max(std::abs(l_h.lo), std::abs(l_h.hi));
  env.tau_max = whi[problem.G(JumpProblem::kTauE)];
  env.descend_speed = -ghi[problem.event_row(E::kDescend)];
  if (x_t.empty() || z_t.empty() || t_hit.empty() || pitch_h.empty()) {  // no hit at all
    env.t_lo = 1.0, env.t_hi = 0.0;
    return env;
  }
  // Ball centre at the hit: CoM + R(θ_h)(l_h, h + r) (kBallX, kBallZ), i.e. the offset
  // (c l + s (h + r), c (h + r) − s l) for l, θ_h within their bounds.
  const double hr = b.contact_height + b.radius;
  const Interval off_x = CosSinRange(l_h, {hr, hr}, pitch_h);
  const Interval off_z = CosSinRange({hr, hr}, Neg(l_h), pitch_h);
  env.x_lo = x_h.lo + off_x.lo, env.x_hi = x_h.hi + off_x.hi;
  env.z_lo = z_h.lo + off_z.lo, env.z_hi = z_h.hi + off_z.hi;
  // Contact-point velocity v_p = v_com + θ̇ (r_z, −r_x), r = R(θ_h)(l, h) (model/ball.h).
  const double h = b.contact_height;
  const Interval r_x = CosSinRange(l_h, {h, h}, pitch_h),
                 r_z = CosSinRange({h, h}, Neg(l_h), pitch_h);
  const Interval vpx = Add(vx_t, Mul(rate_t, r_z)), vpz = Add(vz_h, Neg(Mul(rate_t, r_x)));
  env.vx_lo = vpx.lo, env.vx_hi = vpx.hi;
  env.vz_lo = vpz.lo, env.vz_hi = vpz.hi;
  return env;
}

std::string InfeasibilityReason(const JumpProblem& problem, const JumpRequest& req) {
  const JumpProblemData& d = problem.data();
  const BallModel& b = d.ball;
  const double g = b.gravity;
  if (!(g > 0.0)) return "";  // the bounds below divide by g; the solver decides
  const HitEnvelope env = ComputeHitEnvelope(problem);
  if (!env.possible()) return "the planner's bounds (planner.*) leave no possible hit at all";

  // 1. Hit times: within the window, and when the ball's centre is at a height some hit can
  // have, z(t) = z0 + vz0 t − ½ g t² ∈ [z_lo, z_hi] — the ball is above z_lo on [t₁, t₂] (the
  // roots of z(t) = z_lo) and above z_hi on (t₃, t₄).
  TimeSet times{{{env.t_lo, env.t_hi}}};
  double t1, t2;
  const double apex = req.ball_z + std::pow(std::max(req.ball_vz, 0.0), 2) / (2.0 * g);
  if (!HeightRoots(req.ball_z, req.ball_vz, g, env.z_lo, &t1, &t2))
    return Fmt(
        "the ball never rises to the lowest point a hit can have: its apex %.2f m is "
        "below %.2f m",
        apex, env.z_lo);
  times.Meet({t1, t2});
  if (times.empty()) {
    if (t2 < env.t_lo)
      return Fmt(
          "the ball falls below the lowest point a hit can have (%.2f m) %.2f s after "
          "release, before the earliest possible hit at %.2f s",
          env.z_lo, t2, env.t_lo);
    return Fmt(
        "the ball is still below the lowest point a hit can have (%.2f m) when the "
        "latest possible hit passes (%.2f s after release)",
        env.z_lo, env.t_hi);
  }
  double t3, t4;
  if (HeightRoots(req.ball_z, req.ball_vz, g, env.z_hi, &t3, &t4)) times.Remove(t3, t4);
  if (times.empty())
    return Fmt(
        "the ball is too high: it stays above the highest point the trunk can reach "
        "(%.2f m) until the latest possible hit (%.2f s after release)",
        env.z_hi, env.t_hi);
  // 2. Horizontal reach: the ball's x(t) = x0 + vx0 t must be within [x_lo, x_hi].
  {
    const Interval hull = times.Hull();
    const double xa = req.ball_x + req.ball_vx * hull.lo, xb = req.ball_x + req.ball_vx * hull.hi;
    if (req.ball_vx != 0.0) {
      const double ta = (env.x_lo - req.ball_x) / req.ball_vx;
      const double tb = (env.x_hi - req.ball_x) / req.ball_vx;
      times.Meet({std::min(ta, tb), std::max(ta, tb)});
    } else if (req.ball_x < env.x_lo || req.ball_x > env.x_hi) {
      times.parts.clear();
    }
    if (times.empty())
      return Fmt(
          "the ball is out of the trunk's reach: while it is at a height a hit can have "
          "(%.2f-%.2f s after release) its x runs from %.2f to %.2f m, and a hit can "
          "only be at x in [%.2f, %.2f] m",
          hull.lo, hull.hi, std::min(xa, xb), std::max(xa, xb), env.x_lo, env.x_hi);
  }
  // 2b. Lateral reach (the lateral rule): |y(t) − y_c| = |y0 + vy0 t − y_c| <= the reach at
  // some remaining time, y_c where the reach is measured from (LateralReachCentre).
  {
    const Interval hull = times.Hull();
    const double yc = LateralReachCentre(d);
    const double ya = req.ball_y + req.ball_vy * hull.lo - yc;
    const double yb = req.ball_y + req.ball_vy * hull.hi - yc;
    const double closest = (ya <= 0.0 && yb >= 0.0) || (yb <= 0.0 && ya >= 0.0)
                               ? 0.0
                               : std::min(std::abs(ya), std::abs(yb));
    const double reach = LateralReachMax(d);
    if (closest > reach + kLateralSlack) {
      const std::string what = LateralReachWords(d);
      if (req.ball_vy == 0.0)
        return Fmt("the ball is %.1f cm to the side; the trunk top reaches %.1f cm (",
                   100.0 * closest, 100.0 * reach) +
               what + ")";
      return Fmt("the ball is %.1f-%.1f cm to the side while it is at a height a hit can have "
                 "(%.2f-%.2f s after release); the trunk top reaches %.1f cm (",
                 100.0 * std::min(std::abs(ya), std::abs(yb)),
                 100.0 * std::max(std::abs(ya), std::abs(yb)), hull.lo, hull.hi, 100.0 * reach) +
             what + ")";
    }
  }
  // The ball at the hit, over the remaining times (their hull: a superset).
  const Interval th = times.Hull();
  const double vx = req.ball_vx;
  const Interval vz{req.ball_vz - g * th.hi, req.ball_vz - g * th.lo};
  auto z_at = [&](double t) { return req.ball_z + req.ball_vz * t - 0.5 * g * t * t; };
  const double t_apex = req.ball_vz / g;
  const double z_top =
      (t_apex > th.lo && t_apex < th.hi) ? apex : std::max(z_at(th.lo), z_at(th.hi));
  const Interval zb{env.z_lo, std::min(env.z_hi, z_top)};
  const Interval xb =
      Meet({env.x_lo, env.x_hi}, {std::min(req.ball_x + vx * th.lo, req.ball_x + vx * th.hi),
                                  std::max(req.ball_x + vx * th.lo, req.ball_x + vx * th.hi)});

  // 3. The ball's velocity after the hit. With u = v⁻ − v_p the relative velocity,
  // n = (s, c), t = (c, −s) (s = sin θ_h, c = cos θ_h), the collision law (model/ball.h) is
  //   v⁺ = v⁻ − β u_n n − γ u_t t,   β = (1 + e) share,  γ = 1 − k_t,
  // share = 1 / (1 + m_b/m + (m_b/I) l²). In components, with u = (vx − p_x, vz − p_z):
  //   v⁺_x = vx − (vx − p_x) K_x − (vz − p_z) q,   K_x = γ + (β − γ) s²,
  //   v⁺_z = vz − (vx − p_x) q − (vz − p_z) K_z,   K_z = γ + (β − γ) c²,  q = (β − γ) s c.
  // Taking K_x, K_z, q as independent intervals (a relaxation), both are multilinear in
  // (p_x, p_z, vz, K, q), so their extremes over the box are at its 32 vertices.
  const double l2 = env.l_abs_max * env.l_abs_max;
  const Interval share{1.0 / (1.0 + b.recoil_mass_ratio + b.recoil_inertia_ratio * l2),
                       1.0 / (1.0 + b.recoil_mass_ratio)};
  const Interval beta = Mul({1.0 + b.restitution, 1.0 + b.restitution}, share);
  const double gamma = 1.0 - b.tangential_keep;
  // s² over θ_h: sin² grows with |θ| up to π/2 (|θ_h| ≤ 1.5 rad by the parameter ranges).
  const Interval pitch{env.pitch_lo, env.pitch_hi};
  const double abs_lo =
      (pitch.lo <= 0.0 && pitch.hi >= 0.0) ? 0.0 : std::min(std::abs(pitch.lo), std::abs(pitch.hi));
  const double abs_hi = std::max(std::abs(pitch.lo), std::abs(pitch.hi));
  const Interval s2{std::pow(std::sin(std::min(abs_lo, kPi / 2)), 2),
                    abs_hi >= kPi / 2 ? 1.0 : std::pow(std::sin(abs_hi), 2)};
  const Interval c2{1.0 - s2.hi, 1.0 - s2.lo};
  const Interval sc = CosSinRange(0.0, 0.5, {2.0 * pitch.lo, 2.0 * pitch.hi});  // ½ sin 2θ
  const Interval bg = Add(beta, {-gamma, -gamma});
  const Interval kx = Add({gamma, gamma}, Mul(bg, s2)), kz = Add({gamma, gamma}, Mul(bg, c2));
  const Interval q = Mul(bg, sc);
  Interval vxo{1e300, -1e300}, vzo{1e300, -1e300};
  for (double px : {env.vx_lo, env.vx_hi})
    for (double pz : {env.vz_lo, env.vz_hi})
      for (double v : {vz.lo, vz.hi})
        for (double qq : {q.lo, q.hi}) {
          for (double k : {kx.lo, kx.hi}) {
            const double o = vx - (vx - px) * k - (v - pz) * qq;
            vxo = {std::min(vxo.lo, o), std::max(vxo.hi, o)};
          }
          for (double k : {kz.lo, kz.hi}) {
            const double o = v - (vx - px) * qq - (v - pz) * k;
            vzo = {std::min(vzo.lo, o), std::max(vzo.hi, o)};
          }
        }

  // 4. Target height. After the hit the centre follows z_b + v⁺_z τ − ½ g τ² and must come
  // down through z_land = target_z + r with v⁺_z − g τ ≤ −v_desc (kDescend). For v⁺_z ≥ −v_desc
  // that τ ≥ (v⁺_z + v_desc)/g, past the apex, so z_land ≤ z_b + (v⁺_z² − v_desc²)/(2g);
  // otherwise z_land ≤ z_b. Both grow with v⁺_z and z_b.
  const double z_land = req.target_z + b.radius;
  const double vd = env.descend_speed;
  const double rise = vzo.hi > 0.0 ? std::max(0.0, vzo.hi * vzo.hi - vd * vd) / (2.0 * g) : 0.0;
  const double z_reach = zb.hi + rise;
  if (z_land > z_reach)
    return Fmt(
        "the target is too high: target_z = %.2f m is above the highest point the ball "
        "can come down through after a hit (~%.2f m: hit at most %.2f m high, at most "
        "%.2f m/s up)",
        req.target_z, z_reach - b.radius, zb.hi, std::max(vzo.hi, 0.0));

  // 5. Range. The landing time τ = (v⁺_z + √(v⁺_z² + 2 g (z_b − z_land)))/g (the later root)
  // grows with v⁺_z and z_b, so τ ≤ τ* at their maxima (and τ_e ≤ its bound); the landing
  // x = x_b + v⁺_x τ then lies in [x_b,lo + min(v⁺_x,lo τ*, 0), x_b,hi + max(v⁺_x,hi τ*, 0)].
  const double disc = vzo.hi * vzo.hi + 2.0 * g * (zb.hi - z_land);
  const double tau_max = std::min(env.tau_max, (vzo.hi + std::sqrt(std::max(disc, 0.0))) / g);
  const double land_lo = xb.lo + std::min(vxo.lo * tau_max, 0.0);
  const double land_hi = xb.hi + std::max(vxo.hi * tau_max, 0.0);
  if (req.target_x > land_hi)
    return Fmt(
        "the target is too far: target_x = %.2f m is beyond the farthest landing a hit "
        "can give this ball (~%.2f m: at most %.2f m/s forward for at most %.2f s)",
        req.target_x, land_hi, std::max(vxo.hi, 0.0), tau_max);
  if (req.target_x < land_lo)
    return Fmt(
        "the target is too far behind: target_x = %.2f m is short of the farthest "
        "backward landing a hit can give this ball (~%.2f m: at most %.2f m/s backward "
        "for at most %.2f s)",
        req.target_x, land_lo, std::max(-vxo.lo, 0.0), tau_max);
  return "";
}

double LateralReach(const JumpProblemData& d) {
  return d.trunk_half_width - d.params.lateral_margin;
}

double LateralReachCentre(const JumpProblemData& d) {
  return d.params.lateral_limits().enabled() ? d.lateral_start.y_feet : 0.0;
}

double LateralReachMax(const JumpProblemData& d) {
  const PlannerParams& p = d.params;
  if (!p.lateral_limits().enabled()) return LateralReach(d);
  // |y_T − y_feet| <= shift_max, |ẏ_T| <= speed_max, t_f <= flight_max, and the top's centre
  // off the CoM by the base offset and a hit roll's (r + h) sin φ_h.
  return LateralReach(d) + p.lateral_shift_max + p.lateral_speed_max * p.flight_max +
         std::abs(d.lateral_start.base_offset) +
         (d.ball.radius + d.ball.contact_height) * std::sin(p.max_hit_roll);
}

std::string LateralReachWords(const JumpProblemData& d) {
  const PlannerParams& p = d.params;
  if (!p.lateral_limits().enabled())
    return "trunk_width / 2 - planner.lateral_margin: the robot does not move sideways";
  return Fmt(
      "trunk_width / 2 - planner.lateral_margin = %.1f cm beyond where the trunk's sideways "
      "motion takes it: at most planner.lateral_shift_max = %.1f cm from the feet at take-off "
      "and planner.lateral_speed_max = %.2f m/s on, pushed with at most "
      "planner.lateral_force_ratio_max = %.2f of the normal force",
      100.0 * LateralReach(d), 100.0 * p.lateral_shift_max, p.lateral_speed_max,
      p.lateral_force_ratio_max);
}

std::string LateralReason(const JumpProblemData& d, const JumpRequest& req, const Plan& plan) {
  const double reach = LateralReach(d);
  const double off = plan.lateral.wanted - plan.lateral.hit_y;  // the ball from the top's centre
  if (std::abs(off) > reach + kLateralSlack)
    return Fmt("the ball is %.1f cm to the side of the trunk top's centre at the hit (%.3f s "
               "after release); the trunk top reaches %.1f cm (",
               100.0 * std::abs(off), plan.t_hit, 100.0 * reach) +
           LateralReachWords(d) + ")";
  if (std::abs(plan.hit_roll) > d.params.max_hit_roll) {
    char buf[400];
    std::snprintf(buf, sizeof buf,
                  "target_y = %.3f m is %.1f cm to the side of where a level hit lands the ball "
                  "(y = %.3f m): that needs a trunk roll of %.3f rad at the hit (%.3f m of "
                  "landing per rad), beyond planner.max_hit_roll = %.3f rad",
                  req.target_y, 100.0 * std::abs(plan.lateral_shift), plan.level_landing_y,
                  std::abs(plan.hit_roll), std::abs(plan.lateral_landing_gain),
                  d.params.max_hit_roll);
    return buf;
  }
  return "";
}

}  // namespace bbq
