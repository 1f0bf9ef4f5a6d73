// Reference solver for the QPs of bbq::qp: IPOPT 3.11 (interior point, MUMPS) on
//   minimise ½ zᵀ H z + gᵀ z   subject to   l ≤ C z ≤ u,
// with tight tolerances and no bound relaxation, for tests and `bbq bench mpc`. Not for the
// control loop (it allocates and is ~100× slower).
//
// Header-only on purpose: the real-time library bbq_qp does not link IPOPT. Include it only
// from targets that do (test_qp, bbq, bbq_microbench get PkgConfig::IPOPT through bbq_plan).
#pragma once

#include <Eigen/Core>
#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "bbq/qp/qp_solver.h"

namespace bbq::qp {

struct IpoptQpResult {
  bool solved = false;  // IPOPT reported Solve_Succeeded
  int status = 0;       // Ipopt::ApplicationReturnStatus
  int iterations = 0;
  double objective = 0.0;
  Eigen::VectorXd z;
  // Row multipliers in DenseQpSolver's sign (H z + g = Cᵀ λ: λ_i > 0 at a lower bound); IPOPT's
  // own λ of the Lagrangian f + λᵀ(C z) is −λ.
  Eigen::VectorXd lambda;
};

class IpoptQpReference {
 public:
  // tol: IPOPT's scaled NLP error tolerance (-).
  explicit IpoptQpReference(double tol = 1e-12, int max_iterations = 3000)
      : app_(IpoptApplicationFactory()) {
    Ipopt::OptionsList& o = *app_->Options();
    o.SetIntegerValue("print_level", 0);
    o.SetStringValue("sb", "yes");
    o.SetStringValue("linear_solver", "mumps");
    o.SetNumericValue("tol", tol);
    o.SetNumericValue("constr_viol_tol", tol);
    o.SetNumericValue("dual_inf_tol", tol);
    o.SetNumericValue("compl_inf_tol", tol);
    o.SetNumericValue("acceptable_tol", tol);
    o.SetNumericValue("bound_relax_factor", 0.0);  // constraints hold exactly, as ours
    o.SetStringValue("mu_strategy", "adaptive");
    o.SetStringValue("hessian_constant", "yes");
    o.SetStringValue("jac_c_constant", "yes");
    o.SetStringValue("jac_d_constant", "yes");
    o.SetIntegerValue("max_iter", max_iterations);
    if (app_->Initialize() != Ipopt::Solve_Succeeded) {
      throw std::runtime_error("IpoptQpReference: IPOPT failed to initialise");
    }
  }

  IpoptQpResult Solve(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
                      const Eigen::VectorXd& l, const Eigen::VectorXd& u) {
    Ipopt::SmartPtr<Nlp> nlp = new Nlp(H, g, C, l, u);
    const Ipopt::ApplicationReturnStatus status = app_->OptimizeTNLP(nlp);
    IpoptQpResult result;
    result.status = int(status);
    result.solved = status == Ipopt::Solve_Succeeded;
    result.iterations = nlp->iterations;
    result.objective = nlp->objective;
    result.z = nlp->z;
    result.lambda = -nlp->lambda;
    return result;
  }

 private:
  class Nlp : public Ipopt::TNLP {
   public:
    using Index = Ipopt::Index;
    using Number = Ipopt::Number;
    // IPOPT treats |bound| ≥ 1e19 as infinite (nlp_*_bound_inf).
    static constexpr double kIpoptInf = 2e19;

    Nlp(const Eigen::MatrixXd& H, const Eigen::VectorXd& g, const Eigen::MatrixXd& C,
        const Eigen::VectorXd& l, const Eigen::VectorXd& u)
        : H_(H), g_(g), C_(C), l_(l), u_(u) {
      for (int j = 0; j < C.cols(); ++j)
        for (int i = 0; i < C.rows(); ++i)
          if (C(i, j) != 0.0) jac_.push_back({i, j});
      for (int j = 0; j < H.cols(); ++j)
        for (int i = j; i < H.rows(); ++i)
          if (H(i, j) != 0.0) hess_.push_back({i, j});
    }

    bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h,
                      IndexStyleEnum& style) override {
      n = Index(H_.rows());
      m = Index(C_.rows());
      nnz_jac = Index(jac_.size());
      nnz_h = Index(hess_.size());
      style = C_STYLE;
      return true;
    }
    bool get_bounds_info(Index n, Number* x_l, Number* x_u, Index m, Number* g_l,
                         Number* g_u) override {
      for (Index j = 0; j < n; ++j) {
        x_l[j] = -kIpoptInf;
        x_u[j] = kIpoptInf;
      }
      for (Index i = 0; i < m; ++i) {
        g_l[i] = std::isfinite(l_(i)) ? l_(i) : -kIpoptInf;
        g_u[i] = std::isfinite(u_(i)) ? u_(i) : kIpoptInf;
      }
      return true;
    }
    bool get_starting_point(Index n, bool, Number* x, bool, Number*, Number*, Index, bool,
                            Number*) override {
      for (Index j = 0; j < n; ++j) x[j] = 0.0;
      return true;
    }
    bool eval_f(Index n, const Number* x, bool, Number& f) override {
      const Eigen::Map<const Eigen::VectorXd> zz(x, n);
      f = 0.5 * zz.dot(H_ * zz) + g_.dot(zz);
      return true;
    }
    bool eval_grad_f(Index n, const Number* x, bool, Number* grad) override {
      const Eigen::Map<const Eigen::VectorXd> zz(x, n);
      Eigen::Map<Eigen::VectorXd>(grad, n) = H_ * zz + g_;
      return true;
    }
    bool eval_g(Index n, const Number* x, bool, Index m, Number* c) override {
      const Eigen::Map<const Eigen::VectorXd> zz(x, n);
      Eigen::Map<Eigen::VectorXd>(c, m) = C_ * zz;
      return true;
    }
    bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* row, Index* col,
                    Number* values) override {
      for (size_t k = 0; k < jac_.size(); ++k) {
        if (values == nullptr) {
          row[k] = jac_[k].first;
          col[k] = jac_[k].second;
        } else {
          values[k] = C_(jac_[k].first, jac_[k].second);
        }
      }
      return true;
    }
    bool eval_h(Index, const Number*, bool, Number obj_factor, Index, const Number*, bool, Index,
                Index* row, Index* col, Number* values) override {
      for (size_t k = 0; k < hess_.size(); ++k) {
        if (values == nullptr) {
          row[k] = hess_[k].first;
          col[k] = hess_[k].second;
        } else {
          values[k] = obj_factor * H_(hess_[k].first, hess_[k].second);
        }
      }
      return true;
    }
    void finalize_solution(Ipopt::SolverReturn, Index n, const Number* x, const Number*,
                           const Number*, Index m, const Number*, const Number* lam, Number obj,
                           const Ipopt::IpoptData* ip_data,
                           Ipopt::IpoptCalculatedQuantities*) override {
      z = Eigen::Map<const Eigen::VectorXd>(x, n);
      lambda = Eigen::Map<const Eigen::VectorXd>(lam, m);
      objective = obj;
      iterations = ip_data != nullptr ? ip_data->iter_count() : 0;
    }

    Eigen::VectorXd z, lambda;
    double objective = 0.0;
    int iterations = 0;

   private:
    const Eigen::MatrixXd& H_;
    const Eigen::VectorXd& g_;
    const Eigen::MatrixXd& C_;
    const Eigen::VectorXd& l_;
    const Eigen::VectorXd& u_;
    std::vector<std::pair<int, int>> jac_, hess_;
  };

  Ipopt::SmartPtr<Ipopt::IpoptApplication> app_;
};

// IPOPT behind the QpSolver interface (qp/qp_solver.h): the reference a test or a benchmark
// plugs into the jump MPC in place of DenseQpSolver. Allocates (C is made dense); no warm start
// (IPOPT's interior point starts afresh). Its QpInfo: kSolved if IPOPT succeeded, kMaxIterations
// if it ran out of iterations, else kInfeasible; the residuals are recomputed on the QP as given
// (DenseQpSolver's definitions; the dual one is zero, as an interior point keeps its bound
// multipliers positive); warm_start_additions and active_constraints stay 0.
class IpoptQpSolver final : public QpSolver {
 public:
  explicit IpoptQpSolver(double tol = 1e-10, int max_iterations = 3000)
      : ipopt_(tol, max_iterations) {}

  const char* name() const override { return "ipopt"; }
  QpInfo Solve(const MatrixRef& H, const VectorRef& g, const SparseRows& C, const VectorRef& l,
               const VectorRef& u, bool /*warm_start*/) override {
    const int n = int(H.rows());
    if (H.cols() != n || g.size() != n || C.cols != n || l.size() != C.rows || u.size() != C.rows)
      throw std::invalid_argument("IpoptQpSolver::Solve: inconsistent sizes");
    Eigen::MatrixXd Cd = Eigen::MatrixXd::Zero(C.rows, n);
    for (int i = 0; i < C.rows; ++i)
      for (int k = C.row_start[i]; k < C.row_start[i + 1]; ++k) Cd(i, C.col[k]) = C.value[k];
    const IpoptQpResult r = ipopt_.Solve(H, g, Cd, l, u);
    QpInfo info;
    info.status = r.solved                                              ? QpStatus::kSolved
                  : r.status == int(Ipopt::Maximum_Iterations_Exceeded) ? QpStatus::kMaxIterations
                                                                        : QpStatus::kInfeasible;
    info.iterations = r.iterations;
    z_ = r.z.size() == n ? r.z : Eigen::VectorXd::Zero(n);
    const Eigen::VectorXd lambda =
        r.lambda.size() == C.rows ? r.lambda : Eigen::VectorXd::Zero(C.rows);
    info.objective = 0.5 * z_.dot(H * z_) + g.dot(z_);
    info.stationarity = (H * z_ + g - Cd.transpose() * lambda).lpNorm<Eigen::Infinity>();
    const Eigen::VectorXd cz = Cd * z_;
    for (int i = 0; i < C.rows; ++i) {
      const double below = std::isfinite(l[i]) ? std::max(l[i] - cz[i], 0.0) : 0.0;
      const double above = std::isfinite(u[i]) ? std::max(cz[i] - u[i], 0.0) : 0.0;
      info.primal_infeasibility = std::max({info.primal_infeasibility, below, above});
      const double bound = lambda[i] > 0.0 ? l[i] : u[i];
      if (lambda[i] != 0.0 && std::isfinite(bound))
        info.complementarity =
            std::max(info.complementarity, std::abs(lambda[i]) * std::abs(cz[i] - bound));
    }
    info.kkt_residual = std::max({info.stationarity, info.primal_infeasibility,
                                  info.dual_infeasibility, info.complementarity});
    return info;
  }
  Eigen::Ref<const Eigen::VectorXd> solution() const override { return z_; }

 private:
  IpoptQpReference ipopt_;
  Eigen::VectorXd z_;
};

}  // namespace bbq::qp
