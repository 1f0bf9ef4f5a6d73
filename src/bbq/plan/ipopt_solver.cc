#include "bbq/plan/ipopt_solver.h"

#include <IpIpoptApplication.hpp>
#include <IpIpoptData.hpp>
#include <IpTNLP.hpp>
#include <algorithm>
#include <chrono>
#include <cstdlib>

#include "bbq/model/cpu_clock.h"

namespace bbq {
namespace {

using Ipopt::Index;

using Ipopt::Number;

// The TNLP view of a JumpProblem. Holds pointers only; the result buffers are sized once.
class JumpTnlp : public Ipopt::TNLP {
 public:
  const JumpProblem* problem = nullptr;
  NlpStart start;
  NlpResult* result = nullptr;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac_g, Index& nnz_h_lag,
                    IndexStyleEnum& index_style) override {
    n = problem->num_variables();
    m = problem->num_constraints();
    nnz_jac_g = problem->jacobian_nnz();
    nnz_h_lag = problem->hessian_nnz();
    index_style = C_STYLE;
    return true;
  }
  bool get_bounds_info(Index, Number* x_l, Number* x_u, Index, Number* g_l, Number* g_u) override {
    problem->Bounds(x_l, x_u, g_l, g_u);
    return true;
  }
  bool get_starting_point(Index n, bool init_x, Number* x, bool init_z, Number* z_L, Number* z_U,
                          Index m, bool init_lambda, Number* lambda) override {
    if (init_x) std::copy(start.w, start.w + n, x);
    if (init_z) {
      if (!start.z_lo || !start.z_hi) return false;
      std::copy(start.z_lo, start.z_lo + n, z_L);
      std::copy(start.z_hi, start.z_hi + n, z_U);
    }
    if (init_lambda) {
      if (!start.lambda) return false;
      std::copy(start.lambda, start.lambda + m, lambda);
    }
    return true;
  }
  bool eval_f(Index, const Number* x, bool, Number& obj) override {
    obj = problem->Cost(x);
    return true;
  }
  bool eval_grad_f(Index, const Number* x, bool, Number* grad) override {
    problem->CostGradient(x, grad);
    return true;
  }
  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    problem->Constraints(x, g);
    return true;
  }
  bool eval_jac_g(Index, const Number* x, bool, Index, Index nele, Index* rows, Index* cols,
                  Number* values) override {
    if (!values) {
      std::copy(problem->jacobian_rows().begin(), problem->jacobian_rows().end(), rows);
      std::copy(problem->jacobian_cols().begin(), problem->jacobian_cols().end(), cols);
    } else {
      problem->JacobianValues(x, values);
    }
    (void)nele;
    return true;
  }
  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number* lambda, bool,
              Index, Index* rows, Index* cols, Number* values) override {
    if (!values) {
      std::copy(problem->hessian_rows().begin(), problem->hessian_rows().end(), rows);
      std::copy(problem->hessian_cols().begin(), problem->hessian_cols().end(), cols);
    } else {
      problem->HessianValues(x, obj_factor, lambda, values);
    }
    return true;
  }
  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number* z_L,
                         const Number* z_U, Index m, const Number*, const Number* lambda,
                         Number obj_value, const Ipopt::IpoptData* ip_data,
                         Ipopt::IpoptCalculatedQuantities*) override {
    result->w.assign(x, x + n);
    result->z_lo.assign(z_L, z_L + n);
    result->z_hi.assign(z_U, z_U + n);
    result->lambda.assign(lambda, lambda + m);
    result->cost = obj_value;
    result->iterations = ip_data ? ip_data->iter_count() : 0;
    switch (status) {
      case Ipopt::SUCCESS:
        result->status = NlpResult::Status::kConverged;
        break;
      case Ipopt::LOCAL_INFEASIBILITY:
        result->status = NlpResult::Status::kInfeasible;
        result->message = "locally infeasible";
        break;
      case Ipopt::MAXITER_EXCEEDED:
        result->status = NlpResult::Status::kMaxIterations;
        result->message = "iteration limit";
        break;
      case Ipopt::CPUTIME_EXCEEDED:
        result->status = NlpResult::Status::kTimeLimit;
        result->message = "CPU-time limit";
        break;
      default:
        result->status = NlpResult::Status::kError;
        result->message = "IPOPT status " + std::to_string(static_cast<int>(status));
    }
  }
};

}  // namespace

