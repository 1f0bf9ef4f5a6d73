#include "bbq/estimate/ball_estimator.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace bbq {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr int kTheta = 15;  // window fit: p, v, Δv, a_h, a_f (3 each)
using Theta = Eigen::Matrix<double, kTheta, 1>;
using ThetaCov = Eigen::Matrix<double, kTheta, kTheta>;

// Inverse of the standard normal CDF (Acklam's rational approximation, |error| < 1.2e-9).
double NormalQuantile(double p) {
  static const double a[] = {-3.969683028665376e+01, 2.209460984245205e+02,  -2.759285104469687e+02,
                             1.383577518672690e+02,  -3.066479806614716e+01, 2.506628277459239e+00};
  static const double b[] = {-5.447609879822406e+01, 1.615858368580409e+02, -1.556989798598866e+02,
                             6.680131188771972e+01, -1.328068155288572e+01};
  static const double c[] = {-7.784894002430293e-03, -3.223964580411365e-01, -2.400758277161838e+00,
                             -2.549732539343734e+00, 4.374664141464968e+00,  2.938163982698783e+00};
  static const double d[] = {7.784695709041462e-03, 3.224671290700398e-01, 2.445134137142996e+00,
                             3.754408661907416e+00};
  const double lo = 0.02425;
  if (p < lo) {
    const double q = std::sqrt(-2.0 * std::log(p));
    return (((((c[0] * q + c[1]) * q + c[2]) * q + c[3]) * q + c[4]) * q + c[5]) /
           ((((d[0] * q + d[1]) * q + d[2]) * q + d[3]) * q + 1.0);
  }
  if (p > 1.0 - lo) return -NormalQuantile(1.0 - p);
  const double q = p - 0.5, r = q * q;
  return (((((a[0] * r + a[1]) * r + a[2]) * r + a[3]) * r + a[4]) * r + a[5]) * q /
         (((((b[0] * r + b[1]) * r + b[2]) * r + b[3]) * r + b[4]) * r + 1.0);
}

// The p-quantile of χ² with `dof` degrees of freedom (Wilson–Hilferty; within 1 % from 3 dof).
double Chi2Quantile(double p, double dof) {
  if (dof <= 0.0) return 0.0;
  const double h = 2.0 / (9.0 * dof);
  const double x = 1.0 - h + NormalQuantile(p) * std::sqrt(h);
  return dof * x * x * x;
}

// One (p, v) RK4 step of length h with the variational equation Φ̇ = A Φ, A = [0 I; 0 J(v)]:
// the RK4 of the augmented system, which is the exact derivative of the RK4 map.
void Rk4Step(const BallFlight& f, double h, BallState6* x, BallCov6* Phi) {
  const Vector3d p0 = x->head<3>(), v0 = x->tail<3>();
  auto dphi = [&](const Vector3d& v, const BallCov6& M) {
    BallCov6 D;  // A M
    D.topRows<3>() = M.bottomRows<3>();
    D.bottomRows<3>() = BallDragJacobian(f, v) * M.bottomRows<3>();
    return D;
  };
  const BallCov6& M1 = *Phi;
  const Vector3d a1 = BallAcceleration(f, v0);
  const BallCov6 D1 = dphi(v0, M1);
  const Vector3d v2 = v0 + 0.5 * h * a1, a2 = BallAcceleration(f, v2);
  const BallCov6 D2 = dphi(v2, M1 + 0.5 * h * D1);
  const Vector3d v3 = v0 + 0.5 * h * a2, a3 = BallAcceleration(f, v3);
  const BallCov6 D3 = dphi(v3, M1 + 0.5 * h * D2);
  const Vector3d v4 = v0 + h * a3, a4 = BallAcceleration(f, v4);
  const BallCov6 D4 = dphi(v4, M1 + h * D3);
  x->head<3>() = p0 + h / 6.0 * (v0 + 2.0 * v2 + 2.0 * v3 + v4);
  x->tail<3>() = v0 + h / 6.0 * (a1 + 2.0 * a2 + 2.0 * a3 + a4);
  *Phi = M1 + h / 6.0 * (D1 + 2.0 * D2 + 2.0 * D3 + D4);
}

// The white-acceleration noise over one step h (either sign) in vacuum, q per axis:
// [|h|³/3, h|h|/2; h|h|/2, |h|] q (exact for ṗ = v, v̇ = w; drag within one step is left out).
BallCov6 StepNoise(double q, double h) {
  const double a = std::abs(h);
  BallCov6 Q = BallCov6::Zero();
  Q.topLeftCorner<3, 3>().diagonal().setConstant(q * a * a * a / 3.0);
  Q.topRightCorner<3, 3>().diagonal().setConstant(q * h * a / 2.0);
  Q.bottomLeftCorner<3, 3>().diagonal().setConstant(q * h * a / 2.0);
  Q.bottomRightCorner<3, 3>().diagonal().setConstant(q * a);
  return Q;
}

