// NlpSolver: what the planner needs of an NLP back-end for the jump problem (FastSolver,
// IpoptSolver). JumpPlanner holds its solver, and the fallback behind it, through this
// interface, picked once when it is constructed (planner.solver, or given by the caller); a new
// back-end plugs in by implementing it.
#pragma once

#include "bbq/plan/nlp_result.h"

namespace bbq {

class JumpProblem;

class NlpSolver {
 public:
  virtual ~NlpSolver() = default;

  // Solves `problem` from `start` (start.w required; warm: from start's multipliers as well if
  // given, with the back-end's warm-start settings), within start.cpu_limit_ms of thread CPU.
  // How it ends is the result's status and message: an unsolvable problem or a bad start is
  // reported there, not thrown.
  virtual NlpResult Solve(const JumpProblem& problem, const NlpStart& start, bool warm) = 0;

  // Its planner.solver value, recorded in Plan::solver ("fast", "ipopt").
  virtual const char* name() const = 0;
  // It, in the planner's messages ("the fast solver", "IPOPT").
  virtual const char* label() const = 0;
};

}  // namespace bbq