struct IpoptSolver::Impl {
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app;
  Ipopt::SmartPtr<JumpTnlp> tnlp;
  PlannerParams params;
};

IpoptSolver::IpoptSolver(const PlannerParams& params) : impl_(std::make_unique<Impl>()) {
  impl_->params = params;
  impl_->app = IpoptApplicationFactory();
  impl_->tnlp = new JumpTnlp();
  Ipopt::OptionsList& o = *impl_->app->Options();
  o.SetIntegerValue("print_level", 0);
  o.SetStringValue("sb", "yes");
  o.SetStringValue("linear_solver", "mumps");
  o.SetStringValue("hessian_approximation", "exact");
  o.SetStringValue("mu_strategy", "monotone");
  o.SetNumericValue("tol", params.tolerance);
  o.SetNumericValue("constr_viol_tol", 0.1 * params.constraint_tolerance);
  o.SetNumericValue("acceptable_tol", 1e-6);
  o.SetIntegerValue("max_iter", params.max_iterations);
  // Measured on the paper grid (bbq bench planner, thread CPU time): each of these cuts
  // per-iteration overhead of MUMPS or of the start-up; together median 15 -> 11 ms.
  o.SetIntegerValue("min_refinement_steps", 0);    // no iterative refinement unless needed
  o.SetIntegerValue("mumps_scaling", 0);           // our rows are already O(1)-scaled
  o.SetNumericValue("constr_mult_init_max", 0.0);  // skip the least-squares multiplier guess
  o.SetNumericValue("max_cpu_time", params.max_cpu_s);
  if (impl_->app->Initialize(std::getenv("BBQ_IPOPT_OPT") ? std::getenv("BBQ_IPOPT_OPT") : "") !=
      Ipopt::Solve_Succeeded)
    throw std::runtime_error("IPOPT failed to initialise");
}

IpoptSolver::~IpoptSolver() = default;

NlpResult IpoptSolver::Solve(const JumpProblem& problem, const NlpStart& start, bool warm) {
  NlpResult result;
  Ipopt::OptionsList& o = *impl_->app->Options();
  if (warm) {
    o.SetStringValue("warm_start_init_point", "yes");
    o.SetNumericValue("mu_init", 1e-6);
    o.SetNumericValue("warm_start_bound_push", 1e-6);
    o.SetNumericValue("warm_start_mult_bound_push", 1e-6);
    o.SetNumericValue("warm_start_slack_bound_push", 1e-6);
  } else {
    o.SetStringValue("warm_start_init_point", "no");
    o.SetNumericValue("mu_init", 1.0);  // fewer worst-case iterations than 0.1 on the grid
  }
  // IPOPT 3.11 measures its limit in process CPU time; at least 1 µs (it must be positive).
  o.SetNumericValue("max_cpu_time", start.cpu_limit_ms >= 0.0
                                        ? std::max(1e-6, 1e-3 * start.cpu_limit_ms)
                                        : impl_->params.max_cpu_s);
  o.SetIntegerValue("max_iter", start.max_iterations >= 0
                                    ? std::min(start.max_iterations, impl_->params.max_iterations)
                                    : impl_->params.max_iterations);
  JumpTnlp& t = *impl_->tnlp;
  t.problem = &problem;
  t.start = start;
  t.result = &result;
  const auto t0 = std::chrono::steady_clock::now();
  const double c0 = ThreadCpuMs();
  const Ipopt::ApplicationReturnStatus s = impl_->app->OptimizeTNLP(impl_->tnlp);
  result.cpu_ms = ThreadCpuMs() - c0;
  result.wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (result.w.empty()) {  // IPOPT stopped before finalize_solution
    result.status = NlpResult::Status::kError;
    result.message = "IPOPT returned " + std::to_string(static_cast<int>(s));
  }
  t.result = nullptr;
  return result;
}

}  // namespace bbq
