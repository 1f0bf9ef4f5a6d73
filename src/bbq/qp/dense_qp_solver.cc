#include "bbq/qp/dense_qp_solver.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace bbq::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// H is declared numerically singular when its Cholesky pivots spread by more than this
// (squared pivot ratio, i.e. roughly 1 / condition number of the diagonal scaling), -.
constexpr double kMinPivotRatio = 1e-14;

}  // namespace

const char* ToString(QpStatus status) {
  switch (status) {
    case QpStatus::kSolved:
      return "solved";
    case QpStatus::kMaxIterations:
      return "max_iterations";
    case QpStatus::kInfeasible:
      return "infeasible";
    case QpStatus::kNotConvex:
      return "not_convex";
    case QpStatus::kInvalidInput:
      return "invalid_input";
  }
  return "unknown";
}

DenseQpSolver::DenseQpSolver(int max_variables, int max_constraints, const QpSettings& settings)
    : settings_(settings), max_n_(max_variables), max_m_(max_constraints) {
  if (max_variables < 1 || max_constraints < 0) {
    throw std::invalid_argument("DenseQpSolver: max_variables " + std::to_string(max_variables) +
                                " must be >= 1 and max_constraints " +
                                std::to_string(max_constraints) + " >= 0");
  }
  const int n = max_n_, m = max_m_;
  // At most n linearly independent constraints can be active at once.
  const int qmax = n;
  L_.setZero(n, n);
  z_.setZero(n);
  z0_.setZero(n);
  gbar_.setZero(n);
  Y_.setZero(n, qmax);
  Lm_.setZero(qmax, qmax);
  yp_.setZero(n);
  dz_.setZero(n);
  r_.setZero(qmax);
  ell_.setZero(qmax);
  tmp_.setZero(std::max(n, qmax));
  lambda_.setZero(m);
  act_row_.assign(qmax, 0);
  act_sign_.assign(qmax, 0.0);
  act_eq_.assign(qmax, 0);
  act_u_.assign(qmax, 0.0);
  row_active_.assign(m, 0);
  own_row_start_.assign(m + 1, 0);
  own_col_.assign(size_t(m) * n, 0);
  own_val_.assign(size_t(m) * n, 0.0);
  row_norm_.assign(m, 0.0);
  lo_.assign(m, 0.0);
  hi_.assign(m, 0.0);
  row_eq_.assign(m, 0);
  warm_.assign(m, 0);
}

void DenseQpSolver::SetActiveSetGuess(std::span<const int> guess) {
  if (int(guess.size()) > max_m_) {
    throw std::invalid_argument(
        "DenseQpSolver::SetActiveSetGuess: " + std::to_string(guess.size()) + " entries, at most " +
        std::to_string(max_m_));
  }
  std::copy(guess.begin(), guess.end(), warm_.begin());
  num_warm_ = int(guess.size());
}

bool DenseQpSolver::ExtractDenseRows(const MatrixRef& C) {
  const int n = n_, m = m_;
  // Count nonzeros per row (C is column-major: walk it column by column).
  std::fill(own_row_start_.begin(), own_row_start_.begin() + m + 1, 0);
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      const double c = C(i, j);
      if (!std::isfinite(c)) return false;
      if (c != 0.0) ++own_row_start_[i + 1];
    }
  }
  for (int i = 0; i < m; ++i) own_row_start_[i + 1] += own_row_start_[i];
  // Fill (columns ascend within a row); own_row_start_[i] serves as the fill cursor of row i
  // and is shifted back afterwards.
  for (int j = 0; j < n; ++j) {
    for (int i = 0; i < m; ++i) {
      const double c = C(i, j);
      if (c != 0.0) {
        const int k = own_row_start_[i]++;
        own_col_[k] = j;
        own_val_[k] = c;
      }
    }
  }
  for (int i = m; i > 0; --i) own_row_start_[i] = own_row_start_[i - 1];
  own_row_start_[0] = 0;
  rs_ = own_row_start_.data();
  ci_ = own_col_.data();
  cv_ = own_val_.data();
  return true;
}

