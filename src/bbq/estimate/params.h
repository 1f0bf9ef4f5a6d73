// Ball estimator parameters (estimate/ball_estimator.h; config section `estimator`). Pure
// struct, SI units; the ranges and units are in visit().
#pragma once

namespace bbq {

struct EstimatorParams {
  // Process noise of the free flight: white acceleration of spectral density accel_noise²
  // (m²/s³) on each axis, for what the drag model leaves out (C_d, spin, wind). 0: the model is
  // exact (the filter then trusts it fully).
  double accel_noise = 0.05;  // m/s^1.5 (√ of the PSD; 0.05: 5 cm/s of velocity drift in 1 s)
  // Outlier gate: a measurement whose innovation has a squared Mahalanobis distance above this
  // is rejected (χ² with 3 dof: 11.34 = 1 %, 16.27 = 0.1 % of good measurements lost).
  double gate_chi2 = 16.27;  // -
  // Latency compensation: measurements captured up to `history` before the newest one are
  // kept, so a late one (older capture time than the filter's) is inserted and the filter
  // re-run from there; an older one is dropped (dropped_late()).
  double history = 0.3;  // s
  // Release detection (see ball_estimator.h): the ball is held (a releaser: still; a hand:
  // moving, |acceleration| of a few m/s², a smooth path) and then free. Detections of the last
  // detect_window are fitted, for each candidate τ, under two hypotheses on the same samples
  // (from τ − pre_window on): both are the hand's path (a cubic) before τ; after τ, "held"
  // continues it smoothly (no velocity jump, an acceleration never below −held_accel_max
  // vertically) and "free" falls with the KNOWN flight acceleration g + drag after a velocity
  // jump (the let-go). The release is declared when the free fit passes its χ² test and beats
  // the held one by detect_glr (generalised likelihood ratio, χ² units) at detect_confirm
  // consecutive detections, with min_free_samples after τ.
  double detect_window = 0.4;     // s, measurements kept for the detection
  double pre_window = 0.3;        // s, held measurements before τ used by the fits
  int min_free_samples = 5;       // -, measurements after τ needed before a detection
  double held_accel_max = 3.0;    // m/s², largest vertical deceleration of a hand holding it
  double held_accel_sigma = 3.0;  // m/s², prior σ of the held ball's acceleration (per axis)
  // m/s³, prior σ of the held ball's jerk (per axis): the hand's path is a cubic over the fit
  // (a ±3 m/s² motion at 2 Hz has 38 m/s³).
  double held_jerk_sigma = 50.0;
  // The velocity jump at the let-go, prior σ per axis (a hand's release: ~0.15 m/s).
  double release_dv_sigma = 0.15;  // m/s
  // The held hypothesis' velocity at τ may leave the cubic's by this (per axis): what a cubic
  // over pre_window leaves out of a brisk hand's path (a held ball has no jump).
  double held_dv_sigma = 0.03;  // m/s
  // The GLR threshold: χ²(held) − χ²(free) of the same samples must reach it.
  double detect_glr = 25.0;  // -
  // The release test must pass at detect_confirm consecutive detections (a false alarm of the
  // noise rarely repeats; one more detection of delay).
  int detect_confirm = 1;           // -
  double fit_chi2_p = 0.999;        // -, the free fit must pass its χ² test at this level
  double release_time_step = 1e-3;  // s, resolution of the release time search
  // The filter's prior at τ: the held fit's position and velocity at τ (from the detections
  // before τ only, so none counts twice), its covariance inflated for an error of τ of this σ
  // (the ball falls ½ g δτ², its velocity g δτ) and the let-go's jump (release_dv_sigma).
  // 0: the weak prior of before (10 m, 10 m/s; only the detections after τ count).
  double release_time_sigma = 0.02;  // s
  // The crossing prediction is trusted when the σ of its position (the largest axis of its
  // horizontal block) is at most trust_sigma.
  double trust_sigma = 0.01;  // m
  // After this many consecutive gated measurements the free flight is taken as broken (the
  // ball was hit, caught or bounced): the filter stops and the detection starts again.
  // 0: never.
  int lose_after = 10;       // -
  double max_horizon = 5.0;  // s, PredictCrossing looks at most this far ahead

  template <class V>
  void visit(V& v) {
    v("accel_noise", accel_noise, 0.0, 100.0, "m/s^1.5");
    v("gate_chi2", gate_chi2, 1.0, 1000.0, "-");
    v("history", history, 0.0, 10.0, "s");
    v("detect_window", detect_window, 0.02, 10.0, "s");
    v("pre_window", pre_window, 0.0, 10.0, "s");
    v("min_free_samples", min_free_samples, 2, 1000, "-");
    v("held_accel_max", held_accel_max, 0.0, 9.0, "m/s^2");
    v("held_accel_sigma", held_accel_sigma, 0.01, 100.0, "m/s^2");
    v("held_jerk_sigma", held_jerk_sigma, 0.01, 10000.0, "m/s^3");
    v("release_dv_sigma", release_dv_sigma, 1e-4, 100.0, "m/s");
    v("held_dv_sigma", held_dv_sigma, 1e-4, 100.0, "m/s");
    v("detect_glr", detect_glr, 0.0, 1e6, "-");
    v("detect_confirm", detect_confirm, 1, 100, "-");
    v("fit_chi2_p", fit_chi2_p, 0.5, 0.999999, "-");
    v("release_time_step", release_time_step, 1e-5, 0.1, "s");
    v("release_time_sigma", release_time_sigma, 0.0, 1.0, "s");
    v("trust_sigma", trust_sigma, 1e-5, 10.0, "m");
    v("lose_after", lose_after, 0, 100000, "-");
    v("max_horizon", max_horizon, 0.01, 100.0, "s");
  }
};

}  // namespace bbq
