// Dense strictly convex QP solver: Goldfarb–Idnani dual active set, range-space form.
//
// Problem (n variables, m constraint rows):
//   minimise   ½ zᵀ H z + gᵀ z
//   subject to l ≤ C z ≤ u          (row i with l_i = u_i is an equality; ±∞ bounds are skipped)
// H must be symmetric positive definite (only its lower triangle is read by the factorisation,
// the whole of it by the KKT check).
//
// Algorithm (Goldfarb & Idnani 1983, "A numerically stable dual method for solving strictly
// convex quadratic programs"; range-space bookkeeping as in DAQP, Arnström et al. 2022).
// Each two-sided row gives two one-sided constraints nᵀz ≥ b: (c_i, l_i) and (−c_i, −u_i).
//   1. Factorise H = L Lᵀ once; start at the unconstrained minimum z = −H⁻¹ g (dual feasible).
//   2. Add the equality rows (and, on a warm start, the previous active set) as equalities;
//      drop warm-start constraints whose multiplier is negative until the start is dual
//      feasible: z minimises the cost subject to the active constraints with multipliers ≥ 0.
//   3. Repeat: pick the most violated constraint p (violation / ‖c_p‖ > primal_tolerance);
//      step along z ← z + t H⁻¹(n_p − N_A r), with r = M⁻¹ N_Aᵀ H⁻¹ n_p, M = N_Aᵀ H⁻¹ N_A,
//      until p is satisfied (full step: add p) or an active multiplier reaches zero (partial
//      step: drop that constraint, keep p). No violated constraint left: optimal.
//      No step possible (p linearly dependent on the active set and no multiplier to drop):
//      the QP is infeasible.
// Storage is range-space: Y = H⁻¹ N_A (n × q) and the Cholesky factor of the q × q matrix M,
// updated by one column on an add and by a rank-one update on a drop; an iteration costs one
// forward and one backward triangular solve with L (n²) plus O(n q + q²). Constraint rows are
// read as sparse vectors (MPC friction rows have 2–3 nonzeros), so a violation check costs
// O(nnz(C)).
//
// Workspace: everything is allocated in the constructor for at most `max_variables` and
// `max_constraints`; Solve() does not touch the heap (tested in tests/qp).
//
// Residuals reported (absolute, infinity norms, on the QP as given; λ_i > 0 for an active lower
// bound, < 0 for an active upper bound, so that H z + g = Cᵀ λ at a solution):
//   stationarity  ‖H z + g − Cᵀ λ‖∞,   primal  max_i dist(C_i z, [l_i, u_i]),
//   dual          max over inequality sides of (−multiplier)⁺,
//   complementarity  max_i |λ_i| · |C_i z − active bound|.
#pragma once

#include <Eigen/Core>
#include <span>
#include <vector>

#include "bbq/qp/qp_solver.h"
#include "bbq/qp/qp_types.h"

namespace bbq::qp {

class DenseQpSolver final : public QpSolver {
 public:
  // Throws std::invalid_argument unless max_variables ≥ 1 and max_constraints ≥ 0.
  DenseQpSolver(int max_variables, int max_constraints, const QpSettings& settings = {});

  // Solves the QP above; sizes are taken from H (n × n), C (m × n). Throws
  // std::invalid_argument if the sizes are inconsistent or exceed the construction limits
  // (a caller bug); every property of the data itself is reported through the status.
  // With warm_start, the active set of the previous solve (or the one set by
  // SetActiveSetGuess) is the starting guess; rows that no longer fit are ignored.
  QpInfo Solve(const MatrixRef& H, const VectorRef& g, const MatrixRef& C, const VectorRef& l,
               const VectorRef& u, bool warm_start = false);
  // The same with C given as sparse rows (skips the O(m n) scan of a dense C). Also throws
  // std::invalid_argument if the row structure is malformed.
  QpInfo Solve(const MatrixRef& H, const VectorRef& g, const SparseRows& C, const VectorRef& l,
               const VectorRef& u, bool warm_start = false) override;
  const char* name() const override { return "dense_active_set"; }

