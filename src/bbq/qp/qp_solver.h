// The interface of a solver of the MPC's QP, so that another solver plugs into the jump MPC
// (control/jump_mpc.h) without the controller changing:
//   minimise   ½ zᵀ H z + gᵀ z   subject to   l ≤ C z ≤ u,
// C given as sparse rows (SparseRows), ±∞ bounds skipped, l_i = u_i an equality. The
// conventions of the status, the residuals and the multipliers' signs are DenseQpSolver's
// (qp/dense_qp_solver.h), which is the real-time implementation; IpoptQpSolver (qp/ipopt_qp.h)
// is the reference.
#pragma once

#include <Eigen/Core>

#include "bbq/qp/qp_types.h"

namespace bbq::qp {

class QpSolver {
 public:
  using MatrixRef = Eigen::Ref<const Eigen::MatrixXd>;
  using VectorRef = Eigen::Ref<const Eigen::VectorXd>;

  virtual ~QpSolver() = default;
  // A short name for logs and benchmarks ("dense_active_set", "ipopt").
  virtual const char* name() const = 0;
  // Solves the QP; sizes from H (n × n) and C (m × n). With warm_start the solver may start
  // from its previous solve (an active set, a point). Throws std::invalid_argument for
  // inconsistent sizes or sizes the solver was not made for (a caller bug); every property of
  // the data itself is reported through the status.
  virtual QpInfo Solve(const MatrixRef& H, const VectorRef& g, const SparseRows& C,
                       const VectorRef& l, const VectorRef& u, bool warm_start) = 0;
  // The last solve's z (size n).
  virtual Eigen::Ref<const Eigen::VectorXd> solution() const = 0;
};

}  // namespace bbq::qp
