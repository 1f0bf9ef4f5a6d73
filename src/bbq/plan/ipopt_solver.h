// IPOPT (3.11, MUMPS) on a JumpProblem: exact Jacobian and Hessian, fixed sparse structure,
// no allocation in the callbacks (the problem evaluates into IPOPT's arrays directly).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "bbq/plan/jump_problem.h"
#include "bbq/plan/nlp_result.h"
#include "bbq/plan/nlp_solver.h"

namespace bbq {

class IpoptSolver final : public NlpSolver {
 public:
  // Throws std::runtime_error if IPOPT does not initialise.
  explicit IpoptSolver(const PlannerParams& params);
  ~IpoptSolver() override;
  IpoptSolver(const IpoptSolver&) = delete;
  IpoptSolver& operator=(const IpoptSolver&) = delete;

  NlpResult Solve(const JumpProblem& problem, const NlpStart& start, bool warm) override;
  const char* name() const override { return "ipopt"; }
  const char* label() const override { return "IPOPT"; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbq
