#include "bbq/plan/fast_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "bbq/model/cpu_clock.h"

namespace bbq {
namespace {

// Algorithm constants: the defaults of Wächter & Biegler (2006), "On the implementation of an
// interior-point filter line-search algorithm for large-scale nonlinear programming", Math.
// Prog. 106 (the IPOPT paper), section and symbol given. All dimensionless.
constexpr double kBoundInf = 1e19;  // |bound| ≥ this is no bound (IPOPT nlp_*_bound_inf)
constexpr double kKappaEps = 10.0;  // §2.1: leave μ when E_μ ≤ κ_ε μ
constexpr double kKappaMu = 0.2;    // §2.1 (7): μ ← min(κ_μ μ, μ^θ_μ)
constexpr double kThetaMu = 1.5;
constexpr double kTauMin = 0.99;      // §2.2 (8): fraction to the boundary
constexpr double kKappaSigma = 1e10;  // §2.2 (16): z stays within [μ/(κ_Σ d), κ_Σ μ/d]
constexpr double kGammaTheta = 1e-5;  // §2.3: filter margins
constexpr double kGammaPhi = 1e-8;
constexpr double kDelta = 1.0;  // §2.3 (19): switching condition
constexpr double kSTheta = 1.1;
constexpr double kSPhi = 2.3;
constexpr double kEta = 1e-4;         // §2.3 (20): Armijo
constexpr double kGammaAlpha = 0.05;  // §2.3 (23): α_min safety factor
constexpr double kKappaSoc = 0.99;    // §2.4: second-order corrections must cut θ this much
constexpr int kMaxSoc = 4;
constexpr double kSMax = 100.0;    // §2.1 (5): scaling of the optimality error
constexpr double kDeltaW0 = 1e-4;  // §3.1: first, growth and shrink of δ_w
constexpr double kDeltaWMin = 1e-20, kDeltaWMax = 1e40;
constexpr double kKappaWPlusBar = 100.0, kKappaWPlus = 8.0, kKappaWMinus = 1.0 / 3.0;
constexpr double kDeltaC = 1e-8, kKappaC = 0.25;  // §3.1: δ_c = 1e-8 μ^¼
constexpr double kBoundFrac = 1e-2;               // §3.6: initial push relative to the bound range
constexpr double kEpsMach = std::numeric_limits<double>::epsilon();
// A pivot of the unit-diagonal (Jacobi-scaled) R̂_k or border matrix below this is zero.
constexpr double kSingularRel = 1e-12;
constexpr double kTinyDiag = 1e-30;  // floor of |diagonal| before the Jacobi scaling
// A failed line search with the rows still violated by more than this is local infeasibility.
constexpr double kInfeasibleViolation = 1e-3;

bool AllFinite(const std::vector<double>& v) {
  for (double x : v)
    if (!std::isfinite(x)) return false;
  return true;
}

// Largest α ∈ (0, 1] with d + α dd ≥ (1 − τ) d for a distance d > 0 to a bound.
inline void FractionToBoundary(double d, double dd, double tau, double* alpha) {
  if (dd < 0.0) *alpha = std::min(*alpha, -tau * d / dd);
}

}  // namespace

FastSolver::FastSolver(const JumpProblem& p, const PlannerParams& params)
    : params_(params),
      N_(p.knots()),
      n_(p.num_variables()),
      m_(p.num_constraints()),
      nnz_j_(p.jacobian_nnz()),
      nnz_h_(p.hessian_nnz()),
      g0_(p.G(0)) {
  auto fail = [](const std::string& why) {
    throw std::invalid_argument("FastSolver: unsupported problem structure: " + why);
  };
  if (N_ < 2 || p.X(1) != kNs || p.U(0) != kNx || g0_ != (N_ - 1) * kNs + kNx || n_ != g0_ + kNg)
    fail("variable layout");
  w_lo_.resize(n_);
  w_hi_.resize(n_);
  g_lo_.resize(m_);
  g_hi_.resize(m_);
  // Structure from the bounds: which variables are fixed and which rows are equalities. The
  // bound values themselves are re-read at every Solve (LoadBounds): SetStart changes X_0.
  p.Bounds(w_lo_.data(), w_hi_.data(), g_lo_.data(), g_hi_.data());
  fixed_.assign(n_, 0);
  for (int i = 0; i < n_; ++i) {
    fixed_[i] = w_lo_[i] == w_hi_[i];
    if (fixed_[i] != (i < kNx)) fail("only the initial state X_0 may be fixed");
  }
  row_eq_.assign(m_, 0);
  for (int r = 0; r < m_; ++r) row_eq_[r] = g_lo_[r] == g_hi_[r];
  has_lo_.assign(n_, 0);
  has_hi_.assign(n_, 0);
  s_lo_.assign(m_, 0);
  s_hi_.assign(m_, 0);
  if (const char* bad = LoadBounds(p)) fail(bad);
  dyn_row_of_.assign(m_, -1);
  dyn_start_.assign(N_, 0);
  for (int k = 0; k + 1 < N_; ++k) dyn_start_[k] = p.dynamics_row(k);
  for (int k = 0; k + 1 < N_; ++k)
    for (int i = 0; i < kNx; ++i) {
      const int r = p.dynamics_row(k) + i;
      if (!row_eq_[r]) fail("dynamics row is not an equality");
      dyn_row_of_[r] = k;
    }
  for (int r = 0; r < m_; ++r)
    if (row_eq_[r] && dyn_row_of_[r] < 0) border_eq_rows_.push_back(r);
  n_border_eq_ = static_cast<int>(border_eq_rows_.size());
  if (n_border_eq_ > kMaxBorderEq) fail("more than 8 equality rows outside the dynamics");

  // Block storage first: the slot pointers below point into it.
  W_.assign(N_, Mat10::Zero());
  Wb_.assign(N_, Mat10::Zero());
  Cb_.assign(N_, Eigen::Matrix<double, kNs, kNg>::Zero());
  Hpp_.setZero();
  Hppb_.setZero();
  Jx_.assign(N_, Mat6::Zero());
  Ju_.assign(N_, Eigen::Matrix<double, kNx, kNu>::Zero());
  Jg_.assign(N_, Eigen::Matrix<double, kNx, kNg>::Zero());
  P_.assign(N_, Mat6::Zero());
  Su_.assign(N_, Eigen::Matrix<double, kNu, kNx>::Zero());
  K_.assign(N_, Eigen::Matrix<double, kNu, kNx>::Zero());
  Ru_.resize(N_);
  ru_scale_.assign(N_, Eigen::Matrix<double, kNu, 1>::Ones());
  sv_.assign(N_, Eigen::Matrix<double, kNx, 1>::Zero());
  kff_.assign(N_, Eigen::Matrix<double, kNu, 1>::Zero());

  // Jacobian: CSR over the triplets, and the destinations of the dynamics entries.
  jrow_ = p.jacobian_rows();
  jcol_ = p.jacobian_cols();
  jrow_start_.assign(m_ + 1, 0);
  for (int t = 0; t < nnz_j_; ++t) ++jrow_start_[jrow_[t] + 1];
  for (int r = 0; r < m_; ++r) jrow_start_[r + 1] += jrow_start_[r];
  jentry_.resize(nnz_j_);
  {
    std::vector<int> fill(jrow_start_.begin(), jrow_start_.end() - 1);
    for (int t = 0; t < nnz_j_; ++t) jentry_[fill[jrow_[t]]++] = t;
  }
  jac_dst_.assign(nnz_j_, nullptr);
  for (int t = 0; t < nnz_j_; ++t) {
    const int r = jrow_[t], c = jcol_[t], k = dyn_row_of_[r];
    if (k < 0) continue;
    const int i = r - p.dynamics_row(k);
    if (c >= p.X(k) && c < p.X(k) + kNx)
      jac_dst_[t] = &Jx_[k](i, c - p.X(k));
    else if (c >= p.U(k) && c < p.U(k) + kNu)
      jac_dst_[t] = &Ju_[k](i, c - p.U(k));
    else if (c >= g0_)
      jac_dst_[t] = &Jg_[k](i, c - g0_);
    else if (c != p.X(k + 1) + i)  // the +I on x_{k+1}: structural, checked below
      fail("dynamics row " + std::to_string(r) + " touches column " + std::to_string(c));
  }
  // Hessian triplets (lower triangle) into the blocks, both orientations.
  hess_dst_a_.assign(nnz_h_, nullptr);
  hess_dst_b_.assign(nnz_h_, nullptr);
  for (int t = 0; t < nnz_h_; ++t) {
    const int r = p.hessian_rows()[t], c = p.hessian_cols()[t];
    hess_dst_a_[t] = HessSlot(r, c);
    if (r != c) hess_dst_b_[t] = HessSlot(c, r);
  }
  // Inequality rows folded into the Hessian: every ordered pair of a row's entries.
  fold_start_.assign(m_ + 1, 0);
  for (int r = 0; r < m_; ++r) {
    if (!row_eq_[r])
      for (int a = jrow_start_[r]; a < jrow_start_[r + 1]; ++a)
        for (int b = jrow_start_[r]; b < jrow_start_[r + 1]; ++b) {
          const int ta = jentry_[a], tb = jentry_[b];
          double* dst = HessSlot(jcol_[ta], jcol_[tb]);
          if (!dst) continue;
          fold_dst_.push_back(dst);
          fold_a_.push_back(ta);
          fold_b_.push_back(tb);
        }
    fold_start_[r + 1] = static_cast<int>(fold_dst_.size());
  }
  // Border equality rows may touch stage variables and globals only (any stage).
  for (int r : border_eq_rows_)
    for (int a = jrow_start_[r]; a < jrow_start_[r + 1]; ++a)
      if (fixed_[jcol_[jentry_[a]]]) fail("event row touches the fixed initial state");

  auto size = [](std::vector<double>& v, int len) { v.assign(len, 0.0); };
  for (auto* v : {&w_, &zl_, &zu_, &grad_, &gradL_, &wt_, &dw_, &rw_, &dtmp_, &sig_w_})
    size(*v, n_);
  for (auto* v :
       {&s_, &lam_, &vl_, &vu_, &g_, &st_, &gt_, &rl_, &ltmp_, &sig_s_, &fold_d_, &csoc_, &rl_soc_})
    size(*v, m_);
  size(jac_, nnz_j_);
  size(hess_, nnz_h_);
  for (Step* st : {&step_, &soc_}) {
    for (auto* v : {&st->dw, &st->dzl, &st->dzu}) size(*v, n_);
    for (auto* v : {&st->ds, &st->dlam, &st->dvl, &st->dvu}) size(*v, m_);
  }
  const int nb = kNg + n_border_eq_;
  kcb_.assign(static_cast<size_t>(nb) * (n_ + m_), 0.0);
  y_.assign(static_cast<size_t>(nb) * (n_ + m_), 0.0);
  Kbb_.setZero(nb, nb);
  S_.setZero(nb, nb);
  filter_theta_.assign(params.max_iterations + 2, 0.0);
  filter_phi_.assign(params.max_iterations + 2, 0.0);

  // The structural +I on x_{k+1}: JacobianValues must write exactly 1 there.
  {
    std::vector<double> w(n_), jac(nnz_j_);
    p.PaperGuess(w.data());
    p.JacobianValues(w.data(), jac.data());
    for (int t = 0; t < nnz_j_; ++t)
      if (dyn_row_of_[jrow_[t]] >= 0 && !jac_dst_[t] && jac[t] != 1.0)
        fail("dynamics coefficient on x_{k+1} is not 1");
  }
}

const char* FastSolver::LoadBounds(const JumpProblem& p) {
  p.Bounds(w_lo_.data(), w_hi_.data(), g_lo_.data(), g_hi_.data());
  for (int i = 0; i < n_; ++i) {
    if ((w_lo_[i] == w_hi_[i]) != static_cast<bool>(fixed_[i]))
      return "the fixed variables differ from the set-up";
    if (w_lo_[i] > w_hi_[i]) return "a variable's lower bound exceeds its upper bound";
    has_lo_[i] = !fixed_[i] && w_lo_[i] > -kBoundInf;
    has_hi_[i] = !fixed_[i] && w_hi_[i] < kBoundInf;
  }
  for (int r = 0; r < m_; ++r) {
    if ((g_lo_[r] == g_hi_[r]) != static_cast<bool>(row_eq_[r]))
      return "the equality rows differ from the set-up";
    if (g_lo_[r] > g_hi_[r]) return "a row's lower bound exceeds its upper bound";
    s_lo_[r] = !row_eq_[r] && g_lo_[r] > -kBoundInf;
    s_hi_[r] = !row_eq_[r] && g_hi_[r] < kBoundInf;
    if (!row_eq_[r] && !s_lo_[r] && !s_hi_[r]) return "a row without bounds";
  }
  return nullptr;
}

double* FastSolver::HessSlot(int a, int b) {
  const int sa = StageOf(a), sb = StageOf(b);
  if (sa >= 0 && sb >= 0) {
    if (sa != sb)
      throw std::invalid_argument("FastSolver: Hessian couples stages " + std::to_string(sa) +
                                  " and " + std::to_string(sb));
    return &Wb_[sa](a - sa * kNs, b - sb * kNs);
  }
  if (sa >= 0) return &Cb_[sa](a - sa * kNs, b - g0_);
  if (sb >= 0) return nullptr;  // stored once, as W̃(stage, global)
  return &Hppb_(a - g0_, b - g0_);
}

bool FastSolver::EvalAt(const JumpProblem& p, bool have_g) {
  f_ = p.Cost(w_.data());
  p.CostGradient(w_.data(), grad_.data());
  if (!have_g) p.Constraints(w_.data(), g_.data());
  p.JacobianValues(w_.data(), jac_.data());
  p.HessianValues(w_.data(), 1.0, lam_.data(), hess_.data());
  if (!std::isfinite(f_) || !AllFinite(g_) || !AllFinite(jac_) || !AllFinite(hess_) ||
      !AllFinite(grad_))
    return false;
  gradL_ = grad_;
  for (int t = 0; t < nnz_j_; ++t) gradL_[jcol_[t]] += jac_[t] * lam_[jrow_[t]];
  return true;
}

void FastSolver::BuildBlocks() {
  for (int k = 0; k < N_; ++k) {
    Wb_[k].setZero();
    Cb_[k].setZero();
  }
  Hppb_.setZero();
  for (int t = 0; t < nnz_j_; ++t)
    if (jac_dst_[t]) *jac_dst_[t] = jac_[t];
  for (int t = 0; t < nnz_h_; ++t) {
    if (hess_dst_a_[t]) *hess_dst_a_[t] += hess_[t];
    if (hess_dst_b_[t]) *hess_dst_b_[t] += hess_[t];
  }
  for (int i = 0; i < n_; ++i) {
    double sig = 0.0;
    if (has_lo_[i]) sig += zl_[i] / (w_[i] - w_lo_[i]);
    if (has_hi_[i]) sig += zu_[i] / (w_hi_[i] - w_[i]);
    sig_w_[i] = sig;
    if (sig != 0.0) *HessSlot(i, i) += sig;
  }
  for (int r = 0; r < m_; ++r) {
    if (row_eq_[r]) continue;
    double sig = 0.0;
    if (s_lo_[r]) sig += vl_[r] / (s_[r] - g_lo_[r]);
    if (s_hi_[r]) sig += vu_[r] / (g_hi_[r] - s_[r]);
    sig_s_[r] = sig;
    for (int q = fold_start_[r]; q < fold_start_[r + 1]; ++q)
      *fold_dst_[q] += sig * jac_[fold_a_[q]] * jac_[fold_b_[q]];
  }
}

FastSolver::Factor FastSolver::Factorize(double delta_w, double delta_c) {
  for (int k = 0; k < N_; ++k) {
    W_[k] = Wb_[k];
    W_[k].diagonal().array() += delta_w;
  }
  Hpp_ = Hppb_;
  Hpp_.diagonal().array() += delta_w;
  delta_c_ = delta_c;

  // Backward Riccati recursion (x_0 fixed: P_0 is not needed).
  int neg_chain = 0;  // negative pivots of the R̂_k
  P_[N_ - 1] = W_[N_ - 1].topLeftCorner<kNx, kNx>();
  for (int k = N_ - 2; k >= 0; --k) {
    const Mat6 A = -Jx_[k];
    const Eigen::Matrix<double, kNx, kNu> B = -Ju_[k];
    const Eigen::Matrix<double, kNx, kNu> PB = P_[k + 1] * B;
    const Mat4 Ru = W_[k].bottomRightCorner<kNu, kNu>() + B.transpose() * PB;
    Su_[k] = W_[k].bottomLeftCorner<kNu, kNx>() + PB.transpose() * A;
    // LDLᵀ of the Jacobi-scaled D R̂ D (unit diagonal): pivots are then comparable to 1.
    ru_scale_[k] = Ru.diagonal().cwiseAbs().cwiseMax(kTinyDiag).cwiseSqrt().cwiseInverse();
    Ru_[k].compute(ru_scale_[k].asDiagonal() * Ru * ru_scale_[k].asDiagonal());
    if (Ru_[k].info() != Eigen::Success) return Factor::kChainNotConvex;
    const auto d = Ru_[k].vectorD();
    for (int i = 0; i < kNu; ++i) {
      if (std::abs(d(i)) <= kSingularRel) return Factor::kChainNotConvex;
      neg_chain += d(i) < 0.0;
    }
    if (neg_chain > n_border_eq_) return Factor::kChainNotConvex;
    if (k == 0) break;
    K_[k] = -RuSolve(k, Su_[k]);
    const Mat6 PA = P_[k + 1] * A;
    P_[k] = W_[k].topLeftCorner<kNx, kNx>() + A.transpose() * PA + Su_[k].transpose() * K_[k];
    P_[k] = 0.5 * (P_[k] + P_[k].transpose()).eval();
  }

  // Border columns of K_cb and the Schur complement.
  const int nb = kNg + n_border_eq_, len = n_ + m_;
  // (Every column writes the same structural positions each time; the rest stays 0.)
  for (int j = 0; j < kNg; ++j) {
    double* col = &kcb_[static_cast<size_t>(j) * len];
    for (int k = 1; k < N_; ++k) {  // k = 0: only u_0 (x_0 is fixed)
      const int nl = k + 1 < N_ ? kNs : kNx;
      for (int l = 0; l < nl; ++l) col[k * kNs + l] = Cb_[k](l, j);
    }
    for (int l = kNx; l < kNs; ++l) col[l] = Cb_[0](l, j);
    for (int k = 0; k + 1 < N_; ++k)
      for (int i = 0; i < kNx; ++i) col[n_ + dyn_start_[k] + i] = Jg_[k](i, j);
  }
  for (int e = 0; e < n_border_eq_; ++e) {
    double* col = &kcb_[static_cast<size_t>(kNg + e) * len];
    const int r = border_eq_rows_[e];
    for (int a = jrow_start_[r]; a < jrow_start_[r + 1]; ++a) {
      const int t = jentry_[a], c = jcol_[t];
      if (c < g0_)
        col[c] = jac_[t];
      else
        Kbb_(kNg + e, c - g0_) = Kbb_(c - g0_, kNg + e) = jac_[t];
    }
    for (int e2 = 0; e2 < n_border_eq_; ++e2) Kbb_(kNg + e, kNg + e2) = e == e2 ? -delta_c : 0.0;
  }
  Kbb_.topLeftCorner(kNg, kNg) = Hpp_;
  for (int b = 0; b < nb; ++b) {
    const double* col = &kcb_[static_cast<size_t>(b) * len];
    double* y = &y_[static_cast<size_t>(b) * len];
    SolveChain(col, col + n_, y, y + n_);
    // Nonzero range of the column: only t_t's spans the chain, the others sit on X_{N−1}.
    int first = 0, last = len - 1;
    while (first < len && col[first] == 0.0) ++first;
    while (last > first && col[last] == 0.0) --last;
    col_first_[b] = first;
    col_last_[b] = last;
  }
  for (int a = 0; a < nb; ++a) {
    const double* ca = &kcb_[static_cast<size_t>(a) * len];
    for (int b = 0; b <= a; ++b) {
      const double* yb = &y_[static_cast<size_t>(b) * len];
      double dot = 0.0;
      for (int i = col_first_[a]; i <= col_last_[a]; ++i) dot += ca[i] * yb[i];
      S_(a, b) = S_(b, a) = Kbb_(a, b) - dot;
    }
  }
  // Inertia of the border by its eigenvalues (10×10): with the chain's, Sylvester's count.
  // Jacobi-scaled first (S_jj spans many decades once bounds are nearly active).
  s_scale_ = S_.diagonal().cwiseAbs().cwiseMax(kTinyDiag).cwiseSqrt().cwiseInverse();
  S_eig_.compute(s_scale_.asDiagonal() * S_ * s_scale_.asDiagonal());
  if (S_eig_.info() != Eigen::Success) return Factor::kBorderSingular;
  const auto& ev = S_eig_.eigenvalues();
  int neg = neg_chain;
  for (int i = 0; i < nb; ++i) {
    if (std::abs(ev(i)) <= kSingularRel) return Factor::kBorderSingular;
    neg += ev(i) < 0.0;
  }
  if (neg != n_border_eq_)
    return neg > n_border_eq_ ? Factor::kBorderNotConvex : Factor::kBorderSingular;
  return Factor::kOk;
}

void FastSolver::SolveChain(const double* rw, const double* rl, double* dw, double* dl) const {
  using V6 = Eigen::Matrix<double, kNx, 1>;
  using V4 = Eigen::Matrix<double, kNu, 1>;
  using CV6 = Eigen::Map<const V6>;
  using CV4 = Eigen::Map<const V4>;
  std::fill(dw, dw + n_, 0.0);
  std::fill(dl, dl + m_, 0.0);
  // Backward: s_k (the affine part of −dλ_{k−1} = P_k dx_k − s_k) and the feed-forward terms.
  sv_[N_ - 1] = CV6(rw + (N_ - 1) * kNs);
  for (int k = N_ - 2; k >= 0; --k) {
    const CV6 rlam(rl + dyn_start_[k]);
    const V6 t = sv_[k + 1] - P_[k + 1] * rlam;  // s_{k+1} − P_{k+1} r_λ
    // B = −Ju, A = −Jx.
    kff_[k] = RuSolve(k, CV4(rw + k * kNs + kNx) - Ju_[k].transpose() * t);
    if (k > 0) sv_[k] = CV6(rw + k * kNs) - Jx_[k].transpose() * t - Su_[k].transpose() * kff_[k];
  }
  // Forward.
  V6 dx = V6::Zero();
  for (int k = 0; k + 1 < N_; ++k) {
    const V4 du = (k > 0 ? V4(K_[k] * dx) : V4::Zero()) + kff_[k];
    Eigen::Map<V4>(dw + k * kNs + kNx) = du;
    const V6 next = CV6(rl + dyn_start_[k]) - Jx_[k] * dx - Ju_[k] * du;
    Eigen::Map<V6>(dl + dyn_start_[k]) = sv_[k + 1] - P_[k + 1] * next;
    dx = next;
    Eigen::Map<V6>(dw + (k + 1) * kNs) = dx;
  }
}

void FastSolver::SolveKkt(const double* rw, const double* rl, double* dw, double* dl) const {
  const int nb = kNg + n_border_eq_, len = n_ + m_;
  SolveChain(rw, rl, dw, dl);
  VecB rb(nb);
  for (int b = 0; b < nb; ++b) {
    const double* col = &kcb_[static_cast<size_t>(b) * len];
    double dot = 0.0;
    const int first = col_first_[b], last = col_last_[b];
    for (int i = first; i <= std::min(last, n_ - 1); ++i) dot += col[i] * dw[i];
    for (int i = std::max(first, n_); i <= last; ++i) dot += col[i] * dl[i - n_];
    rb(b) = (b < kNg ? rw[g0_ + b] : rl[border_eq_rows_[b - kNg]]) - dot;
  }
  VecB db = S_eig_.eigenvectors().transpose() * s_scale_.asDiagonal() * rb;
  db.array() /= S_eig_.eigenvalues().array();
  db = s_scale_.asDiagonal() * (S_eig_.eigenvectors() * db);
  for (int b = 0; b < nb; ++b) {
    const double* y = &y_[static_cast<size_t>(b) * len];
    const double d = db(b);
    for (int i = 0; i < n_; ++i) dw[i] -= y[i] * d;
    for (int i = 0; i < m_; ++i) dl[i] -= y[n_ + i] * d;
  }
  for (int j = 0; j < kNg; ++j) dw[g0_ + j] = db(j);
  for (int e = 0; e < n_border_eq_; ++e) dl[border_eq_rows_[e]] = db(kNg + e);
}

void FastSolver::ComputeStep(double mu, const std::vector<double>& c, Step* st) {
  // Right-hand sides (module comment): r_w = −∇φ_μ − Jᵀλ on free variables; equality rows
  // −c; inequality rows folded with r_s = λ + μ/(s − s_lo) − μ/(s_hi − s).
  for (int i = 0; i < n_; ++i) {
    if (fixed_[i]) {
      rw_[i] = 0.0;
      continue;
    }
    double r = -gradL_[i];
    if (has_lo_[i]) r += mu / (w_[i] - w_lo_[i]);
    if (has_hi_[i]) r -= mu / (w_hi_[i] - w_[i]);
    rw_[i] = r;
  }
  for (int r = 0; r < m_; ++r) {
    if (row_eq_[r]) {
      rl_[r] = -c[r];
      continue;
    }
    rl_[r] = 0.0;
    double rs = lam_[r];
    if (s_lo_[r]) rs += mu / (s_[r] - g_lo_[r]);
    if (s_hi_[r]) rs -= mu / (g_hi_[r] - s_[r]);
    ltmp_[r] = rs;                        // r_s
    fold_d_[r] = -c[r] + rs / sig_s_[r];  // rhs_I
    for (int a = jrow_start_[r]; a < jrow_start_[r + 1]; ++a) {
      const int t = jentry_[a];
      rw_[jcol_[t]] += jac_[t] * sig_s_[r] * fold_d_[r];
    }
  }
  for (int i = 0; i < kNx; ++i) rw_[i] = 0.0;  // x_0 fixed
  SolveKkt(rw_.data(), rl_.data(), st->dw.data(), st->dlam.data());
  for (int r = 0; r < m_; ++r) {
    if (row_eq_[r]) {
      st->ds[r] = st->dvl[r] = st->dvu[r] = 0.0;
      continue;
    }
    double jdw = 0.0;
    for (int a = jrow_start_[r]; a < jrow_start_[r + 1]; ++a) {
      const int t = jentry_[a];
      jdw += jac_[t] * st->dw[jcol_[t]];
    }
    const double dlam = sig_s_[r] * (jdw - fold_d_[r]);
    st->dlam[r] = dlam;
    const double ds = (ltmp_[r] + dlam) / sig_s_[r];
    st->ds[r] = ds;
    st->dvl[r] =
        s_lo_[r] ? mu / (s_[r] - g_lo_[r]) - vl_[r] - vl_[r] / (s_[r] - g_lo_[r]) * ds : 0.0;
    st->dvu[r] =
        s_hi_[r] ? mu / (g_hi_[r] - s_[r]) - vu_[r] + vu_[r] / (g_hi_[r] - s_[r]) * ds : 0.0;
  }
  for (int i = 0; i < n_; ++i) {
    const double d = st->dw[i];
    st->dzl[i] =
        has_lo_[i] ? mu / (w_[i] - w_lo_[i]) - zl_[i] - zl_[i] / (w_[i] - w_lo_[i]) * d : 0.0;
    st->dzu[i] =
        has_hi_[i] ? mu / (w_hi_[i] - w_[i]) - zu_[i] + zu_[i] / (w_hi_[i] - w_[i]) * d : 0.0;
  }
}

void FastSolver::Residual(const double* g, const double* s, std::vector<double>* c) const {
  for (int r = 0; r < m_; ++r) (*c)[r] = row_eq_[r] ? g[r] - g_lo_[r] : g[r] - s[r];
}

double FastSolver::Theta(const double* g, const double* s) const {
  double th = 0.0;
  for (int r = 0; r < m_; ++r) th += std::abs(row_eq_[r] ? g[r] - g_lo_[r] : g[r] - s[r]);
  return th;
}

double FastSolver::Phi(double f, const double* w, const double* s, double mu) const {
  double b = 0.0;
  for (int i = 0; i < n_; ++i) {
    if (has_lo_[i]) b += std::log(w[i] - w_lo_[i]);
    if (has_hi_[i]) b += std::log(w_hi_[i] - w[i]);
  }
  for (int r = 0; r < m_; ++r) {
    if (s_lo_[r]) b += std::log(s[r] - g_lo_[r]);
    if (s_hi_[r]) b += std::log(g_hi_[r] - s[r]);
  }
  return f - mu * b;
}

double FastSolver::BarrierError(double mu, double* primal) const {
  double sum_l = 0.0, sum_z = 0.0;
  int nz = 0;
  for (int r = 0; r < m_; ++r) sum_l += std::abs(lam_[r]);
  double stat = 0.0, compl_err = 0.0;
  for (int i = 0; i < n_; ++i) {
    if (fixed_[i]) continue;
    stat = std::max(stat, std::abs(gradL_[i] - zl_[i] + zu_[i]));
    if (has_lo_[i]) {
      sum_z += zl_[i];
      ++nz;
      compl_err = std::max(compl_err, std::abs((w_[i] - w_lo_[i]) * zl_[i] - mu));
    }
    if (has_hi_[i]) {
      sum_z += zu_[i];
      ++nz;
      compl_err = std::max(compl_err, std::abs((w_hi_[i] - w_[i]) * zu_[i] - mu));
    }
  }
  double prim = 0.0;
  for (int r = 0; r < m_; ++r) {
    if (row_eq_[r]) {
      prim = std::max(prim, std::abs(g_[r] - g_lo_[r]));
      continue;
    }
    prim = std::max(prim, std::abs(g_[r] - s_[r]));
    stat = std::max(stat, std::abs(-lam_[r] - vl_[r] + vu_[r]));
    if (s_lo_[r]) {
      sum_z += vl_[r];
      ++nz;
      compl_err = std::max(compl_err, std::abs((s_[r] - g_lo_[r]) * vl_[r] - mu));
    }
    if (s_hi_[r]) {
      sum_z += vu_[r];
      ++nz;
      compl_err = std::max(compl_err, std::abs((g_hi_[r] - s_[r]) * vu_[r] - mu));
    }
  }
  const double s_d = std::max(kSMax, (sum_l + sum_z) / std::max(1, m_ + nz)) / kSMax;
  const double s_c = std::max(kSMax, sum_z / std::max(1, nz)) / kSMax;
  if (primal) *primal = prim;
  return std::max({stat / s_d, prim, compl_err / s_c});
}

double FastSolver::RowViolation() const {
  double v = 0.0;
  for (int r = 0; r < m_; ++r) {
    if (row_eq_[r])
      v = std::max(v, std::abs(g_[r] - g_lo_[r]));
    else
      v = std::max({v, s_lo_[r] ? g_lo_[r] - g_[r] : 0.0, s_hi_[r] ? g_[r] - g_hi_[r] : 0.0});
  }
  return v;
}

NlpResult FastSolver::Solve(const JumpProblem& problem, const NlpStart& start, bool warm) {
  NlpResult r;
  Solve(problem, start, warm, &r);
  return r;
}

void FastSolver::Solve(const JumpProblem& problem, const NlpStart& start, bool warm,
                       NlpResult* res) {
  wall_start_ = std::chrono::steady_clock::now();
  cpu_start_ms_ = ThreadCpuMs();
  res->iterations = 0;
  res->w.resize(n_);
  res->lambda.resize(m_);
  res->z_lo.resize(n_);
  res->z_hi.resize(n_);
  MaybeExit exit = Initialize(problem, start, warm);
  for (int iter = 0; !exit; ++iter) {
    res->iterations = iter;
    if ((exit = TestConvergence(iter))) break;
    UpdateBarrier();
    if ((exit = FactorizeWithInertiaCorrection())) break;
    if ((exit = ComputeSearchDirection())) break;
    if ((exit = FilterLineSearch(problem))) break;
    AugmentFilter();
    AcceptTrialPoint();
    UpdateMultipliers();
    if (!EvalAt(problem, true)) exit = Exit{NlpResult::Status::kError, "derivatives not finite"};
  }
  Finish(*exit, res);
}

FastSolver::MaybeExit FastSolver::Initialize(const JumpProblem& problem, const NlpStart& start,
                                             bool warm) {
  if (problem.num_variables() != n_ || problem.num_constraints() != m_ ||
      problem.jacobian_nnz() != nnz_j_ || problem.hessian_nnz() != nnz_h_ || problem.knots() != N_)
    return Exit{NlpResult::Status::kError, "problem structure differs from the set-up"};
  if (!start.w) return Exit{NlpResult::Status::kError, "no initial guess"};
  // The bounds of this solve (X_0 = the problem's current start, e.g. a measured one).
  if (const char* bad = LoadBounds(problem)) return Exit{NlpResult::Status::kError, bad};
  if (MaybeExit exit = SetStartingPoint(problem, start, warm)) return exit;
  if (!EvalAt(problem, false))
    return Exit{NlpResult::Status::kError, "derivatives not finite at the initial guess"};

  cpu_limit_ms_ = start.cpu_limit_ms >= 0.0 ? start.cpu_limit_ms : 1e3 * params_.max_cpu_s;
  max_iterations_ = start.max_iterations >= 0
                        ? std::min(start.max_iterations, params_.max_iterations)
                        : params_.max_iterations;
  viol_tol_ = 0.1 * params_.constraint_tolerance;
  mu_min_ = 0.1 * params_.tolerance;
  mu_ = warm ? params_.fast_warm_mu_init : params_.fast_mu_init;
  const double theta0 = Theta(g_.data(), s_.data());
  theta_max_ = 1e4 * std::max(1.0, theta0);
  theta_min_ = 1e-4 * std::max(1.0, theta0);
  filter_size_ = 0;
  delta_w_last_ = 0.0;
  return std::nullopt;
}

FastSolver::MaybeExit FastSolver::SetStartingPoint(const JumpProblem& problem,
                                                   const NlpStart& start, bool warm) {
  const bool use_mult = warm && start.lambda && start.z_lo && start.z_hi;
  const double push = warm ? params_.fast_warm_bound_push : params_.fast_bound_push;
  const double mult_push = warm ? params_.fast_warm_bound_push : 0.0;
  // Primal start pushed into the interior (IPOPT §3.6: p = min(κ₁ max(1, |b|), κ₂ (hi − lo))).
  for (int i = 0; i < n_; ++i) {
    double x = start.w[i];
    if (fixed_[i]) {
      x = w_lo_[i];
    } else {
      const double range = w_hi_[i] - w_lo_[i];
      if (has_lo_[i]) {
        const double pl = std::min(push * std::max(1.0, std::abs(w_lo_[i])), kBoundFrac * range);
        x = std::max(x, w_lo_[i] + pl);
      }
      if (has_hi_[i]) {
        const double pu = std::min(push * std::max(1.0, std::abs(w_hi_[i])), kBoundFrac * range);
        x = std::min(x, w_hi_[i] - pu);
      }
    }
    w_[i] = x;
    zl_[i] = has_lo_[i] ? (use_mult ? std::max(start.z_lo[i], mult_push) : 1.0) : 0.0;
    zu_[i] = has_hi_[i] ? (use_mult ? std::max(start.z_hi[i], mult_push) : 1.0) : 0.0;
  }
  for (int r = 0; r < m_; ++r) lam_[r] = use_mult ? start.lambda[r] : 0.0;
  if (!AllFinite(w_) || !AllFinite(lam_) || !AllFinite(zl_) || !AllFinite(zu_))
    return Exit{NlpResult::Status::kError, "non-finite initial guess"};
  problem.Constraints(w_.data(), g_.data());
  if (!AllFinite(g_))
    return Exit{NlpResult::Status::kError, "constraints not finite at the initial guess"};
  for (int r = 0; r < m_; ++r) {
    if (row_eq_[r]) {
      s_[r] = vl_[r] = vu_[r] = 0.0;
      continue;
    }
    double x = g_[r];
    const double range = g_hi_[r] - g_lo_[r];
    if (s_lo_[r])
      x = std::max(
          x, g_lo_[r] + std::min(push * std::max(1.0, std::abs(g_lo_[r])), kBoundFrac * range));
    if (s_hi_[r])
      x = std::min(
          x, g_hi_[r] - std::min(push * std::max(1.0, std::abs(g_hi_[r])), kBoundFrac * range));
    s_[r] = x;
    vl_[r] = s_lo_[r] ? (use_mult ? std::max(-lam_[r], mult_push) : 1.0) : 0.0;
    vu_[r] = s_hi_[r] ? (use_mult ? std::max(lam_[r], mult_push) : 1.0) : 0.0;
  }
  return std::nullopt;
}

FastSolver::MaybeExit FastSolver::TestConvergence(int iter) const {
  double primal = 0.0;
  if (BarrierError(0.0, &primal) <= params_.tolerance && primal <= viol_tol_)
    return Exit{NlpResult::Status::kConverged, ""};
  if (iter >= max_iterations_) return Exit{NlpResult::Status::kMaxIterations, "iteration limit"};
  if (ThreadCpuMs() - cpu_start_ms_ > cpu_limit_ms_)
    return Exit{NlpResult::Status::kTimeLimit, "CPU-time limit"};
  return std::nullopt;
}

void FastSolver::UpdateBarrier() {
  while (mu_ > mu_min_ && BarrierError(mu_, nullptr) <= kKappaEps * mu_) {
    mu_ = std::max(mu_min_, std::min(kKappaMu * mu_, std::pow(mu_, kThetaMu)));
    filter_size_ = 0;
  }
  tau_ = std::max(kTauMin, 1.0 - mu_);
}

FastSolver::MaybeExit FastSolver::FactorizeWithInertiaCorrection() {
  BuildBlocks();
  double delta_w = 0.0, delta_c = 0.0;
  Factor fac = Factorize(delta_w, delta_c);
  if (fac == Factor::kBorderSingular) {
    delta_c = kDeltaC * std::pow(mu_, kKappaC);
    fac = Factorize(delta_w, delta_c);
  }
  if (fac == Factor::kOk) return std::nullopt;
  delta_w = delta_w_last_ == 0.0 ? kDeltaW0 : std::max(kDeltaWMin, kKappaWMinus * delta_w_last_);
  for (;;) {
    fac = Factorize(delta_w, delta_c);
    if (fac == Factor::kBorderSingular && delta_c == 0.0) {
      delta_c = kDeltaC * std::pow(mu_, kKappaC);
      continue;
    }
    if (fac == Factor::kOk) break;
    delta_w *= delta_w_last_ == 0.0 ? kKappaWPlusBar : kKappaWPlus;
    if (delta_w > kDeltaWMax)
      return Exit{NlpResult::Status::kError, "regularisation cannot fix the inertia"};
  }
  delta_w_last_ = delta_w;
  return std::nullopt;
}

FastSolver::MaybeExit FastSolver::ComputeSearchDirection() {
  Residual(g_.data(), s_.data(), &csoc_);
  ComputeStep(mu_, csoc_, &step_);
  if (!AllFinite(step_.dw) || !AllFinite(step_.dlam))
    return Exit{NlpResult::Status::kError, "Newton step not finite"};
  MaxSteps(step_, &alpha_max_, &alpha_z_);
  return std::nullopt;
}

void FastSolver::MaxSteps(const Step& st, double* ap, double* az) const {
  *ap = 1.0;
  *az = 1.0;
  for (int i = 0; i < n_; ++i) {
    if (has_lo_[i]) {
      FractionToBoundary(w_[i] - w_lo_[i], st.dw[i], tau_, ap);
      FractionToBoundary(zl_[i], st.dzl[i], tau_, az);
    }
    if (has_hi_[i]) {
      FractionToBoundary(w_hi_[i] - w_[i], -st.dw[i], tau_, ap);
      FractionToBoundary(zu_[i], st.dzu[i], tau_, az);
    }
  }
  for (int r = 0; r < m_; ++r) {
    if (s_lo_[r]) {
      FractionToBoundary(s_[r] - g_lo_[r], st.ds[r], tau_, ap);
      FractionToBoundary(vl_[r], st.dvl[r], tau_, az);
    }
    if (s_hi_[r]) {
      FractionToBoundary(g_hi_[r] - s_[r], -st.ds[r], tau_, ap);
      FractionToBoundary(vu_[r], st.dvu[r], tau_, az);
    }
  }
}

FastSolver::MaybeExit FastSolver::FilterLineSearch(const JumpProblem& problem) {
  theta_ = Theta(g_.data(), s_.data());
  phi_ = Phi(f_, w_.data(), s_.data(), mu_);
  dphi_ = BarrierSlope();
  double alpha_min = kGammaTheta;  // §2.3 (23)
  if (dphi_ < 0.0) {
    alpha_min = std::min(kGammaTheta, kGammaPhi * theta_ / -dphi_);
    if (theta_ <= theta_min_)
      alpha_min = std::min(alpha_min, kDelta * std::pow(theta_, kSTheta) / std::pow(-dphi_, kSPhi));
  }
  alpha_min *= kGammaAlpha;
  bool tiny = true;
  for (int i = 0; i < n_; ++i)
    if (std::abs(step_.dw[i]) > 10.0 * kEpsMach * (1.0 + std::abs(w_[i]))) tiny = false;

  soc_taken_ = false;
  switching_ok_ = false;
  alpha_ = alpha_max_;
  alpha_dual_ = alpha_z_;
  double th, ph;
  if (tiny) {  // a step at round-off level is taken as it is
    Trial(problem, step_, alpha_, &th, &ph);
    switching_ok_ = true;
    return std::nullopt;
  }
  for (int ls = 0;; ++ls) {
    const bool finite = Trial(problem, step_, alpha_, &th, &ph);
    if (finite && Acceptable(alpha_, th, ph)) return std::nullopt;
    if (finite && ls == 0 && th >= theta_ && SecondOrderCorrection(problem)) return std::nullopt;
    alpha_ *= 0.5;
    if (alpha_ < alpha_min) return LineSearchStalled();
  }
}

double FastSolver::BarrierSlope() const {
  double dphi = 0.0;
  for (int i = 0; i < n_; ++i) {
    double gi = grad_[i];
    if (has_lo_[i]) gi -= mu_ / (w_[i] - w_lo_[i]);
    if (has_hi_[i]) gi += mu_ / (w_hi_[i] - w_[i]);
    if (!fixed_[i]) dphi += gi * step_.dw[i];
  }
  for (int r = 0; r < m_; ++r) {
    double gs = 0.0;
    if (s_lo_[r]) gs -= mu_ / (s_[r] - g_lo_[r]);
    if (s_hi_[r]) gs += mu_ / (g_hi_[r] - s_[r]);
    dphi += gs * step_.ds[r];
  }
  return dphi;
}

bool FastSolver::Trial(const JumpProblem& problem, const Step& st, double a, double* th,
                       double* ph) {
  for (int i = 0; i < n_; ++i) wt_[i] = w_[i] + a * st.dw[i];
  for (int r = 0; r < m_; ++r) st_[r] = s_[r] + a * st.ds[r];
  problem.Constraints(wt_.data(), gt_.data());
  const double f = problem.Cost(wt_.data());
  *th = Theta(gt_.data(), st_.data());
  *ph = Phi(f, wt_.data(), st_.data(), mu_);
  return std::isfinite(*th) && std::isfinite(*ph);
}

bool FastSolver::InFilter(double th, double ph) const {
  for (int j = 0; j < filter_size_; ++j)
    if (th >= filter_theta_[j] && ph >= filter_phi_[j]) return true;
  return false;
}

bool FastSolver::Acceptable(double a, double th, double ph) {
  if (th > theta_max_ || InFilter(th, ph)) return false;
  const bool switching = dphi_ < 0.0 && theta_ <= theta_min_ &&
                         a * std::pow(-dphi_, kSPhi) > kDelta * std::pow(theta_, kSTheta);
  switching_ok_ = switching;
  if (switching) return ph <= phi_ + kEta * a * dphi_;
  return th <= (1.0 - kGammaTheta) * theta_ || ph <= phi_ - kGammaPhi * theta_;
}

bool FastSolver::SecondOrderCorrection(const JumpProblem& problem) {
  double theta_old = theta_;
  double alpha_soc = alpha_;
  Residual(g_.data(), s_.data(), &csoc_);
  for (int q = 0; q < kMaxSoc; ++q) {
    Residual(gt_.data(), st_.data(), &rl_soc_);
    for (int r = 0; r < m_; ++r) csoc_[r] = alpha_soc * csoc_[r] + rl_soc_[r];
    ComputeStep(mu_, csoc_, &soc_);
    double az;
    MaxSteps(soc_, &alpha_soc, &az);
    double th_soc, ph_soc;
    if (!Trial(problem, soc_, alpha_soc, &th_soc, &ph_soc)) return false;
    if (Acceptable(alpha_, th_soc, ph_soc)) {  // the switching test with the first trial's α
      soc_taken_ = true;
      alpha_ = alpha_soc;
      alpha_dual_ = az;
      return true;
    }
    if (th_soc > kKappaSoc * theta_old) return false;
    theta_old = th_soc;
  }
  return false;
}

FastSolver::Exit FastSolver::LineSearchStalled() const {
  // No restoration phase; a point at IPOPT's "acceptable" level is returned as converged
  // (the planner's independent check still has the last word).
  double prim = 0.0;
  const double err = BarrierError(0.0, &prim);
  if (err <= params_.fast_acceptable_tol && prim <= viol_tol_)
    return {NlpResult::Status::kConverged, ""};
  // Stalled while still clearly violating the rows: local infeasibility (fast_solver.h).
  if (RowViolation() > kInfeasibleViolation)
    return {NlpResult::Status::kInfeasible,
            "locally infeasible: the line search stalled with the constraints violated"};
  return {NlpResult::Status::kError, "line search failed"};
}

void FastSolver::AugmentFilter() {
  if (switching_ok_ || filter_size_ >= static_cast<int>(filter_theta_.size())) return;
  filter_theta_[filter_size_] = (1.0 - kGammaTheta) * theta_;
  filter_phi_[filter_size_] = phi_ - kGammaPhi * theta_;
  ++filter_size_;
}

void FastSolver::AcceptTrialPoint() {
  // wt_, st_, gt_ hold the accepted point (the last trial evaluated).
  std::swap(w_, wt_);
  std::swap(s_, st_);
  std::swap(g_, gt_);
}

void FastSolver::UpdateMultipliers() {
  const Step& d = soc_taken_ ? soc_ : step_;
  for (int r = 0; r < m_; ++r) lam_[r] += alpha_ * d.dlam[r];
  // A bound multiplier after its step, kept within kKappaSigma of μ / (distance to its bound).
  auto safeguarded = [this](double z, double dz, double dist) {
    return std::clamp(z + alpha_dual_ * dz, mu_ / (kKappaSigma * dist), kKappaSigma * mu_ / dist);
  };
  for (int i = 0; i < n_; ++i) {
    if (has_lo_[i]) zl_[i] = safeguarded(zl_[i], d.dzl[i], w_[i] - w_lo_[i]);
    if (has_hi_[i]) zu_[i] = safeguarded(zu_[i], d.dzu[i], w_hi_[i] - w_[i]);
  }
  for (int r = 0; r < m_; ++r) {
    if (s_lo_[r]) vl_[r] = safeguarded(vl_[r], d.dvl[r], s_[r] - g_lo_[r]);
    if (s_hi_[r]) vu_[r] = safeguarded(vu_[r], d.dvu[r], g_hi_[r] - s_[r]);
  }
}

void FastSolver::Finish(const Exit& exit, NlpResult* res) const {
  res->status = exit.status;
  res->message.assign(exit.message);
  std::copy(w_.begin(), w_.end(), res->w.begin());
  std::copy(lam_.begin(), lam_.end(), res->lambda.begin());
  std::copy(zl_.begin(), zl_.end(), res->z_lo.begin());
  std::copy(zu_.begin(), zu_.end(), res->z_hi.begin());
  res->cost = f_;
  res->cpu_ms = ThreadCpuMs() - cpu_start_ms_;
  res->wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - wall_start_)
          .count();
}

}  // namespace bbq
