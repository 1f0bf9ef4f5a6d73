#include "bbq/qp/mpc_qp.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace bbq::qp {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kRowsPerFoot = 5;

}  // namespace

MpcQp::MpcQp(int max_horizon) : max_h_(max_horizon) {
  if (max_horizon < 1) {
    throw std::invalid_argument("MpcQp: max_horizon " + std::to_string(max_horizon) +
                                " must be >= 1");
  }
  const int nu = kNu * max_h_;
  const int m = kRowsPerFoot * kFeet * max_h_;
  knots_.resize(max_h_);
  a_sparse_.resize(max_h_);
  for (auto& a : a_sparse_) a.reserve(kNx * kNx);
  P_.resize(max_h_ + 1);
  xf_.resize(max_h_ + 1);
  adj_.resize(max_h_ + 2);
  Hfull_.setZero(nu, nu);
  gfull_.setZero(nu);
  H_.setZero(nu, nu);
  g_.setZero(nu);
  row_start_.assign(m + 1, 0);
  col_.assign(2 * m, 0);  // at most 2 nonzeros per row
  val_.assign(2 * m, 0.0);
  l_.setZero(m);
  u_.setZero(m);
  var_full_.assign(nu, 0);
}

template <class In, class Out>
void MpcQp::ApplyAT(int k, const In& E, Out* out) const {
  // (Aᵀ E)_j = E_j + Σ_i N_ij E_i  with A = I + N.
  *out = E;
  for (const Entry& e : a_sparse_[k]) out->row(e.j) += e.v * E.row(e.i);
}