bool DenseQpSolver::UseSparseRows(const SparseRows& C) {
  const int n = n_, m = m_;
  if (m == 0) {
    own_row_start_[0] = 0;
    rs_ = own_row_start_.data();
    return true;
  }
  if (C.row_start == nullptr || (C.row_start[m] > 0 && (C.col == nullptr || C.value == nullptr)) ||
      C.row_start[0] != 0) {
    throw std::invalid_argument("DenseQpSolver::Solve: SparseRows without arrays");
  }
  for (int i = 0; i < m; ++i) {
    const int k0 = C.row_start[i], k1 = C.row_start[i + 1];
    if (k1 < k0) {
      throw std::invalid_argument("DenseQpSolver::Solve: SparseRows row_start decreases at row " +
                                  std::to_string(i));
    }
    for (int k = k0; k < k1; ++k) {
      if (C.col[k] < 0 || C.col[k] >= n || (k > k0 && C.col[k] <= C.col[k - 1])) {
        throw std::invalid_argument("DenseQpSolver::Solve: SparseRows row " + std::to_string(i) +
                                    ": column indices must ascend within [0, " + std::to_string(n) +
                                    ")");
      }
    }
  }
  rs_ = C.row_start;
  ci_ = C.col;
  cv_ = C.value;
  for (int k = 0; k < rs_[m]; ++k)
    if (!std::isfinite(cv_[k])) return false;
  return true;
}

bool DenseQpSolver::CheckBounds(const VectorRef& l, const VectorRef& u, QpStatus* status) {
  for (int i = 0; i < m_; ++i) {
    double norm2 = 0.0;
    for (int k = rs_[i]; k < rs_[i + 1]; ++k) norm2 += cv_[k] * cv_[k];
    row_norm_[i] = std::sqrt(norm2);
    const double lo = l(i), hi = u(i);
    if (std::isnan(lo) || std::isnan(hi)) {
      *status = QpStatus::kInvalidInput;
      return false;
    }
    if (lo > hi || lo == kInf || hi == -kInf) {
      *status = QpStatus::kInfeasible;
      return false;
    }
    lo_[i] = lo;
    hi_[i] = hi;
    row_eq_[i] = (lo == hi);
    if (row_norm_[i] == 0.0) {
      // 0 ≤ ... ≤ 0 rows: feasible iff the bounds contain 0; never active.
      if (lo > settings_.primal_tolerance || hi < -settings_.primal_tolerance) {
        *status = QpStatus::kInfeasible;
        return false;
      }
      row_eq_[i] = 0;
    }
  }
  return true;
}

double DenseQpSolver::RowDot(int row, const double* v) const {
  double s = 0.0;
  for (int k = rs_[row]; k < rs_[row + 1]; ++k) s += cv_[k] * v[ci_[k]];
  return s;
}

double DenseQpSolver::SolveNormal(int row, double sign, double* v) {
  const int n = n_;
  Eigen::Map<Eigen::VectorXd> w(v, n);
  w.setZero();
  const int k0 = rs_[row], k1 = rs_[row + 1];
  for (int k = k0; k < k1; ++k) w(ci_[k]) = sign * cv_[k];
  // L is lower triangular, so L⁻¹ n is zero above the first nonzero of n.
  const int i0 = ci_[k0];
  const int len = n - i0;
  L_.block(i0, i0, len, len).triangularView<Eigen::Lower>().solveInPlace(w.segment(i0, len));
  const double n_dot = w.segment(i0, len).squaredNorm();
  L_.topLeftCorner(n, n).triangularView<Eigen::Lower>().adjoint().solveInPlace(w);
  return n_dot;
}

void DenseQpSolver::MultiplierDirection(const double* y) {
  const int q = q_;
  for (int j = 0; j < q; ++j) ell_(j) = act_sign_[j] * RowDot(act_row_[j], y);
  if (q == 0) return;
  auto Lm = Lm_.topLeftCorner(q, q);
  Lm.triangularView<Eigen::Lower>().solveInPlace(ell_.head(q));
  r_.head(q) = ell_.head(q);
  Lm.triangularView<Eigen::Lower>().adjoint().solveInPlace(r_.head(q));
}

void DenseQpSolver::AppendActive(int row, double sign, bool equality, double multiplier,
                                 double delta) {
  const int q = q_;
  Y_.col(q).head(n_) = yp_.head(n_);
  Lm_.row(q).head(q) = ell_.head(q).transpose();
  Lm_(q, q) = std::sqrt(delta);
  act_row_[q] = row;
  act_sign_[q] = sign;
  act_eq_[q] = equality;
  act_u_[q] = multiplier;
  row_active_[row] = 1;
  ++q_;
}