BallCov6 Symmetric(const BallCov6& P) {
  return 0.5 * (P + P.transpose());
}

// The held-then-free fit of the detection window at one τ (ball_estimator.h, phase 1).
struct WindowFit {
  bool ok = false;
  double chi2 = 0.0;
  int dof = 0, n_pre = 0, n_post = 0;
  Theta theta = Theta::Zero();
  ThetaCov cov = ThetaCov::Zero();
  std::vector<int> removed;  // indices of the samples dropped as outliers
};

struct FitInput {
  const std::vector<BallMeasurement>* samples;  // sorted by t_capture
  const std::vector<Matrix3d>* weights;         // their cov_W⁻¹
  Vector3d origin;                              // subtracted from every p_W (conditioning)
  double pre_window, sigma_h, sigma_dv, gate;
  int max_removed;
};

// Rows of the model for a sample at s = t − τ: p + v s (+ Δv s + ½ a_f s², s >= 0) or
// (+ ½ a_h s², s < 0), as the scalar weights of the five 3-blocks of θ.
Eigen::Matrix<double, 5, 1> Row(double s) {
  Eigen::Matrix<double, 5, 1> a;
  if (s < 0.0)
    a << 1.0, s, 0.0, 0.5 * s * s, 0.0;
  else
    a << 1.0, s, s, 0.0, 0.5 * s * s;
  return a;
}

// The fit at τ of the samples captured from t_start on (and before τ if !post_allowed).
WindowFit FitAt(const FitInput& in, double tau, double t_start, bool post_allowed = true) {
  const std::vector<BallMeasurement>& z = *in.samples;
  const std::vector<Matrix3d>& W = *in.weights;
  WindowFit fit;
  std::vector<char> skip(z.size(), 0);
  for (size_t i = 0; i < z.size(); ++i)
    if (z[i].t_capture < t_start || (!post_allowed && z[i].t_capture >= tau)) skip[i] = 1;
  for (int pass = 0;; ++pass) {
    ThetaCov N = ThetaCov::Zero();
    Theta b = Theta::Zero();
    double zz = 0.0;
    fit.n_pre = fit.n_post = 0;
    for (size_t i = 0; i < z.size(); ++i) {
      if (skip[i]) continue;
      const double s = z[i].t_capture - tau;
      (s < 0.0 ? fit.n_pre : fit.n_post)++;
      const auto a = Row(s);
      const Vector3d y = z[i].p_W - in.origin, Wy = W[i] * y;
      zz += y.dot(Wy);
      for (int j = 0; j < 5; ++j) {
        if (a(j) == 0.0) continue;
        b.segment<3>(3 * j) += a(j) * Wy;
        for (int k = 0; k < 5; ++k)
          if (a(k) != 0.0) N.block<3, 3>(3 * j, 3 * k) += a(j) * a(k) * W[i];
      }
    }
    // Priors: Δv ~ N(0, σ_Δv²), a_h ~ N(0, σ_h²); a weak one (1 km, 1 km/s) on p, v and a_f
    // keeps N regular when a block has no data (its estimate is then meaningless: unused).
    N.block<3, 3>(6, 6).diagonal().array() += 1.0 / (in.sigma_dv * in.sigma_dv);
    N.block<3, 3>(9, 9).diagonal().array() += 1.0 / (in.sigma_h * in.sigma_h);
    for (int j : {0, 1, 4}) N.block<3, 3>(3 * j, 3 * j).diagonal().array() += 1e-6;
    const Eigen::LDLT<ThetaCov> ldlt(N);
    fit.theta = ldlt.solve(b);
    fit.cov = ldlt.solve(ThetaCov::Identity());
    fit.chi2 = std::max(0.0, zz - b.dot(fit.theta));
    fit.dof = 3 * (fit.n_pre + fit.n_post) - 9;  // 15 parameters, 6 prior rows
    fit.ok = true;
    if (pass >= in.max_removed) break;
    // The largest standardised residual: an outlier if above the gate.
    int worst = -1;
    double worst_d2 = in.gate;
    for (size_t i = 0; i < z.size(); ++i) {
      if (skip[i]) continue;
      const auto a = Row(z[i].t_capture - tau);
      Vector3d r = z[i].p_W - in.origin;
      for (int j = 0; j < 5; ++j) r -= a(j) * fit.theta.segment<3>(3 * j);
      const double d2 = r.dot(W[i] * r);
      if (d2 > worst_d2) worst_d2 = d2, worst = static_cast<int>(i);
    }
    if (worst < 0) break;
    skip[worst] = 1;
    fit.removed.push_back(worst);
  }
  return fit;
}

}  // namespace

