// IPOPT (3.11, MUMPS) on a JumpProblem: exact Jacobian and Hessian, fixed sparse structure,
// no allocation in the callbacks (the problem evaluates into IPOPT's arrays directly).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bbq/plan/jump_problem.h"

namespace bbq {

struct NlpResult {
  enum class Status { kConverged, kInfeasible, kMaxIterations, kTimeLimit, kError };
  Status status = Status::kError;
  std::string message;
  int iterations = 0;
  double wall_ms = 0.0;  // elapsed time of the solve
  double cpu_ms = 0.0;   // CPU time of the solving thread (robust to a loaded machine)
  double cost = 0.0;
  std::vector<double> w;        // primal solution
  std::vector<double> lambda;   // constraint multipliers
  std::vector<double> z_lo, z_hi;  // bound multipliers
};

struct NlpStart {
  const double* w = nullptr;       // primal guess (required)
  const double* lambda = nullptr;  // optional multipliers of a previous solution (warm start)
  const double* z_lo = nullptr;
  const double* z_hi = nullptr;
};

class IpoptSolver {
 public:
  explicit IpoptSolver(const PlannerParams& params);
  ~IpoptSolver();
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  NlpResult Solve(const JumpProblem& problem, const NlpStart& start, bool warm);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbq
