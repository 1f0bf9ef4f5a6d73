// Condensed QP of the convex MPC on the 3D single-rigid-body model (model/srbm3d.h).
//
// Horizon of h knots; knot k (0 ≤ k < h) is the interval [t_k, t_k+1] (its own dt, folded into
// A_k, B_k by the caller):
//   x_{k+1} = A_k x_k + B_k u_k,     x ∈ R^13 = [Θ, p, ω, ṗ, g],  u_k ∈ R^12 = [f_FR .. f_RL]
// (forces in W, N, ground on robot), x_0 given. Cost
//   J = Σ_{k=1}^{h} (x_k − r_k)ᵀ Q_k (x_k − r_k) + Σ_{k=0}^{h−1} u_kᵀ W u_k,
// Q_k = diag(Q) for k < h and Q_h = diag(Q_p) + S Sᵀ (terminal, Q_p ≥ Q; S: optional
// directions whose errors are weighted on their own, e.g. the landing's gradients) for k = h;
// r_{k+1} is knot k's
// x_ref. Constraints, per knot and foot i in contact during the knot (μ friction coefficient):
//   |f_x| ≤ μ f_z,  |f_y| ≤ μ f_z  (friction pyramid),  0 ≤ f_z ≤ f_max;
// a foot not in contact has f = 0, and its three forces are removed from the QP.
//
// Condensing: x_k = Φ_k x_0 + Σ_{j<k} Φ(k, j+1) B_j u_j with Φ(k, j) = A_{k−1} ⋯ A_j, so J is a
// quadratic in the stacked inputs U, J = ½ Uᵀ H̃ U + g̃ᵀ U + c, computed in O(h²) by backward
// recursions (no 13h × 12h prediction matrix is formed):
//   free response e_k = Φ_k x_0 − r_k;   adjoint a_h = Q_h e_h,  a_k = Q_k e_k + A_kᵀ a_{k+1};
//   P_h = Q_h,  P_k = Q_k + A_kᵀ P_{k+1} A_k;
//   g̃_j = 2 B_jᵀ a_{j+1};   H̃_jj = 2 (B_jᵀ P_{j+1} B_j + W);
//   H̃_ij = 2 B_iᵀ A_{i+1}ᵀ ⋯ A_jᵀ P_{j+1} B_j  (i < j, one Aᵀ product per block).
// A_k is applied as I + (its sparse non-identity part), which is ~15 entries for the SRBM.
// QP variables are the forces of the feet in contact scaled by 1 / f_max (z = f / f_max, so
// the normal-force bound is 0 ≤ z_z ≤ 1 and the QP data are O(1)); rows per foot:
//   z_x − μ z_z ≤ 0,  z_x + μ z_z ≥ 0,  z_y − μ z_z ≤ 0,  z_y + μ z_z ≥ 0,  0 ≤ z_z ≤ 1.
// The QP (½ zᵀ H z + gᵀ z, l ≤ C z ≤ u, C as sparse rows) is what DenseQpSolver takes;
// J = ½ zᵀHz + gᵀz + c.
//
// Workspace: everything is sized in the constructor for max_horizon; Build() does not allocate.
#pragma once

#include <Eigen/Core>
#include <array>
#include <vector>

#include "bbq/qp/dense_qp_solver.h"

namespace bbq::qp {

class MpcQp {
 public:
  static constexpr int kNx = 13;
  static constexpr int kNu = 12;
  static constexpr int kFeet = 4;
  using StateVector = Eigen::Matrix<double, kNx, 1>;
  using InputVector = Eigen::Matrix<double, kNu, 1>;
  using StateMatrix = Eigen::Matrix<double, kNx, kNx>;
  using InputMatrix = Eigen::Matrix<double, kNx, kNu>;

  struct Knot {
    StateMatrix A = StateMatrix::Identity();  // x_{k+1} = A x_k + B u_k
    InputMatrix B = InputMatrix::Zero();
    StateVector x_ref = StateVector::Zero();  // reference for x_{k+1}
    std::array<bool, kFeet> contact = {true, true, true, true};
  };