void PropagateBallCov(const BallFlight& f, double dt, BallState6* x, BallCov6* Phi,
                      double accel_noise, BallCov6* Q, double max_step) {
  Phi->setIdentity();
  if (Q) Q->setZero();
  if (dt == 0.0) return;
  const int n = std::max(1, static_cast<int>(std::ceil(std::abs(dt) / max_step)));
  const double h = dt / n, q = accel_noise * accel_noise;
  const BallCov6 Qs = StepNoise(q, h);
  for (int i = 0; i < n; ++i) {
    BallCov6 step = BallCov6::Identity();
    Rk4Step(f, h, x, &step);
    *Phi = step * *Phi;
    if (Q) *Q = Symmetric(step * *Q * step.transpose() + Qs);
  }
}

BallEstimator::BallEstimator(const EstimatorParams& params, const BallFlight& flight)
    : params_(params), flight_(flight) {}

void BallEstimator::Add(const BallMeasurement& m) {
  if (!any_ || m.t_capture >= newest_t_) {
    newest_t_ = m.t_capture;
    newest_p_ = m.p_W;
  }
  any_ = true;
  if (filtering_)
    AddFiltered(m);
  else
    AddHeld(m);
}

double BallEstimator::latest_time() const {
  if (!filtering_) return newest_t_;
  return history_.empty() ? anchor_t_ : history_.back().m.t_capture;
}

int BallEstimator::accepted() const {
  int n = accepted_old_;
  for (const Node& node : history_) n += node.accepted ? 1 : 0;
  return n;
}

int BallEstimator::rejected() const {
  int n = rejected_old_;
  for (const Node& node : history_) n += node.accepted ? 0 : 1;
  return n;
}

// ---- Phase 1: release detection ----

void BallEstimator::AddHeld(const BallMeasurement& m) {
  auto at = std::upper_bound(held_.begin(), held_.end(), m.t_capture,
                             [](double t, const BallMeasurement& a) { return t < a.t_capture; });
  held_W_.insert(held_W_.begin() + (at - held_.begin()), m.cov_W.inverse());
  held_.insert(at, m);
  const double t_new = held_.back().t_capture;
  size_t drop = 0;
  while (drop < held_.size() && held_[drop].t_capture < t_new - params_.detect_window) ++drop;
  held_.erase(held_.begin(), held_.begin() + drop);
  held_W_.erase(held_W_.begin(), held_W_.begin() + drop);
  TryDetect();
}

