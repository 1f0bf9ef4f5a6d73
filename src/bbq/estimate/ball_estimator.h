// The ball estimator: from the sensor's detections (BallMeasurement, in arrival order) to the
// ball's free flight (position, velocity and their covariance), its release time and its
// predicted crossing of a height. Pure (Eigen and model/ball_flight.h only): it runs on
// hardware as in the simulation. Frames: W. Times: the measurements' clock (s).
//
// Two phases.
//  1. Release detection (released() false). The ball is held (by a releaser: still; by a hand:
//     moving, accelerations of a few m/s², never free fall) and then let go at an unknown τ.
//     The detections of the last detect_window from τ − pre_window on are fitted, for each
//     candidate τ, by one model (weighted least squares with each detection's cov_W; s = t − τ)
//       t < τ:  p(t) = p_τ + v_τ s + ½ a_h s² + ⅙ j s³     (the hand's path: a cubic)
//       t ≥ τ:  p(t) = p_τ + (v_τ + Δv) s + ½ a_τ s²
//     under two hypotheses, a_h ~ N(0, σ_h²) and j ~ N(0, σ_j²) in both:
//       free:  a_τ = g + a_d(v) pinned (the KNOWN flight: nothing to estimate but the state),
//              Δv ~ N(0, release_dv_sigma²)                     (the let-go's velocity jump)
//       held:  a_τ ~ N(0, σ_h²) with a_τ,z >= −held_accel_max    (a hand never falls)
//              Δv ~ N(0, held_dv_sigma²)                         (no jump: the cubic's error)
//     τ is the free fit's best (coarse scan at the sample times, then a release_time_step grid;
//     outliers removed from the free fit, the largest residual, at most two; the held fit
//     leaves out the same). The statistic is the generalised likelihood ratio Λ = χ²(held) −
//     χ²(free) (each χ² with its priors' terms; the bound makes a ball falling at g − a_max beyond
//     any hand path grow Λ ∝ (g − a_max)² Σ s⁴ / σ_z²). The release is declared when
//     min_free_samples follow τ, the free fit passes its χ² test (3 n − 6 dof at fit_chi2_p)
//     and Λ >= detect_glr (detect_confirm detections in a row). A ball first seen already
//     flying (a toss) has no held part: τ is then its first detection.
//     Filter prior (release_time_sigma > 0 and >= 3 detections before τ): the free
//     hypothesis' fit of the detections BEFORE τ only (the hand's p_τ, v_τ and their
//     covariance), v's covariance + σ_Δv² I (the jump) and both inflated for an error δτ of σ_τ
//     (vertically (g + σ_h) δτ on v, ½ (g + σ_h) δτ² on p; σ_h δτ horizontally on v); the
//     detections after τ then enter the filter only, so none counts twice. Else (a toss) the
//     weak prior (10 m, 10 m/s) at the window fit's state.
//  2. Free flight (has_estimate() true): an EKF on x = (p, v) ∈ R⁶ with
//       ṗ = v,  v̇ = g + a_d(v) + w,  w white, PSD accel_noise² per axis
//     (model/ball_flight.h). Its prior at τ is that of phase 1; then every detection after τ is
//     applied at its capture time. The mean is
//     propagated by PropagateBall, the covariance by the transition Φ = ∂x(t+dt)/∂x(t) (the
//     variational equation integrated along the RK4 steps) and Q = ∫ Φ G q Gᵀ Φᵀ. A detection whose
//     innovation's Mahalanobis² exceeds gate_chi2 is rejected (rejected()); lose_after
//     consecutive rejections stop the filter and restart the detection (the ball was hit).
//
// Latency: measurements are applied at t_capture. One that arrives with a capture time older
// than the filter's latest is inserted in the history of the last `history` seconds and the
// filter re-run from there; older than that, it is dropped (dropped_late()).
#pragma once

#include <Eigen/Core>
#include <deque>
#include <limits>
#include <vector>

#include "bbq/estimate/ball_measurement.h"
#include "bbq/estimate/params.h"
#include "bbq/model/ball_flight.h"