void MpcQp::Build(const StateVector& x0, int horizon, const Weights& w, double mu, double f_max) {
  if (horizon < 1 || horizon > max_h_) {
    throw std::invalid_argument("MpcQp::Build: horizon " + std::to_string(horizon) +
                                " outside [1, " + std::to_string(max_h_) + "]");
  }
  if (!(mu > 0.0) || !(f_max > 0.0)) {
    throw std::invalid_argument("MpcQp::Build: friction " + std::to_string(mu) + " and f_max " +
                                std::to_string(f_max) + " N must be > 0");
  }
  if ((w.Q.array() < 0.0).any() || (w.Q_terminal.array() < 0.0).any() ||
      (w.W.array() < 0.0).any()) {
    throw std::invalid_argument("MpcQp::Build: weights must be >= 0");
  }
  const int h = horizon;
  h_ = h;
  f_scale_ = f_max;

  // Sparse non-identity part of each A_k.
  for (int k = 0; k < h; ++k) {
    auto& a = a_sparse_[k];
    a.clear();
    const StateMatrix& A = knots_[k].A;
    for (int j = 0; j < kNx; ++j)
      for (int i = 0; i < kNx; ++i) {
        const double v = A(i, j) - (i == j ? 1.0 : 0.0);
        if (v != 0.0) a.push_back({i, j, v});
      }
  }

  // Free response e_k and adjoint a_k (k = 1..h), constant term c.
  xf_[0] = x0;
  for (int k = 0; k < h; ++k) {
    xf_[k + 1] = xf_[k];
    for (const Entry& e : a_sparse_[k]) xf_[k + 1](e.i) += e.v * xf_[k](e.j);
  }
  c_ = 0.0;
  adj_[h + 1].setZero();
  for (int k = h; k >= 1; --k) {
    const StateVector& Qk = k == h ? w.Q_terminal : w.Q;
    const StateVector e = xf_[k] - knots_[k - 1].x_ref;
    StateVector Qe = Qk.cwiseProduct(e);
    if (k == h) Qe += w.terminal_directions * (w.terminal_directions.transpose() * e);
    c_ += e.dot(Qe);
    StateVector at;
    if (k < h) {
      ApplyAT(k, adj_[k + 1], &at);
    } else {
      at.setZero();
    }
    adj_[k] = Qe + at;
  }

  // P_h = Q_h, P_k = Q_k + A_kᵀ P_{k+1} A_k.
  P_[h] = w.Q_terminal.asDiagonal();
  P_[h] += w.terminal_directions * w.terminal_directions.transpose();
  for (int k = h - 1; k >= 1; --k) {
    StateMatrix PA = P_[k + 1];  // P A = P + P N
    for (const Entry& e : a_sparse_[k]) PA.col(e.j) += e.v * P_[k + 1].col(e.i);
    StateMatrix AtPA;
    ApplyAT(k, PA, &AtPA);
    P_[k] = AtPA;
    P_[k].diagonal() += w.Q;
  }

  // Full condensed Hessian and gradient over all 12 h forces.
  for (int j = 0; j < h; ++j) {
    const InputMatrix& Bj = knots_[j].B;
    gfull_.segment<kNu>(kNu * j).noalias() = 2.0 * Bj.transpose() * adj_[j + 1];
    InputMatrix E = P_[j + 1] * Bj;
    Eigen::Matrix<double, kNu, kNu> Hjj = Bj.transpose() * E;
    Hjj.diagonal() += w.W;
    Hfull_.block<kNu, kNu>(kNu * j, kNu * j) = 2.0 * Hjj;
    for (int i = j - 1; i >= 0; --i) {
      InputMatrix En;
      ApplyAT(i + 1, E, &En);
      E = En;
      const Eigen::Matrix<double, kNu, kNu> Hij = 2.0 * (knots_[i].B.transpose() * E);
      Hfull_.block<kNu, kNu>(kNu * i, kNu * j) = Hij;
      Hfull_.block<kNu, kNu>(kNu * j, kNu * i) = Hij.transpose();
    }
  }

  // Keep the forces of the feet in contact, scaled by f_max.
  int n = 0;
  for (int k = 0; k < h; ++k)
    for (int f = 0; f < kFeet; ++f)
      if (knots_[k].contact[f])
        for (int a = 0; a < 3; ++a) var_full_[n++] = kNu * k + 3 * f + a;
  if (n == 0) {
    throw std::invalid_argument("MpcQp::Build: no foot in contact in the horizon");
  }
  n_ = n;
  const double s2 = f_max * f_max;
  for (int b = 0; b < n; ++b) {
    for (int a = 0; a < n; ++a) H_(a, b) = s2 * Hfull_(var_full_[a], var_full_[b]);
    g_(b) = f_max * gfull_(var_full_[b]);
  }

  // Friction pyramid and normal-force rows, 5 per foot (variables x, y, z of the foot).
  m_ = kRowsPerFoot * (n / 3);
  int nnz = 0, row = 0;
  auto add_row = [&](int c0, double v0, int c1, double v1, double lo, double hi) {
    row_start_[row] = nnz;
    col_[nnz] = c0;
    val_[nnz++] = v0;
    if (c1 >= 0) {
      col_[nnz] = c1;
      val_[nnz++] = v1;
    }
    l_(row) = lo;
    u_(row++) = hi;
  };
  for (int foot = 0; foot < n / 3; ++foot) {
    const int v = 3 * foot;
    for (int a = 0; a < 2; ++a) {
      add_row(v + a, 1.0, v + 2, -mu, -kInf, 0.0);  // z_a − μ z_z ≤ 0
      add_row(v + a, 1.0, v + 2, mu, 0.0, kInf);    // z_a + μ z_z ≥ 0
    }
    add_row(v + 2, 1.0, -1, 0.0, 0.0, 1.0);  // 0 ≤ z_z ≤ 1
  }
  row_start_[row] = nnz;
}

Eigen::MatrixXd MpcQp::DenseConstraints() const {
  Eigen::MatrixXd C = Eigen::MatrixXd::Zero(m_, n_);
  for (int i = 0; i < m_; ++i)
    for (int k = row_start_[i]; k < row_start_[i + 1]; ++k) C(i, col_[k]) = val_[k];
  return C;
}

MpcQp::InputVector MpcQp::Force(const Eigen::Ref<const Eigen::VectorXd>& z, int k) const {
  InputVector u = InputVector::Zero();
  for (int a = 0; a < n_; ++a) {
    const int fi = var_full_[a];
    if (fi / kNu == k) u(fi % kNu) = f_scale_ * z(a);
  }
  return u;
}

double MpcQp::StageCost(const Eigen::Ref<const Eigen::VectorXd>& z, const StateVector& x0,
                        const Weights& w) const {
  StateVector x = x0;
  double J = 0.0;
  for (int k = 0; k < h_; ++k) {
    const InputVector u = Force(z, k);
    J += u.dot(w.W.cwiseProduct(u));
    x = (knots_[k].A * x + knots_[k].B * u).eval();
    const StateVector e = x - knots_[k].x_ref;
    J += e.dot((k + 1 == h_ ? w.Q_terminal : w.Q).cwiseProduct(e));
    if (k + 1 == h_) J += (w.terminal_directions.transpose() * e).squaredNorm();
  }
  return J;
}

}  // namespace bbq::qp
