// Synthetic ball detections for the estimator's tests: a true flight from model/ball_flight.h
// (PropagateBall), held before its release (a still releaser, a moving hand, or not seen at all:
// a toss), seen by one of the two sensor profiles of issue #11 with seeded noise.
//   mocap:  200 Hz, σ = 1 mm isotropic, 5 ms latency.
//   camera: 60 Hz, 30 ms latency; a camera at cam_W looking up, its axis tilted forward by
//           `pitch` (sim/sensor_params.h's convention, the trunk level): lateral σ = 2 mm · Z,
//           depth σ = 4 mm · Z² (Z: range along the axis); 5 % missed, 1 % outliers uniform
//           within 0.5 m of the true position (an outlier carries a good detection's cov_W).
#pragma once

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "bbq/estimate/ball_measurement.h"
#include "bbq/model/ball_flight.h"

namespace bbq::test {

// A tennis ball in air at 20 °C (C_d 0.55): k = 0.0203 1/m.
inline BallFlight TennisBall() {
  return BallFlight::FromAir(9.81, 1.204, 0.55, 0.0335, 0.057);
}

struct SensorProfile {
  double rate_hz = 200.0, latency = 0.005;
  bool camera = false;
  double sigma = 0.001;                         // m, mocap
  double lateral_1m = 0.002, depth_1m = 0.004;  // m at 1 m (camera)
  Eigen::Vector3d cam_W = Eigen::Vector3d(0.28, 0.0, 0.45);
  double pitch = 0.35;
  double miss = 0.0, outlier = 0.0, outlier_range = 0.5;
  double jitter = 0.0;  // s, extra delivery delay uniform in [0, jitter)
};

inline SensorProfile Mocap() {
  return SensorProfile{};
}
inline SensorProfile Camera() {
  SensorProfile s;
  s.rate_hz = 60.0;
  s.latency = 0.030;
  s.camera = true;
  s.miss = 0.05;
  s.outlier = 0.01;
  return s;
}

enum class Release { kReleaser, kHand, kToss };

struct Throw {
  Release kind = Release::kReleaser;
  BallFlight flight = TennisBall();
  double t_release = 0.3;  // s
  Eigen::Vector3d p0 = Eigen::Vector3d(0.3, 0.05, 1.8), v0 = Eigen::Vector3d::Zero();
  double t_first = 0.0;  // s, first frame (a toss: after its release)
  double t_end = 1.0;    // s, last frame
  // Hand: per axis, three sinusoids of velocity amplitude hand_v and ω in [3, 10] rad/s
  // (accelerations below 3 m/s²), ending at p0 with the hand's velocity v0 − dv at t_release:
  // the let-go adds dv (the sim's hand: N(0, 0.15²) per axis). brisk_a: a vertical motion on
  // top, acceleration brisk_a sin(brisk_w s + brisk_phase) (s = t − t_release).
  double hand_v = 0.1;  // m/s
  Eigen::Matrix<double, 3, 3> w, phase;
  Eigen::Vector3d dv = Eigen::Vector3d::Zero();            // m/s
  double brisk_a = 0.0, brisk_w = 1.0, brisk_phase = 0.0;  // m/s², rad/s, rad

  // The true position and velocity at t.
  void State(double t, Eigen::Vector3d* p, Eigen::Vector3d* v) const {
    if (t >= t_release || kind == Release::kToss) {
      *p = p0;
      *v = v0;
      PropagateBall(flight, t - t_release, p, v);
      return;
    }
    if (kind == Release::kReleaser) {
      *p = p0;
      v->setZero();
      return;
    }
    // Hand: p(t) = p0 + Σ (A/ω)(cos(ω τ' + φ) − cos φ) ..., A = hand_v, τ' = t − t_release,
    // velocity Σ −A sin(ω τ' + φ) (+ v0 − dv − its value at 0 so v(t_release) = v0 − dv);
    // the brisk part −(B/ω²)(sin(ω τ' + φ) − sin φ − ω τ' cos φ) (zero with its slope at 0).
    const double s = t - t_release;
    *p = p0 + (v0 - dv) * s;
    *v = v0 - dv;
    if (brisk_a != 0.0) {
      const double om = brisk_w, ph = brisk_phase, k = brisk_a / (om * om);
      p->z() -= k * (std::sin(om * s + ph) - std::sin(ph) - om * s * std::cos(ph));
      v->z() -= k * om * (std::cos(om * s + ph) - std::cos(ph));
    }
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j < 3; ++j) {
        const double om = w(a, j), ph = phase(a, j);
        (*p)(a) += hand_v / om * (std::cos(om * s + ph) - std::cos(ph)) + hand_v * std::sin(ph) * s;
        (*v)(a) += -hand_v * std::sin(om * s + ph) + hand_v * std::sin(ph);
      }
  }
};