void DenseQpSolver::DropActive(int k) {
  const int q = q_, n = n_;
  row_active_[act_row_[k]] = 0;
  for (int j = k; j < q - 1; ++j) {
    Y_.col(j).head(n) = Y_.col(j + 1).head(n);
    act_row_[j] = act_row_[j + 1];
    act_sign_[j] = act_sign_[j + 1];
    act_eq_[j] = act_eq_[j + 1];
    act_u_[j] = act_u_[j + 1];
  }
  // Delete row and column k of the Cholesky factor of M: the rows below k lose column k and
  // move up; the trailing block T then satisfies T' T'ᵀ = T Tᵀ + x xᵀ with x the deleted
  // column below the diagonal (a rank-one Cholesky update).
  const int p = q - 1 - k;
  for (int i = 0; i < p; ++i) tmp_(i) = Lm_(k + 1 + i, k);
  for (int i = k + 1; i < q; ++i) {
    for (int j = 0; j < k; ++j) Lm_(i - 1, j) = Lm_(i, j);
    for (int j = k + 1; j <= i; ++j) Lm_(i - 1, j - 1) = Lm_(i, j);
  }
  for (int j = 0; j < p; ++j) {
    const int jj = k + j;
    const double d = Lm_(jj, jj);
    const double rr = std::hypot(d, tmp_(j));
    const double c = rr / d, s = tmp_(j) / d;
    Lm_(jj, jj) = rr;
    for (int i = j + 1; i < p; ++i) {
      const int ii = k + i;
      Lm_(ii, jj) = (Lm_(ii, jj) + s * tmp_(i)) / c;
      tmp_(i) = c * tmp_(i) - s * Lm_(ii, jj);
    }
  }
  --q_;
}

void DenseQpSolver::RecomputeFromActiveSet() {
  // KKT of min ½zᵀHz + gᵀz s.t. N_Aᵀ z = b_A:  z = z0 + H⁻¹ N_A u,  M u = b_A − N_Aᵀ z0.
  const int q = q_, n = n_;
  for (int j = 0; j < q; ++j) {
    const int row = act_row_[j];
    const double b = act_sign_[j] > 0 ? lo_[row] : -hi_[row];
    act_u_[j] = b - act_sign_[j] * RowDot(row, z0_.data());
  }
  Eigen::Map<Eigen::VectorXd> u(act_u_.data(), q);
  auto Lm = Lm_.topLeftCorner(q, q);
  Lm.triangularView<Eigen::Lower>().solveInPlace(u);
  Lm.triangularView<Eigen::Lower>().adjoint().solveInPlace(u);
  z_.head(n) = z0_.head(n);
  z_.head(n).noalias() += Y_.topLeftCorner(n, q) * u;
}

QpStatus DenseQpSolver::AddForced(int row, double sign, bool equality, bool* added) {
  const int n = n_, q = q_;
  *added = false;
  const double n_dot = SolveNormal(row, sign, yp_.data());
  MultiplierDirection(yp_.data());
  const double delta = n_dot - ell_.head(q).squaredNorm();
  const double b = sign > 0 ? lo_[row] : -hi_[row];
  const double s = sign * RowDot(row, z_.data()) - b;
  // (q = n: the active normals span everything; only rounding could make delta look > 0.)
  if (!(delta > settings_.dependency_tolerance * n_dot) || q == n) {
    // Dependent on the active set: an equality must already hold, a guess is skipped.
    if (equality && std::abs(s) > settings_.primal_tolerance * row_norm_[row]) {
      return QpStatus::kInfeasible;
    }
    return QpStatus::kSolved;
  }
  dz_.head(n) = yp_.head(n);
  dz_.head(n).noalias() -= Y_.topLeftCorner(n, q) * r_.head(q);
  const double t = -s / delta;
  z_.head(n) += t * dz_.head(n);
  for (int j = 0; j < q; ++j) act_u_[j] -= t * r_(j);
  AppendActive(row, sign, equality, t, delta);
  *added = true;
  return QpStatus::kSolved;
}

void DenseQpSolver::Begin(const MatrixRef& H, const VectorRef& g, int m, int c_cols,
                          const VectorRef& l, const VectorRef& u) {
  const int n = int(H.rows());
  if (H.cols() != n || g.size() != n || (m > 0 && c_cols != n) || l.size() != m || u.size() != m ||
      n < 1 || n > max_n_ || m > max_m_ || m < 0) {
    throw std::invalid_argument("DenseQpSolver::Solve: sizes H " + std::to_string(H.rows()) + "x" +
                                std::to_string(H.cols()) + ", g " + std::to_string(g.size()) +
                                ", C " + std::to_string(m) + "x" + std::to_string(c_cols) + ", l " +
                                std::to_string(l.size()) + ", u " + std::to_string(u.size()) +
                                " (limits n <= " + std::to_string(max_n_) +
                                ", m <= " + std::to_string(max_m_) + ")");
  }
  n_ = n;
  m_ = m;
}