bool BallEstimator::TryDetect() {
  const int n = static_cast<int>(held_.size());
  const int min_free = params_.min_free_samples;
  // detect_streak_ counts consecutive passes; every failed return below resets it.
  const int streak = detect_streak_;
  detect_streak_ = 0;
  if (n < min_free) return false;
  FitInput in{&held_,
              &held_W_,
              held_.front().p_W,
              params_.pre_window,
              params_.held_accel_sigma,
              params_.release_dv_sigma,
              params_.gate_chi2,
              0};
  // Coarse scan: τ at the sample times (at most ~25 of them), the smallest χ² per dof.
  const int last = n - min_free;  // the last τ index with min_free samples from it
  const int stride = std::max(1, (last + 1 + 24) / 25);
  int best = -1;
  double best_score = 0.0;
  for (int k = 0; k <= last; k += stride) {
    const double t = held_[k].t_capture;
    const WindowFit fit = FitAt(in, t, t - params_.pre_window);
    if (fit.dof <= 0) continue;
    const double score = fit.chi2 - Chi2Quantile(0.5, fit.dof);  // excess over its median
    if (best < 0 || score < best_score) best = k, best_score = score;
  }
  if (best < 0) return false;
  // The decision at that τ, outliers removed.
  in.max_removed = 2;
  auto passes = [&](const WindowFit& fit, double tau) {
    if (fit.n_post < min_free || fit.dof <= 0) return false;
    if (fit.chi2 > Chi2Quantile(params_.fit_chi2_p, fit.dof)) return false;
    const Vector3d a_f = fit.theta.segment<3>(12);
    const Matrix3d C = fit.cov.block<3, 3>(12, 12);
    const Vector3d g(0.0, 0.0, -flight_.gravity);
    const double s_mid = 0.5 * (held_.back().t_capture - tau);
    const Vector3d v_mid = fit.theta.segment<3>(3) + fit.theta.segment<3>(6) + g * s_mid;
    const Vector3d e = a_f - BallAcceleration(flight_, v_mid);
    if (e.dot(C.ldlt().solve(e)) > params_.gate_chi2) return false;
    return -params_.held_accel_max - a_f.z() >= params_.detect_sigma * std::sqrt(C(2, 2));
  };
  const double tau_c = held_[best].t_capture;
  if (!passes(FitAt(in, tau_c, tau_c - params_.pre_window), tau_c)) return false;
  // Refine τ on the grid release_time_step within a coarse step either side, never before the
  // first sample (a ball first seen flying: τ is its first detection). Every τ of the search
  // fits the same samples (from lo − pre_window), so their χ² compare.
  const double lo = held_[std::max(0, best - stride)].t_capture;
  const double hi = held_[std::min(n - 1, best + stride)].t_capture;
  const double t_start = lo - params_.pre_window;
  double tau = tau_c, tau_chi2 = FitAt(in, tau_c, t_start).chi2;
  for (double t = lo; t <= hi + 1e-12; t += params_.release_time_step) {
    const WindowFit fit = FitAt(in, t, t_start);
    if (fit.n_post >= min_free && fit.chi2 < tau_chi2) tau = t, tau_chi2 = fit.chi2;
  }
  const WindowFit fit = FitAt(in, tau, tau - params_.pre_window);
  if (!passes(fit, tau)) return false;
  detect_streak_ = streak + 1;
  if (detect_streak_ < params_.detect_confirm) return false;
  detect_streak_ = 0;

  // The filter's prior at τ: the window fit's state at τ with a weak covariance (10 m,
  // 10 m/s), so that no detection counts twice and an error of τ cannot bias it: the held
  // part's information is not used (its model, a quadratic, is only approximate for a hand,
  // and a late τ would put free samples into it).
  anchor_x_ << fit.theta.segment<3>(0) + in.origin,
      fit.theta.segment<3>(3) + fit.theta.segment<3>(6);
  anchor_P_ = BallCov6::Identity() * 100.0;
  anchor_t_ = tau;
  released_ = true;
  release_time_ = tau;
  filtering_ = true;
  consecutive_rejects_ = 0;
  history_.clear();
  for (int i = 0; i < n; ++i) {
    if (held_[i].t_capture < tau) continue;
    Node node;
    node.m = held_[i];
    node.forced_reject = std::find(fit.removed.begin(), fit.removed.end(), i) != fit.removed.end();
    history_.push_back(node);
  }
  held_.clear();
  held_W_.clear();
  Refilter(0);
  return true;
}

// ---- Phase 2: the filter ----

bool BallEstimator::Step(const BallMeasurement& m, bool forced_reject, double* t, BallState6* x,
                         BallCov6* P) const {
  BallCov6 Phi, Q;
  PropagateBallCov(flight_, m.t_capture - *t, x, &Phi, params_.accel_noise, &Q);
  *P = Symmetric(Phi * *P * Phi.transpose() + Q);
  *t = m.t_capture;
  if (forced_reject) return false;
  const Vector3d y = m.p_W - x->head<3>();
  const Matrix3d S = P->topLeftCorner<3, 3>() + m.cov_W;
  const Eigen::LDLT<Matrix3d> ldlt(S);
  if (y.dot(ldlt.solve(y)) > params_.gate_chi2) return false;
  const Eigen::Matrix<double, 6, 3> K = ldlt.solve(P->leftCols<3>().transpose()).transpose();
  *x += K * y;
  BallCov6 IKH = BallCov6::Identity();
  IKH.leftCols<3>() -= K;
  *P = Symmetric(IKH * *P * IKH.transpose() + K * m.cov_W * K.transpose());  // Joseph form
  return true;
}

void BallEstimator::Refilter(size_t from) {
  double t = from == 0 ? anchor_t_ : history_[from - 1].m.t_capture;
  BallState6 x = from == 0 ? anchor_x_ : history_[from - 1].x;
  BallCov6 P = from == 0 ? anchor_P_ : history_[from - 1].P;
  for (size_t i = from; i < history_.size(); ++i) {
    Node& node = history_[i];
    node.accepted = Step(node.m, node.forced_reject, &t, &x, &P);
    node.x = x;
    node.P = P;
  }
  // Keep `history` seconds: older nodes fold into the anchor.
  while (history_.size() > 1 &&
         history_.front().m.t_capture < history_.back().m.t_capture - params_.history) {
    const Node& old = history_.front();
    anchor_t_ = old.m.t_capture;
    anchor_x_ = old.x;
    anchor_P_ = old.P;
    (old.accepted ? accepted_old_ : rejected_old_)++;
    history_.pop_front();
  }
  consecutive_rejects_ = 0;
  for (auto it = history_.rbegin(); it != history_.rend() && !it->accepted; ++it)
    ++consecutive_rejects_;
  if (params_.lose_after > 0 && consecutive_rejects_ >= params_.lose_after) StopFilter();
}