  // Solution z (size n of the last solve) and row multipliers λ (size m, sign as above).
  Eigen::Ref<const Eigen::VectorXd> solution() const override { return z_.head(n_); }
  Eigen::Ref<const Eigen::VectorXd> multipliers() const { return lambda_.head(m_); }
  // Active inequality sides of the last solve: +(i + 1) for row i at its lower bound,
  // −(i + 1) at its upper bound (equality rows are not listed).
  std::span<const int> active_set() const { return {warm_.data(), size_t(num_warm_)}; }
  // Replaces the warm-start guess (same encoding as active_set()). Throws
  // std::invalid_argument if it is longer than max_constraints.
  void SetActiveSetGuess(std::span<const int> guess);

  const QpSettings& settings() const { return settings_; }
  int max_variables() const { return max_n_; }
  int max_constraints() const { return max_m_; }

 private:
  void Begin(const MatrixRef& H, const VectorRef& g, int m, int c_cols, const VectorRef& l,
             const VectorRef& u);
  // Point rs_/ci_/cv_ at the rows; false if a value is not finite.
  bool ExtractDenseRows(const MatrixRef& C);
  bool UseSparseRows(const SparseRows& C);
  // Row norms and bounds; false (with *status) for NaN bounds or an empty feasible set.
  bool CheckBounds(const VectorRef& l, const VectorRef& u, QpStatus* status);
  QpInfo Run(const MatrixRef& H, const VectorRef& g, const VectorRef& l, const VectorRef& u,
             bool warm_start, bool rows_finite);
  // n_pᵀ v for side (row, sign) and a dense v.
  double RowDot(int row, const double* v) const;
  // v = H⁻¹ n_p (dense, size n_); returns n_pᵀ H⁻¹ n_p.
  double SolveNormal(int row, double sign, double* v);
  // r = M⁻¹ N_Aᵀ y for the current active set; also leaves ℓ = Lm⁻¹ N_Aᵀ y in ell_.
  void MultiplierDirection(const double* y);
  void AppendActive(int row, double sign, bool equality, double multiplier, double delta);
  void DropActive(int k);
  // z, multipliers from scratch for the current active set (after warm-start drops).
  void RecomputeFromActiveSet();
  QpStatus AddForced(int row, double sign, bool equality, bool* added);
  // Multipliers per row, residuals, objective; stores the active set for the next warm start.
  void Finish(const MatrixRef& H, const VectorRef& g, QpInfo* info);

  QpSettings settings_;
  int max_n_, max_m_;
  int n_ = 0, m_ = 0;

  // Factorisation and iterates.
  Eigen::MatrixXd L_;     // max_n × max_n, Cholesky factor of H (lower)
  Eigen::VectorXd z_;     // iterate
  Eigen::VectorXd z0_;    // unconstrained minimiser −H⁻¹ g
  Eigen::VectorXd gbar_;  // L⁻¹ g
  Eigen::MatrixXd Y_;     // max_n × max_n, columns H⁻¹ n_j of the active constraints
  Eigen::MatrixXd Lm_;    // max_n × max_n, Cholesky factor of M = N_Aᵀ H⁻¹ N_A (lower)
  Eigen::VectorXd yp_, dz_, r_, ell_, tmp_;
  Eigen::VectorXd lambda_;  // row multipliers (output)

  // Active set (q entries).
  int q_ = 0;
  std::vector<int> act_row_;
  std::vector<double> act_sign_;  // +1 lower side, −1 upper side
  std::vector<char> act_eq_;      // equality row: never dropped, multiplier of any sign
  std::vector<double> act_u_;     // multipliers (≥ 0 for inequalities)
  std::vector<char> row_active_;  // per row: currently in the active set

  // Constraint rows as sparse vectors (CSR): rs_/ci_/cv_ point at the caller's SparseRows or
  // at own_* (filled from a dense C). Bounds and row norms.
  const int* rs_ = nullptr;
  const int* ci_ = nullptr;
  const double* cv_ = nullptr;
  std::vector<int> own_row_start_, own_col_;
  std::vector<double> own_val_, row_norm_, lo_, hi_;
  std::vector<char> row_eq_;

  // Warm-start guess / last active set.
  std::vector<int> warm_;
  int num_warm_ = 0;
};

}  // namespace bbq::qp
