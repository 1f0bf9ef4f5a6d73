// What an NLP back-end (IPOPT, FastSolver) takes as a start and returns, in the JumpProblem's
// variable and row layout.
#pragma once

#include <string>
#include <vector>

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
  // Thread-CPU limit of this solve (ms); < 0: planner.max_cpu_s. The planner passes what is
  // left of its per-request budget (JumpPlanner::Solve).
  double cpu_limit_ms = -1.0;
  // Iteration limit of this solve; < 0: planner.max_iterations (the planner passes what is
  // left of a request's iteration budget, JumpPlanner::SolveWarm's max_iterations).
  int max_iterations = -1;
};

}  // namespace bbq
