#include "bbq/model/landing.h"

#include <cmath>
#include <limits>

#include "bbq/model/jet.h"

namespace bbq {
namespace {

// Height of the ball centre above the trunk top's plane minus r (zero at the hit), and l.
double HitResidual(const BallModel& b, const BallRelease& rel, const double* x_t, double t_t,
                   double t, double* l) {
  double q[6], p[2], v[2];
  PlanarFlight(x_t, t - t_t, b.gravity, q);
  const double p0[2] = {rel.p_W.x(), rel.p_W.z()}, v0[2] = {rel.v_W.x(), rel.v_W.z()};
  BallisticState(p0, v0, b.gravity, t, p, v);
  const double dx = p[0] - q[0], dz = p[1] - q[1];
  const double c = std::cos(q[2]), s = std::sin(q[2]);
  if (l) *l = c * dx - s * dz;
  return s * dx + c * dz - (b.contact_height + b.radius);
}

}  // namespace

FlightLanding PredictLanding(const BallModel& ball, const BallRelease& release,
                             const double* x_takeoff, double t_takeoff, double t_hit_guess,
                             double max_flight, double z_land) {
  FlightLanding out;
  out.landing_x = std::numeric_limits<double>::quiet_NaN();
  auto f = [&](double t) { return HitResidual(ball, release, x_takeoff, t_takeoff, t, nullptr); };
  // Bracket: the ball starts above the plane (f > 0) and the first sign change is the hit.
  double lo = t_takeoff, f_lo = f(lo);
  if (!(f_lo > 0.0)) return out;
  constexpr int kScan = 64;
  double hi = lo, f_hi = f_lo;
  for (int i = 1; i <= kScan && f_hi > 0.0; ++i) {
    lo = hi, f_lo = f_hi;
    hi = t_takeoff + max_flight * i / kScan;
    f_hi = f(hi);
  }
  if (f_hi > 0.0) return out;
  // Newton from the guess (if in the bracket), bisection when a step leaves it.
  double t = (t_hit_guess > lo && t_hit_guess < hi) ? t_hit_guess : 0.5 * (lo + hi);
  for (int it = 0; it < 60 && hi - lo > 1e-13; ++it) {
    const double ft = f(t);
    (ft > 0.0 ? lo : hi) = t;
    constexpr double kStep = 1e-7;
    const double dft = (f(t + kStep) - f(t - kStep)) / (2.0 * kStep);
    double next = dft != 0.0 ? t - ft / dft : 0.5 * (lo + hi);
    if (!(next > lo && next < hi)) next = 0.5 * (lo + hi);
    const bool converged = std::abs(next - t) < 1e-14;
    t = next;
    if (converged) break;
  }
  double q[6], p[2], v[2];
  PlanarFlight(x_takeoff, t - t_takeoff, ball.gravity, q);
  const double p0[2] = {release.p_W.x(), release.p_W.z()};
  const double v0[2] = {release.v_W.x(), release.v_W.z()};
  BallisticState(p0, v0, ball.gravity, t, p, v);
  HitResidual(ball, release, x_takeoff, t_takeoff, t, &out.l_hit);
  double v_out[2];
  CollideBall(ball, q, out.l_hit, v, v_out, &out.approach);
  out.hit = true;
  out.t_hit = t;
  const double tau = LandingTime(p[1], v_out[1], z_land, ball.gravity);
  if (std::isfinite(tau)) out.landing_x = p[0] + v_out[0] * tau;
  return out;
}

LandingGradient LandingGradientOf(const BallModel& ball, const BallRelease& release,
                                  const double* x_takeoff, double t_takeoff, double t_hit_guess,
                                  double max_flight, double z_land) {
  LandingGradient out;
  const FlightLanding hit =
      PredictLanding(ball, release, x_takeoff, t_takeoff, t_hit_guess, max_flight, z_land);
  if (!hit.hit) {
    out.failure = "no hit";
    return out;
  }
  if (!std::isfinite(hit.landing_x)) {
    out.failure = "no landing";
    return out;
  }
  // Inputs 0-5: the take-off state; 6: the hit time.
  using J = Jet<7, false>;
  J x[6], q[6], p[2], v[2], v_out[2], l, approach;
  for (int i = 0; i < 6; ++i) x[i] = J::Variable(x_takeoff[i], i);
  const J t = J::Variable(hit.t_hit, 6);
  PlanarFlight(x, t - t_takeoff, ball.gravity, q);
  const double p0[2] = {release.p_W.x(), release.p_W.z()};
  const double v0[2] = {release.v_W.x(), release.v_W.z()};
  BallisticState(p0, v0, ball.gravity, t, p, v);
  const J dx = p[0] - q[0], dz = p[1] - q[1];
  const J c = cos(q[2]), s = sin(q[2]);
  l = c * dx - s * dz;
  const J f = s * dx + c * dz - (ball.contact_height + ball.radius);
  CollideBall(ball, q, l, v, v_out, &approach);
  const J disc = v_out[1] * v_out[1] + 2.0 * ball.gravity * (p[1] - z_land);
  if (!(disc.v > 0.0)) {
    out.failure = "no landing";
    return out;
  }
  const J tau = (v_out[1] + sqrt(disc)) / ball.gravity;  // model/ball.h LandingTime
  const J land = p[0] + v_out[0] * tau;
  const double f_t = f.g[6];
  if (!(std::abs(f_t) > 1e-12)) {
    out.failure = "grazing hit";
    return out;
  }
  for (int i = 0; i < 6; ++i) out.gradient[i] = land.g[i] - land.g[6] * f.g[i] / f_t;
  return out;
}

}  // namespace bbq
