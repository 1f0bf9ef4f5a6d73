// JumpPlanner: the paper's planner. Builds the JumpProblem for a request, solves it (cold start
// with a retry policy, or warm start from a previous plan), and reports a Plan as `solved`
// only after the independent check of DESIGN.md §4 (VerifyPlan).
#pragma once

#include <memory>
#include <string>

#include "bbq/model/params.h"
#include "bbq/plan/fast_solver.h"
#include "bbq/plan/ipopt_solver.h"
#include "bbq/plan/jump_problem.h"
#include "bbq/plan/plan.h"

namespace bbq {

struct PlannerSetup {
  PlannerParams planner;
  RobotParams robot;
  BallParams ball;
  CollisionParams collision;
  WorldParams world;
};

// The problem data for a configuration (crouched initial state, feet, models).
JumpProblemData MakeProblemData(const PlannerSetup& setup);

// Empty if the request can be planned at all; otherwise why not (NaN, out-of-range numbers).
std::string ValidateRequest(const JumpRequest& request);

class JumpPlanner {
 public:
  explicit JumpPlanner(const PlannerSetup& setup);

  // Cold start from the paper's guess, then up to `retries` other guesses. With
  // planner.solver = "fast", FastSolver makes these attempts and IPOPT repeats them only if
  // none passes (Plan::solver says which one produced the plan).
  Plan Solve(const JumpRequest& request);
  // Warm start from a previous plan's solution (e.g. a neighbouring request) with the
  // configured solver; falls back to Solve() if the warm attempt fails.
  Plan SolveWarm(const JumpRequest& request, const Plan& previous);

  // Plans from a measured start (the CoM's planar state, MeasuredPlanarState; feet x in W) instead of the
  // configured crouch: the plan is then in the world frame of the measurement.
  void SetStart(const Vector6d& x0, double foot_front_x, double foot_rear_x) {
    problem_.SetStart(x0.data(), foot_front_x, foot_rear_x);
  }

  const JumpProblem& problem() const { return problem_; }

 private:
  Plan Finish(const NlpResult& r, int attempts, double total_ms, double cpu_ms, bool fast);
  Plan ColdAttempts(bool fast);  // the retry policy with one solver
  NlpResult RunSolver(bool fast, const NlpStart& start, bool warm);
  bool Precheck(const JumpRequest& request, Plan* plan) const;

  PlannerSetup setup_;
  JumpProblem problem_;
  IpoptSolver ipopt_;
  FastSolver fast_;
  bool use_fast_;
  std::vector<double> guess_;
};

// The independent check: rolls the plan's inputs out through the planar model from the
// initial state, flies to the hit, applies the collision law, and measures where the ball
// lands; samples the ball–trunk distance before the hit. Fills max_violation, landing_error,
// early_contact of `plan` and returns whether the plan passes.
bool VerifyPlan(const JumpProblem& problem, const RobotParams& robot, Plan* plan);

}  // namespace bbq