QpInfo DenseQpSolver::Solve(const MatrixRef& H, const VectorRef& g, const MatrixRef& C,
                            const VectorRef& l, const VectorRef& u, bool warm_start) {
  Begin(H, g, int(C.rows()), int(C.cols()), l, u);
  const bool finite = ExtractDenseRows(C);
  return Run(H, g, l, u, warm_start, finite);
}

QpInfo DenseQpSolver::Solve(const MatrixRef& H, const VectorRef& g, const SparseRows& C,
                            const VectorRef& l, const VectorRef& u, bool warm_start) {
  Begin(H, g, C.rows, C.cols, l, u);
  const bool finite = UseSparseRows(C);
  return Run(H, g, l, u, warm_start, finite);
}

QpInfo DenseQpSolver::Run(const MatrixRef& H, const VectorRef& g, const VectorRef& l,
                          const VectorRef& u, bool warm_start, bool rows_finite) {
  const int n = n_, m = m_;
  q_ = 0;
  QpInfo info;
  z_.head(n).setZero();
  lambda_.head(m).setZero();
  std::fill(row_active_.begin(), row_active_.begin() + m, 0);
  auto fail = [&](QpStatus status) {
    info.status = status;
    info.kkt_residual = info.stationarity = info.primal_infeasibility = kInf;
    return info;
  };

  if (!rows_finite || !H.allFinite() || !g.allFinite()) return fail(QpStatus::kInvalidInput);
  QpStatus row_status = QpStatus::kSolved;
  if (!CheckBounds(l, u, &row_status)) return fail(row_status);

  // 1. H = L Lᵀ, unconstrained minimum.
  auto L = L_.topLeftCorner(n, n);
  L = H;
  {
    Eigen::LLT<Eigen::Ref<Eigen::MatrixXd>, Eigen::Lower> llt(L);
    if (llt.info() != Eigen::Success) return fail(QpStatus::kNotConvex);
  }
  const double dmax = L.diagonal().cwiseAbs().maxCoeff();
  const double dmin = L.diagonal().cwiseAbs().minCoeff();
  if (!(dmin * dmin > kMinPivotRatio * dmax * dmax)) return fail(QpStatus::kNotConvex);
  gbar_.head(n) = g;
  L.triangularView<Eigen::Lower>().solveInPlace(gbar_.head(n));
  z0_.head(n) = -gbar_.head(n);
  L.triangularView<Eigen::Lower>().adjoint().solveInPlace(z0_.head(n));
  z_.head(n) = z0_.head(n);

  // 2. Equalities, then the warm-start guess, as equalities.
  bool added = false;
  for (int i = 0; i < m; ++i) {
    if (!row_eq_[i]) continue;
    if (AddForced(i, 1.0, true, &added) == QpStatus::kInfeasible) {
      info.status = QpStatus::kInfeasible;
      Finish(H, g, &info);
      return info;
    }
  }
  if (warm_start) {
    for (int k = 0; k < num_warm_; ++k) {
      const int e = warm_[k];
      const int row = std::abs(e) - 1;
      const double sign = e > 0 ? 1.0 : -1.0;
      if (row >= m || row_active_[row] || row_eq_[row] || row_norm_[row] == 0.0) continue;
      if ((sign > 0 ? lo_[row] : hi_[row]) == sign * -kInf) continue;
      AddForced(row, sign, false, &added);
      info.warm_start_additions += added;
    }
    // Make the start dual feasible: drop the most negative inequality multiplier, re-solve.
    for (;;) {
      int worst = -1;
      double most_negative = 0.0;
      for (int j = 0; j < q_; ++j) {
        if (!act_eq_[j] && act_u_[j] < most_negative) {
          most_negative = act_u_[j];
          worst = j;
        }
      }
      if (worst < 0) break;
      DropActive(worst);
      RecomputeFromActiveSet();
    }
  }

  // 3. Dual active-set iterations.
  info.status = QpStatus::kSolved;
  for (;;) {
    int p = -1;
    double psign = 0.0, worst = settings_.primal_tolerance;
    for (int i = 0; i < m; ++i) {
      if (row_active_[i] || row_norm_[i] == 0.0) continue;
      const double s = RowDot(i, z_.data());
      const double below = (lo_[i] - s) / row_norm_[i];
      const double above = (s - hi_[i]) / row_norm_[i];
      if (below > worst) {
        worst = below;
        p = i;
        psign = 1.0;
      }
      if (above > worst) {
        worst = above;
        p = i;
        psign = -1.0;
      }
    }
    if (p < 0) break;
    if (info.iterations >= settings_.max_iterations) {
      info.status = QpStatus::kMaxIterations;
      break;
    }
    const double n_dot = SolveNormal(p, psign, yp_.data());
    const double bp = psign > 0 ? lo_[p] : -hi_[p];
    double up = 0.0;  // multiplier of p while it is being added
    bool done = false;
    while (!done) {
      if (info.iterations >= settings_.max_iterations) {
        info.status = QpStatus::kMaxIterations;
        break;
      }
      const int q = q_;
      MultiplierDirection(yp_.data());
      const double delta = n_dot - ell_.head(q).squaredNorm();
      // Partial step: largest t keeping the active inequality multipliers ≥ 0.
      double t1 = kInf;
      int block = -1;
      for (int j = 0; j < q; ++j) {
        if (act_eq_[j] || !(r_(j) > 0.0)) continue;
        const double ratio = std::max(act_u_[j], 0.0) / r_(j);
        if (ratio < t1) {
          t1 = ratio;
          block = j;
        }
      }
      // Full step: makes p active.
      const double sp = psign * RowDot(p, z_.data()) - bp;
      const bool independent = delta > settings_.dependency_tolerance * n_dot && q < n_;
      const double t2 = independent ? -sp / delta : kInf;
      const double t = std::min(t1, t2);
      if (t == kInf) {
        info.status = QpStatus::kInfeasible;
        break;
      }
      ++info.iterations;
      if (independent) {
        dz_.head(n_) = yp_.head(n_);
        dz_.head(n_).noalias() -= Y_.topLeftCorner(n_, q) * r_.head(q);
        z_.head(n_) += t * dz_.head(n_);
      }
      for (int j = 0; j < q; ++j) act_u_[j] -= t * r_(j);
      up += t;
      if (independent && t2 <= t1) {
        AppendActive(p, psign, false, up, delta);
        done = true;
      } else {
        DropActive(block);
      }
    }
    if (info.status != QpStatus::kSolved) break;
  }
  Finish(H, g, &info);
  return info;
}