namespace bbq {

using BallState6 = Eigen::Matrix<double, 6, 1>;  // (p, v): m, m/s
using BallCov6 = Eigen::Matrix<double, 6, 6>;    // its covariance

struct BallEstimate {
  double t = 0.0;                               // s
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, W
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s, W
  BallCov6 P = BallCov6::Identity();            // covariance of (p, v)
};

struct BallCrossing {
  bool valid = false;  // false: no estimate, or no downward crossing within max_horizon
  double t = 0.0;      // s, the crossing time
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, there (p.z() = the height asked)
  Eigen::Vector3d v = Eigen::Vector3d::Zero();  // m/s
  BallCov6 P = BallCov6::Identity();  // of (p, v) at the crossing (propagated, not conditioned)
  double sigma_t = 0.0;               // s, σ of the crossing time (first order)
  // m, σ of the crossing point in the plane z = height: the largest axis of the horizontal
  // position's covariance once the timing error is accounted for (the ball moves v σ_t):
  // C = [I₂ −v_xy/v_z 0] P_p [..]ᵀ (the point where the ball actually crosses the height).
  double sigma_xy = 0.0;
};

// The transition of the free flight over dt: x(t + dt) = f(x(t)), Φ = ∂f/∂x (6×6), integrated
// with the same RK4 steps as PropagateBall (so the mean equals PropagateBall's). If Q is not
// null it receives the process noise covariance ∫ Φ(dt,s) G q Gᵀ Φ(dt,s)ᵀ ds, G = [0; I],
// q = accel_noise² (integrated along the steps, trapezoidal per step).
void PropagateBallCov(const BallFlight& f, double dt, BallState6* x, BallCov6* Phi,
                      double accel_noise = 0.0, BallCov6* Q = nullptr, double max_step = 2e-3);

class BallEstimator {
 public:
  BallEstimator(const EstimatorParams& params, const BallFlight& flight);

  // A detection, in arrival order; applied at m.t_capture.
  void Add(const BallMeasurement& m);

  bool released() const { return released_; }            // a release was detected (ever)
  double release_time() const { return release_time_; }  // s, estimated τ (0 before)
  bool has_estimate() const { return filtering_; }       // the filter runs on the free flight
  // The release test's statistic at the latest detection while held: χ²(held) − χ²(free) of
  // the window at the best τ (−inf when no τ had enough samples or the free fit failed its χ²
  // test). The release needs detect_glr.
  double last_glr() const { return last_glr_; }

  // The free flight's state at t (any t, forward or back, from the filter's latest state;
  // drag model), covariance propagated with the process noise forward. Without an estimate:
  // p = the newest detection (0 if none), v = 0, P = 1e6 I.
  BallEstimate Predict(double t) const;
  // `from` (an estimate of this filter, e.g. a Predict) propagated on to t: the same flight
  // and process noise as Predict, from from.t instead of the filter's latest state (equal but
  // for the integration's steps while no detection came in between). For a caller that
  // follows the estimate tick by tick: one tick's propagation, not all since the detection.
  BallEstimate PredictFrom(const BallEstimate& from, double t) const;
  // The next downward crossing of height z (m) after the filter's latest time (within
  // max_horizon), with the covariance there.
  BallCrossing PredictCrossing(double z) const;
  // PredictCrossing(z) is valid and its sigma_xy <= trust_sigma.
  bool Trusted(double z) const;

  int accepted() const;  // detections applied by the filter
  int rejected() const;  // detections gated out by the filter (after the release)
  int dropped_late() const { return dropped_late_; }  // older than `history`: not used
  double latest_time() const;  // s, the capture time of the filter's latest state
  const EstimatorParams& params() const { return params_; }
  const BallFlight& flight() const { return flight_; }

 private:
  struct Node {  // one detection in the filter's history, with the state after it
    BallMeasurement m;
    BallState6 x = BallState6::Zero();
    BallCov6 P = BallCov6::Identity();
    bool accepted = false;
    bool forced_reject = false;  // an outlier of the release detection's fit
  };

  void AddHeld(const BallMeasurement& m);
  bool TryDetect();
  void AddFiltered(const BallMeasurement& m);
  // Applies m to the state (t, x, P) in place (propagate, gate, update); returns accepted.
  bool Step(const BallMeasurement& m, bool forced_reject, double* t, BallState6* x,
            BallCov6* P) const;
  void Refilter(size_t from);
  void StopFilter();

  EstimatorParams params_;
  BallFlight flight_;
  bool released_ = false, filtering_ = false, any_ = false;
  double release_time_ = 0.0;
  double newest_t_ = 0.0;                               // s, newest capture time seen
  Eigen::Vector3d newest_p_ = Eigen::Vector3d::Zero();  // m, its position
  std::vector<BallMeasurement> held_;                   // detection window, sorted by t_capture
  std::vector<Eigen::Matrix3d> held_W_;                 // their cov_W⁻¹
  double anchor_t_ = 0.0;  // the filter's state before history_.front()
  BallState6 anchor_x_ = BallState6::Zero();
  BallCov6 anchor_P_ = BallCov6::Identity();
  std::deque<Node> history_;                 // sorted by t_capture
  int accepted_old_ = 0, rejected_old_ = 0;  // of the nodes already evicted from history_
  int dropped_late_ = 0;
  int consecutive_rejects_ = 0;
  int detect_streak_ = 0;
  double last_glr_ = -std::numeric_limits<double>::infinity();  // consecutive detections that
                                                                // passed the release test
};

}  // namespace bbq
