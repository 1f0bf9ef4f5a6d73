// The types of a QP solve shared by every QP solver of bbq::qp (qp/qp_solver.h): the sparse
// constraint rows, the status, the settings and what a solve reports.
#pragma once

namespace bbq::qp {

// Constraint rows C (rows × cols) in compressed sparse row form: row i has the entries
// value[k], column col[k], for k in [row_start[i], row_start[i + 1]); columns ascend within a
// row. A view: the arrays stay owned by the caller and must outlive the Solve call.
struct SparseRows {
  int rows = 0, cols = 0;
  const int* row_start = nullptr;  // rows + 1 entries, row_start[0] = 0
  const int* col = nullptr;
  const double* value = nullptr;
};

enum class QpStatus {
  kSolved,         // KKT point found (all constraints within primal_tolerance)
  kMaxIterations,  // iteration limit reached; z is dual feasible but violates constraints
  kInfeasible,     // no z satisfies the constraints (or some l_i > u_i)
  kNotConvex,      // H is not symmetric positive definite (Cholesky failed)
  kInvalidInput,   // NaN or Inf in H, g or C, or NaN in l, u
};
const char* ToString(QpStatus status);

struct QpSettings {
  int max_iterations = 1000;       // active-set changes (adds + drops) per solve
  double primal_tolerance = 1e-9;  // violation / ‖c_i‖ (units of z) accepted as satisfied
  // A constraint whose normal is, in the H⁻¹ metric, within this relative distance of the span
  // of the active normals is treated as linearly dependent (-).
  double dependency_tolerance = 1e-12;
};

struct QpInfo {
  QpStatus status = QpStatus::kInvalidInput;
  int iterations = 0;            // main-loop active-set changes
  int warm_start_additions = 0;  // constraints of the warm-start guess put into the active set
  int active_constraints = 0;    // inequality sides active at the end (equalities not counted)
  double objective = 0.0;        // ½ zᵀ H z + gᵀ z
  double stationarity = 0.0;
  double primal_infeasibility = 0.0;
  double dual_infeasibility = 0.0;
  double complementarity = 0.0;
  double kkt_residual = 0.0;  // max of the four residuals above
};

}  // namespace bbq::qp