void DenseQpSolver::Finish(const MatrixRef& H, const VectorRef& g, QpInfo* info) {
  const int n = n_, m = m_;
  lambda_.head(m).setZero();
  info->active_constraints = 0;
  info->dual_infeasibility = 0.0;
  for (int j = 0; j < q_; ++j) {
    lambda_(act_row_[j]) += act_sign_[j] * act_u_[j];
    if (!act_eq_[j]) {
      ++info->active_constraints;
      info->dual_infeasibility = std::max(info->dual_infeasibility, -act_u_[j]);
    }
  }
  // Stationarity: H z + g − Cᵀ λ.
  auto hz = tmp_.head(n);
  hz.noalias() = H * z_.head(n);
  info->objective = 0.5 * z_.head(n).dot(hz) + g.dot(z_.head(n));
  hz += g;
  for (int i = 0; i < m; ++i) {
    const double li = lambda_(i);
    if (li == 0.0) continue;
    for (int k = rs_[i]; k < rs_[i + 1]; ++k) hz(ci_[k]) -= li * cv_[k];
  }
  info->stationarity = hz.cwiseAbs().maxCoeff();
  info->primal_infeasibility = 0.0;
  info->complementarity = 0.0;
  for (int i = 0; i < m; ++i) {
    const double s = RowDot(i, z_.data());
    info->primal_infeasibility = std::max({info->primal_infeasibility, lo_[i] - s, s - hi_[i]});
    const double li = lambda_(i);
    if (li > 0.0)
      info->complementarity = std::max(info->complementarity, li * std::abs(s - lo_[i]));
    if (li < 0.0)
      info->complementarity = std::max(info->complementarity, -li * std::abs(s - hi_[i]));
  }
  info->kkt_residual = std::max({info->stationarity, info->primal_infeasibility,
                                 info->dual_infeasibility, info->complementarity});
  if (info->status == QpStatus::kSolved || info->status == QpStatus::kMaxIterations) {
    num_warm_ = 0;
    for (int j = 0; j < q_; ++j) {
      if (act_eq_[j]) continue;
      warm_[num_warm_++] = act_sign_[j] > 0 ? act_row_[j] + 1 : -(act_row_[j] + 1);
    }
  }
}

}  // namespace bbq::qp