void BallEstimator::StopFilter() {
  // The flight model no longer explains the detections: the newest rejected ones start the
  // next detection (the ball's new motion).
  filtering_ = false;
  held_.clear();
  held_W_.clear();
  for (auto it = history_.rbegin(); it != history_.rend() && !it->accepted; ++it) {
    held_.insert(held_.begin(), it->m);
    held_W_.insert(held_W_.begin(), it->m.cov_W.inverse());
  }
  for (const Node& node : history_) (node.accepted ? accepted_old_ : rejected_old_)++;
  history_.clear();
  consecutive_rejects_ = 0;
}

void BallEstimator::AddFiltered(const BallMeasurement& m) {
  if (m.t_capture < release_time_) return;  // a late one of the held ball: not flight
  if (m.t_capture < anchor_t_) {            // before the oldest state kept: cannot be applied
    ++dropped_late_;
    return;
  }
  auto at = std::upper_bound(history_.begin(), history_.end(), m.t_capture,
                             [](double t, const Node& a) { return t < a.m.t_capture; });
  const size_t i = static_cast<size_t>(at - history_.begin());
  Node node;
  node.m = m;
  history_.insert(at, node);
  Refilter(i);
}

// ---- Predictions ----

BallEstimate BallEstimator::Predict(double t) const {
  BallEstimate e;
  e.t = t;
  if (!filtering_) {
    e.p = newest_p_;
    e.P = BallCov6::Identity() * 1e6;
    return e;
  }
  BallEstimate latest;
  latest.t = latest_time();
  const BallState6& x = history_.empty() ? anchor_x_ : history_.back().x;
  latest.p = x.head<3>();
  latest.v = x.tail<3>();
  latest.P = history_.empty() ? anchor_P_ : history_.back().P;
  return PredictFrom(latest, t);
}

BallEstimate BallEstimator::PredictFrom(const BallEstimate& from, double t) const {
  BallState6 x;
  x << from.p, from.v;
  BallCov6 Phi, Q;
  PropagateBallCov(flight_, t - from.t, &x, &Phi, params_.accel_noise, &Q);
  BallEstimate e;
  e.t = t;
  e.p = x.head<3>();
  e.v = x.tail<3>();
  e.P = Symmetric(Phi * from.P * Phi.transpose() + Q);
  return e;
}

BallCrossing BallEstimator::PredictCrossing(double z) const {
  BallCrossing c;
  if (!filtering_) return c;
  const double t0 = latest_time();
  BallState6 x = history_.empty() ? anchor_x_ : history_.back().x;
  const BallCov6 P0 = history_.empty() ? anchor_P_ : history_.back().P;
  Vector3d p = x.head<3>(), v = x.tail<3>();
  double dt = 0.0;
  if (!BallDescendsThrough(flight_, z, params_.max_horizon, &p, &v, &dt)) return c;
  BallCov6 Phi, Q;
  PropagateBallCov(flight_, dt, &x, &Phi, params_.accel_noise, &Q);
  c.valid = true;
  c.t = t0 + dt;
  c.p = p;
  c.v = v;
  c.P = Symmetric(Phi * P0 * Phi.transpose() + Q);
  // The crossing time moves by −δp_z / v_z; the crossing point by δp_xy − v_xy δp_z / v_z.
  c.sigma_t = std::sqrt(c.P(2, 2)) / std::abs(v.z());
  Eigen::Matrix<double, 2, 3> M;
  M << 1.0, 0.0, -v.x() / v.z(), 0.0, 1.0, -v.y() / v.z();
  const Eigen::Matrix2d C = M * c.P.topLeftCorner<3, 3>() * M.transpose();
  const double half_sum = 0.5 * (C(0, 0) + C(1, 1)), half_diff = 0.5 * (C(0, 0) - C(1, 1));
  const double largest = half_sum + std::hypot(half_diff, C(0, 1));  // 2×2 largest eigenvalue
  c.sigma_xy = std::sqrt(std::max(0.0, largest));
  return c;
}

bool BallEstimator::Trusted(double z) const {
  const BallCrossing c = PredictCrossing(z);
  return c.valid && c.sigma_xy <= params_.trust_sigma;
}

}  // namespace bbq