struct Detection {
  BallMeasurement m;
  bool outlier = false;
};

// Random throw of `kind` from a seed: release time in [0.3, 0.5] s; a releaser still at
// (0.3, 0.05, 1.8) ± 0.1 m, let go at rest; a hand with release velocity σ 0.15 m/s per axis;
// a toss from 1.5 m in front, first seen 0.05 s after its launch.
inline Throw RandomThrow(Release kind, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  Throw th;
  th.kind = kind;
  th.t_release = 0.3 + 0.2 * u(rng);
  th.p0 = Eigen::Vector3d(0.3 + 0.2 * (u(rng) - 0.5), 0.2 * (u(rng) - 0.5), 1.7 + 0.2 * u(rng));
  if (kind == Release::kHand) {
    th.v0 = 0.15 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    for (int a = 0; a < 3; ++a)
      for (int j = 0; j < 3; ++j)
        th.w(a, j) = 3.0 + 7.0 * u(rng), th.phase(a, j) = 2 * M_PI * u(rng);
  }
  if (kind == Release::kToss) {
    th.p0 = Eigen::Vector3d(1.5 + 0.3 * u(rng), 0.2 * (u(rng) - 0.5), 1.0 + 0.3 * u(rng));
    th.v0 = Eigen::Vector3d(-1.8 - 0.4 * u(rng), 0.1 * n(rng), 3.0 + 0.5 * u(rng));
    th.t_first = th.t_release + 0.05;
  }
  if (kind == Release::kHand) th.dv = 0.15 * Eigen::Vector3d(n(rng), n(rng), n(rng));
  th.t_end = th.t_release + 0.7;
  return th;
}

// The camera's covariance of a detection at p_W (its frame: axis tilted forward by pitch).
inline Eigen::Matrix3d CameraCov(const SensorProfile& s, const Eigen::Vector3d& p_W) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(s.pitch, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d axis = R.col(2);  // optical axis: +z tilted towards +x
  const double Z = std::max(0.1, (p_W - s.cam_W).dot(axis));
  const double lat = s.lateral_1m * Z, dep = s.depth_1m * Z * Z;
  return R * Eigen::Vector3d(lat * lat, lat * lat, dep * dep).asDiagonal() * R.transpose();
}

// The detections of a throw, in arrival order.
inline std::vector<Detection> Detect(const Throw& th, const SensorProfile& s,
                                     std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Detection> out;
  const double dt = 1.0 / s.rate_hz;
  for (double t = th.t_first + dt * u(rng); t <= th.t_end; t += dt) {
    Eigen::Vector3d p, v;
    th.State(t, &p, &v);
    const Eigen::Matrix3d cov =
        s.camera ? CameraCov(s, p)
                 : Eigen::Matrix3d(Eigen::Matrix3d::Identity() * s.sigma * s.sigma);
    const double draw_miss = u(rng), draw_out = u(rng);
    Eigen::Vector3d e(n(rng), n(rng), n(rng));
    if (draw_miss < s.miss) continue;
    Detection d;
    d.m.t_capture = t;
    d.m.t_arrival = t + s.latency + s.jitter * u(rng);
    d.m.cov_W = cov;
    if (draw_out < s.outlier) {
      Eigen::Vector3d o;
      do o = Eigen::Vector3d(u(rng), u(rng), u(rng)) * 2.0 - Eigen::Vector3d::Ones();
      while (o.norm() > 1.0);
      d.m.p_W = p + s.outlier_range * o;
      d.outlier = true;
    } else {
      d.m.p_W = p + cov.llt().matrixL() * e;
    }
    out.push_back(d);
  }
  std::stable_sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) {
    return a.m.t_arrival < b.m.t_arrival;
  });
  return out;
}

}  // namespace bbq::test
