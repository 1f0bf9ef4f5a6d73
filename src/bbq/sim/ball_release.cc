#include "bbq/sim/ball_release.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bbq/sim/randomize.h"

namespace bbq {
namespace {

// Quintic smoothstep on [0, 1] and its derivative (0 and 1 outside).
double Smooth(double x) {
  if (x <= 0.0) return 0.0;
  if (x >= 1.0) return 1.0;
  return x * x * x * (10.0 + x * (-15.0 + 6.0 * x));
}
double SmoothRate(double x) {
  if (x <= 0.0 || x >= 1.0) return 0.0;
  return 30.0 * x * x * (1.0 - x) * (1.0 - x);
}

class Draws {
 public:
  Draws(int seed, std::string prefix)
      : seed_(static_cast<uint64_t>(seed)), prefix_(std::move(prefix)) {}
  double Uniform(const std::string& name, double lo, double hi) const {
    return lo + (hi - lo) * EpisodeUniform(seed_, prefix_ + name);
  }
  // Standard normal (Box-Muller on the stream's draws 0 and 1).
  double Normal(const std::string& name) const {
    const double u1 = 1.0 - EpisodeUniform(seed_, prefix_ + name, 0);  // (0, 1]
    const double u2 = EpisodeUniform(seed_, prefix_ + name, 1);
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
  }