  struct Weights {
    StateVector Q = StateVector::Ones();           // diag, states x_1 .. x_{h−1}
    StateVector Q_terminal = StateVector::Ones();  // diag, x_h (Q_p)
    // S of Q_h = diag(Q_p) + S Sᵀ: directions whose errors are weighted on their own.
    Eigen::Matrix<double, kNx, 2> terminal_directions = Eigen::Matrix<double, kNx, 2>::Zero();
    InputVector W = InputVector::Constant(1e-6);   // diag, 1/N² in the units of Q
  };

  // Throws std::invalid_argument unless max_horizon ≥ 1.
  explicit MpcQp(int max_horizon);

  int max_horizon() const { return max_h_; }
  // Knot k's data, 0 ≤ k < max_horizon (not range-checked in release builds).
  Knot& knot(int k) { return knots_[k]; }
  const Knot& knot(int k) const { return knots_[k]; }

  // Builds the QP for knots 0 .. horizon−1 from x_0. Throws std::invalid_argument for
  // horizon ∉ [1, max_horizon], μ ≤ 0, f_max ≤ 0, negative weights, or no foot in contact
  // at any knot (no variable left).
  void Build(const StateVector& x0, int horizon, const Weights& weights, double mu, double f_max);

  int horizon() const { return h_; }
  int num_variables() const { return n_; }
  int num_constraints() const { return m_; }
  Eigen::Ref<const Eigen::MatrixXd> H() const { return H_.topLeftCorner(n_, n_); }
  Eigen::Ref<const Eigen::VectorXd> g() const { return g_.head(n_); }
  // C as sparse rows (a view into this object, valid until the next Build).
  SparseRows constraints() const { return {m_, n_, row_start_.data(), col_.data(), val_.data()}; }
  // C as a dense matrix (allocates: for tests and the reference solver).
  Eigen::MatrixXd DenseConstraints() const;
  Eigen::Ref<const Eigen::VectorXd> lower() const { return l_.head(m_); }
  Eigen::Ref<const Eigen::VectorXd> upper() const { return u_.head(m_); }
  double constant() const { return c_; }           // c of J = ½ zᵀHz + gᵀz + c
  double force_scale() const { return f_scale_; }  // N per unit of z (= f_max)

  // u_k in N (12, FR FL RR RL, zero for feet not in contact) from a QP solution z.
  InputVector Force(const Eigen::Ref<const Eigen::VectorXd>& z, int k) const;
  // J evaluated directly from the stage-wise form (rolls the dynamics out), for tests.
  double StageCost(const Eigen::Ref<const Eigen::VectorXd>& z, const StateVector& x0,
                   const Weights& weights) const;

 private:
  struct Entry {
    int i, j;
    double v;
  };
  // out = A_kᵀ E for a 13 × c block E (out, E distinct).
  template <class In, class Out>
  void ApplyAT(int k, const In& E, Out* out) const;

  int max_h_;
  int h_ = 0, n_ = 0, m_ = 0;
  double c_ = 0.0, f_scale_ = 1.0;
  std::vector<Knot> knots_;
  std::vector<std::vector<Entry>> a_sparse_;  // A_k − I, nonzeros (capacity 169 each)
  std::vector<StateMatrix> P_;                // P_1 .. P_h (index k)
  std::vector<StateVector> xf_, adj_;
  Eigen::MatrixXd Hfull_;  // 12h × 12h, all forces
  Eigen::VectorXd gfull_;
  Eigen::MatrixXd H_;
  Eigen::VectorXd g_, l_, u_;
  std::vector<int> row_start_, col_;  // C in CSR form
  std::vector<double> val_;
  std::vector<int> var_full_;  // QP variable → index 12 k + 3 foot + axis
};

}  // namespace bbq::qp
