#include "bbq/estimate/ball_estimator.h"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>

namespace bbq {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
constexpr int kTheta = 18;  // window fits: p, v, Δv, a_h, a_τ, j (3 each)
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

// The fits of the detection window at one τ (ball_estimator.h, phase 1). θ = (p_τ, v_τ, Δv,
// a_h, a_τ, j), six 3-blocks, s = t − τ, one model for both hypotheses:
//   s < 0:   p_τ + v_τ s + ½ a_h s² + ⅙ j s³          (the held path: a cubic)
//   s >= 0:  p_τ + (v_τ + Δv) s + ½ a_τ s²            (after τ: a quadratic)
// A hypothesis is the Gaussian priors on Δv, a_h, a_τ and j (mean, σ per axis; a σ of kFixed
// pins the value) and linear equality pins cᵀθ = d: free fall has a_τ = g + a_d pinned and
// Δv ~ N(0, σ_Δv²); the held ball Δv ~ N(0, held_dv_sigma²), a_τ ~ N(0, σ_h²) and
// a_τ,z >= −held_accel_max (pinned at the bound where the fit is below it).
struct WindowFit {
  bool ok = false;
  double chi2 = 0.0;  // residuals' and priors' squared Mahalanobis sum
  int dof = 0, n_pre = 0, n_post = 0;
  Theta theta = Theta::Zero();
  ThetaCov cov = ThetaCov::Zero();  // of θ (FitInput::want_cov only)
  std::vector<int> removed;         // indices of the samples dropped as outliers
};

constexpr double kFixed = 1e-6;  // σ of a pinned prior (m/s, m/s²): 1e12 of information
constexpr double kWeak = 1e3;    // σ of a prior that only keeps the normal matrix regular

struct Prior {
  Vector3d mean = Vector3d::Zero(), sigma = Vector3d::Constant(kWeak);
};
struct Hypothesis {
  Prior dv, a_h, a_tau, j;  // blocks 2, 3, 4, 5
  int prior_rows = 12;  // informative prior rows (the χ² test's dof = 3 n + prior_rows − 18)
  std::vector<std::pair<Theta, double>> pins;  // cᵀθ = d, exactly (weight 1/kFixed²)
};

struct FitInput {
  const std::vector<BallMeasurement>* samples;  // sorted by t_capture
  const std::vector<Matrix3d>* weights;         // their cov_W⁻¹
  Vector3d origin;                              // subtracted from every p_W (conditioning)
  double gate;
  int max_removed;
  bool want_cov = false;  // WindowFit::cov is computed (else left zero: 18 solves saved)
};

// Rows of the model for a sample at s = t − τ, as the scalar weights of the six 3-blocks of θ.
Eigen::Matrix<double, 6, 1> Row(double s) {
  Eigen::Matrix<double, 6, 1> a;
  if (s < 0.0)
    a << 1.0, s, 0.0, 0.5 * s * s, 0.0, s * s * s / 6.0;
  else
    a << 1.0, s, s, 0.0, 0.5 * s * s, 0.0;
  return a;
}

Vector3d Residual(const FitInput& in, size_t i, double tau, const Theta& theta) {
  const auto a = Row((*in.samples)[i].t_capture - tau);
  Vector3d r = (*in.samples)[i].p_W - in.origin;
  for (int j = 0; j < 6; ++j) r -= a(j) * theta.segment<3>(3 * j);
  return r;
}

// The fit at τ under hypothesis h of the samples captured from t_start on (and before τ if
// !post_allowed), without the samples of `exclude`; up to in.max_removed more are removed as
// outliers (the largest standardised residual above the gate, refitting after each).
WindowFit FitAt(const FitInput& in, const Hypothesis& h, double tau, double t_start,
                bool post_allowed = true, const std::vector<int>& exclude = {}) {
  const std::vector<BallMeasurement>& z = *in.samples;
  const std::vector<Matrix3d>& W = *in.weights;
  WindowFit fit;
  std::vector<char> skip(z.size(), 0);
  for (size_t i = 0; i < z.size(); ++i)
    if (z[i].t_capture < t_start || (!post_allowed && z[i].t_capture >= tau)) skip[i] = 1;
  for (int i : exclude) skip[i] = 1;
  const Prior* priors[6] = {nullptr, nullptr, &h.dv, &h.a_h, &h.a_tau, &h.j};
  for (int pass = 0;; ++pass) {
    ThetaCov N = ThetaCov::Zero();
    Theta b = Theta::Zero();
    fit.n_pre = fit.n_post = 0;
    for (size_t i = 0; i < z.size(); ++i) {
      if (skip[i]) continue;
      const double s = z[i].t_capture - tau;
      (s < 0.0 ? fit.n_pre : fit.n_post)++;
      const auto a = Row(s);
      const Vector3d Wy = W[i] * (z[i].p_W - in.origin);
      for (int j = 0; j < 6; ++j) {
        if (a(j) == 0.0) continue;
        b.segment<3>(3 * j) += a(j) * Wy;
        for (int k = 0; k < 6; ++k)
          if (a(k) != 0.0) N.block<3, 3>(3 * j, 3 * k) += a(j) * a(k) * W[i];
      }
    }
    // p and v: a weak prior (1 km, 1 km/s) keeps N regular; the others: the hypothesis'.
    for (int j = 0; j < 6; ++j) {
      const Vector3d mean = priors[j] ? priors[j]->mean : Vector3d::Zero();
      const Vector3d sigma = priors[j] ? priors[j]->sigma : Vector3d::Constant(kWeak);
      const Vector3d info = sigma.cwiseInverse().cwiseAbs2();
      N.block<3, 3>(3 * j, 3 * j).diagonal() += info;
      b.segment<3>(3 * j) += info.cwiseProduct(mean);
    }
    for (const auto& [c, d] : h.pins) {
      N += c * c.transpose() / (kFixed * kFixed);
      b += c * d / (kFixed * kFixed);
    }
    const Eigen::LDLT<ThetaCov> ldlt(N);
    fit.theta = ldlt.solve(b);
    if (in.want_cov) fit.cov = ldlt.solve(ThetaCov::Identity());
    // χ² by its terms (not zᵀWz − bᵀθ, which a pinned prior's 1e12 would swamp).
    fit.chi2 = 0.0;
    for (size_t i = 0; i < z.size(); ++i) {
      if (skip[i]) continue;
      const Vector3d r = Residual(in, i, tau, fit.theta);
      fit.chi2 += r.dot(W[i] * r);
    }
    for (int j = 2; j < 6; ++j) {
      const Vector3d e =
          (fit.theta.segment<3>(3 * j) - priors[j]->mean).cwiseQuotient(priors[j]->sigma);
      fit.chi2 += e.squaredNorm();
    }
    fit.dof = 3 * (fit.n_pre + fit.n_post) + h.prior_rows - kTheta;
    fit.ok = true;
    if (pass >= in.max_removed) break;
    int worst = -1;
    double worst_d2 = in.gate;
    for (size_t i = 0; i < z.size(); ++i) {
      if (skip[i]) continue;
      const Vector3d r = Residual(in, i, tau, fit.theta);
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
  last_glr_ = -std::numeric_limits<double>::infinity();
  if (n < min_free) return false;
  FitInput in{&held_, &held_W_, held_.front().p_W, params_.gate_chi2, 0};
  const Vector3d g(0.0, 0.0, -flight_.gravity);
  const double sh = params_.held_accel_sigma, sj = params_.held_jerk_sigma;
  // Free fall from τ: Δv ~ N(0, σ_Δv²), a_h ~ N(0, σ_h²), j ~ N(0, σ_j²), a_τ = a_f pinned
  // (g + a_d). Its χ² test has 3 n − 6 dof (18 parameters, 12 prior rows).
  auto free_h = [&](const Vector3d& a_f) {
    Hypothesis h;
    h.dv.sigma.setConstant(params_.release_dv_sigma);
    h.a_h.sigma.setConstant(sh);
    h.a_tau.mean = a_f;
    h.a_tau.sigma.setConstant(kFixed);
    h.j.sigma.setConstant(sj);
    return h;
  };
  // Held all through: the same cubic until τ, then a quadratic of a_τ ~ N(0, σ_h²) with
  // a_τ,z >= −a_max (pinned at the bound where the fit is below it), and no velocity jump but
  // the cubic's own extrapolation error at τ (Δv ~ N(0, held_dv_sigma²)).
  auto held_fit = [&](double tau, double t_start, const std::vector<int>& exclude) {
    Hypothesis h;
    h.dv.sigma.setConstant(params_.held_dv_sigma);
    h.a_h.sigma.setConstant(sh);
    h.a_tau.sigma.setConstant(sh);
    h.j.sigma.setConstant(sj);
    WindowFit fit = FitAt(in, h, tau, t_start, true, exclude);
    if (fit.theta(14) < -params_.held_accel_max) {
      Theta c = Theta::Zero();
      c(14) = 1.0;
      h.pins.emplace_back(c, -params_.held_accel_max);
      fit = FitAt(in, h, tau, t_start, true, exclude);
    }
    return fit;
  };
  const Hypothesis vacuum = free_h(g);
  // Coarse scan: τ at the sample times (at most ~25 of them), the free fit's smallest χ² per
  // dof (its excess over the median), outliers removed (else one in the window would push the
  // best τ past it, by up to pre_window).
  in.max_removed = 2;
  const int last = n - min_free;  // the last τ index with min_free samples from it
  const int stride = std::max(1, (last + 1 + 24) / 25);
  int best = -1;
  double best_score = 0.0;
  std::vector<int> outliers;
  for (int k = 0; k <= last; k += stride) {
    const double t = held_[k].t_capture;
    const WindowFit fit = FitAt(in, vacuum, t, t - params_.pre_window);
    if (fit.dof <= 0) continue;
    const double score = fit.chi2 - Chi2Quantile(0.5, fit.dof);
    if (best < 0 || score < best_score) best = k, best_score = score, outliers = fit.removed;
  }
  if (best < 0) return false;
  // Refine τ on the grid release_time_step within a coarse step either side, never before the
  // first sample (a ball first seen flying: τ is its first detection), without the coarse
  // best's outliers. Every τ of the search fits the same samples (from lo − pre_window), so
  // their χ² compare.
  in.max_removed = 0;
  const double lo = held_[std::max(0, best - stride)].t_capture;
  const double hi = held_[std::min(n - 1, best + stride)].t_capture;
  const double t_start = lo - params_.pre_window;
  const double tau_c = held_[best].t_capture;
  double tau = tau_c, tau_chi2 = FitAt(in, vacuum, tau_c, t_start, true, outliers).chi2;
  for (double t = lo; t <= hi + 1e-12; t += params_.release_time_step) {
    const WindowFit fit = FitAt(in, vacuum, t, t_start, true, outliers);
    if (fit.n_post >= min_free && fit.chi2 < tau_chi2) tau = t, tau_chi2 = fit.chi2;
  }
  // The decision at that τ: the free fit with the drag at its mid-window velocity, outliers
  // removed; the held fit of the same samples; their GLR.
  in.max_removed = 2;
  const double t0 = tau - params_.pre_window;
  const WindowFit first = FitAt(in, vacuum, tau, t0);
  const double s_mid = 0.5 * (held_.back().t_capture - tau);
  const Vector3d v_mid = first.theta.segment<3>(3) + first.theta.segment<3>(6) + g * s_mid;
  const WindowFit fit = FitAt(in, free_h(BallAcceleration(flight_, v_mid)), tau, t0);
  if (fit.n_post < min_free || fit.dof <= 0) return false;
  if (fit.chi2 > Chi2Quantile(params_.fit_chi2_p, fit.dof)) return false;
  in.max_removed = 0;
  const WindowFit held = held_fit(tau, t0, fit.removed);
  last_glr_ = held.chi2 - fit.chi2;
  if (last_glr_ < params_.detect_glr) return false;
  detect_streak_ = streak + 1;
  if (detect_streak_ < params_.detect_confirm) return false;
  detect_streak_ = 0;

  // The filter's prior at τ. release_time_sigma > 0 and >= 3 held detections in pre_window:
  // the fit of those alone (the hand's cubic, a_h ~ N(0, σ_h²), j ~ N(0, σ_j²)): its p_τ and
  // v_τ, covariance inflated by
  // the let-go's jump (σ_Δv² on v) and an error δτ of τ (σ_τ): the ball's path and the hand's
  // part by ½ (g + a_h) δτ² and (g + a_h) δτ vertically, a_h δτ horizontally (first order in
  // δτ but the position's ½ g δτ², E δτ⁴ = 3 σ_τ⁴). The post-τ detections then enter the
  // filter only: none counts twice. Else (a toss, or 0) the weak prior (10 m, 10 m/s) on the
  // window fit's state.
  const double st = params_.release_time_sigma;
  in.want_cov = true;
  const WindowFit pre = FitAt(in, free_h(g), tau, t0, false, fit.removed);
  if (st > 0.0 && pre.n_pre >= 3) {
    anchor_x_ << pre.theta.segment<3>(0) + in.origin, pre.theta.segment<3>(3);
    anchor_P_ = pre.cov.topLeftCorner<6, 6>();
    const double gz = flight_.gravity + sh;
    Vector3d var_v = Vector3d::Constant(std::pow(params_.release_dv_sigma, 2) + sh * sh * st * st);
    var_v.z() += gz * gz * st * st;
    anchor_P_.bottomRightCorner<3, 3>().diagonal() += var_v;
    anchor_P_(2, 2) += 3.0 * std::pow(0.5 * gz * st * st, 2);
  } else {
    anchor_x_ << fit.theta.segment<3>(0) + in.origin,
        fit.theta.segment<3>(3) + fit.theta.segment<3>(6);
    anchor_P_ = BallCov6::Identity() * 100.0;
  }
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