 private:
  uint64_t seed_;
  std::string prefix_;
};

void CheckWindow(const std::array<double, 2>& w, const char* key) {
  if (!(w[0] <= w[1]))
    throw std::invalid_argument(std::string("releases.") + key + ": [lo, hi] needs lo <= hi");
}

// Rounded up to the physics step grid (the Simulation lets the ball go at a step).
double OnStepGrid(double t, double dt) {
  return std::ceil(t / dt - 1e-9) * dt;
}

constexpr const char* kAxes[3] = {"x", "y", "z"};

ReleaseMotion Hand(const SimSetup& c, const BallRelease& cr) {
  const HandReleaseParams& p = c.releases.hand;
  CheckWindow(p.time_window, "hand.time_window");
  const Draws draw(c.sim.seed, "release.hand.");
  ReleaseMotion m;
  m.kind = ReleaseMotion::Kind::kHand;
  m.release.time =
      OnStepGrid(draw.Uniform("time", p.time_window[0], p.time_window[1]), c.sim.timestep);
  m.release.p_W = cr.p_W;
  for (int k = 0; k < 3; ++k) {
    const std::string a = kAxes[k];
    m.release.p_W[k] += draw.Uniform("offset_" + a, -p.offset_box[k], p.offset_box[k]);
    m.sway_phase[k] = draw.Uniform("sway_phase_" + a, 0.0, 2.0 * M_PI);
    m.random_velocity[k] = p.velocity_sigma * draw.Normal("velocity_" + a);
    m.approach[k] = p.approach_offset[k];
    m.sway_amplitude[k] = p.sway_amplitude;
  }
  m.sway_omega = 2.0 * M_PI * p.sway_hz;
  m.approach_duration = p.approach_duration;
  m.approach_t0 = m.release.time - p.hold_before - p.approach_duration;
  m.hand_velocity = m.HeldVelocity(m.release.time);
  m.release.v_W = cr.v_W + m.hand_velocity + m.random_velocity;
  m.told = m.release;
  return m;
}

// Flight time from the throw height z0 over the apex h down to z1 in vacuum.
double LobTime(double g, double z0, double h, double z1) {
  return std::sqrt(2.0 * (h - z0) / g) + std::sqrt(2.0 * (h - z1) / g);
}

ReleaseMotion Toss(const SimSetup& c, const BallRelease& cr) {
  const TossReleaseParams& p = c.releases.toss;
  for (const auto& [w, key] : {std::pair{p.speed, "toss.speed"},
                               {p.heading_deg, "toss.heading_deg"},
                               {p.apex_above, "toss.apex_above"},
                               {p.throw_z, "toss.throw_z"},
                               {p.arrival_window, "toss.arrival_window"}})
    CheckWindow(w, key);
  const Draws draw(c.sim.seed, "release.toss.");
  const double g = c.world.gravity;
  ReleaseMotion m;
  m.kind = ReleaseMotion::Kind::kToss;
  Eigen::Vector3d to = cr.p_W;
  to.y() += draw.Uniform("case_y", -p.case_y, p.case_y);
  const double h = to.z() + draw.Uniform("apex_above", p.apex_above[0], p.apex_above[1]);
  const double z0 = draw.Uniform("throw_z", p.throw_z[0], p.throw_z[1]);
  if (!(h > z0))
    throw std::invalid_argument("releases.toss: the apex must be above the throw point");
  m.apex_z = h;
  const double T = LobTime(g, z0, h, to.z());
  const double psi = draw.Uniform("heading", p.heading_deg[0], p.heading_deg[1]) * M_PI / 180.0;
  const double dist = T * draw.Uniform("speed", p.speed[0], p.speed[1]);
  const Eigen::Vector3d from(to.x() + dist * std::cos(psi), to.y() + dist * std::sin(psi), z0);
  // The throw velocity: vacuum's, then Newton on the flight model (drag) so that the ball is at
  // `to` after T (finite-difference Jacobian of the end point in the throw velocity).
  Eigen::Vector3d v0((to.x() - from.x()) / T, (to.y() - from.y()) / T,
                     std::sqrt(2.0 * g * (h - from.z())));
  const BallFlight flight = BallFlightOf(c);  // the toss is solved for the config's flight
  auto end = [&](const Eigen::Vector3d& v) {
    Eigen::Vector3d pp = from, vv = v;
    PropagateBall(flight, T, &pp, &vv, 1e-3);
    return pp;
  };
  for (int it = 0; it < 20; ++it) {
    const Eigen::Vector3d e = end(v0) - to;
    if (e.norm() < 1e-9) break;
    Eigen::Matrix3d J;
    for (int k = 0; k < 3; ++k) {
      Eigen::Vector3d dv = v0;
      dv[k] += 1e-6;
      J.col(k) = (end(dv) - end(v0)) / 1e-6;
    }
    v0 -= J.fullPivLu().solve(e);
  }
  const double t_arrival = draw.Uniform("arrival", p.arrival_window[0], p.arrival_window[1]);
  m.release.time = OnStepGrid(std::max(t_arrival - T, c.sim.timestep), c.sim.timestep);
  m.release.p_W = from;
  m.release.v_W = v0;
  m.visible_from = m.release.time;
  m.told.time = m.release.time + T;
  m.told.p_W = from;
  m.told.v_W = v0;
  PropagateBall(flight, T, &m.told.p_W, &m.told.v_W, 1e-3);
  if ((m.told.p_W - to).norm() > 1e-6 || m.told.v_W.z() >= 0.0)
    throw std::invalid_argument("releases.toss: no throw passes the case point on its way down");
  return m;
}

}  // namespace

Eigen::Vector3d ReleaseMotion::HeldPosition(double t) const {
  if (kind != Kind::kHand) return release.p_W;
  Eigen::Vector3d p =
      release.p_W + approach * (1.0 - Smooth((t - approach_t0) / approach_duration));
  for (int k = 0; k < 3; ++k)
    p[k] += sway_amplitude[k] * (std::sin(sway_omega * t + sway_phase[k]) -
                                 std::sin(sway_omega * release.time + sway_phase[k]));
  return p;
}

Eigen::Vector3d ReleaseMotion::HeldVelocity(double t) const {
  if (kind != Kind::kHand) return Eigen::Vector3d::Zero();
  Eigen::Vector3d v =
      -approach * SmoothRate((t - approach_t0) / approach_duration) / approach_duration;
  for (int k = 0; k < 3; ++k)
    v[k] += sway_amplitude[k] * sway_omega * std::cos(sway_omega * t + sway_phase[k]);
  return v;
}

ReleaseMotion MakeReleaseMotion(const SimSetup& setup, const BallRelease& case_release) {
  if (setup.ball.release == "hand") return Hand(setup, case_release);
  if (setup.ball.release == "toss") return Toss(setup, case_release);
  ReleaseMotion m;
  m.release = case_release;
  m.told = case_release;
  return m;
}

}  // namespace bbq
