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
// The same, and the release checked against the robot of `setup` as it waits for the ball:
// crouched at x = 0 (CoM at planner.init_height, pitch 0), its trunk box placed from the CoM
// with the take-off CoM offset as the planner does. Refuses a ball released inside the trunk's
// box or under the robot: the ball's lowest point below the trunk top while the ball overlaps
// the trunk's length. The one check for a request that plan, sim and batch use (sim and batch
// can call it before an episode starts); JumpPlanner::Solve refuses such a request as
// kFailed "invalid request: ...".
std::string ValidateRequest(const JumpRequest& request, const PlannerSetup& setup);

class JumpPlanner {
 public:
  explicit JumpPlanner(const PlannerSetup& setup);

  // Refuses an invalid request (ValidateRequest: kFailed) and one the necessary conditions of
  // plan/prechecks.h rule out (kInfeasible, with their reason) before any solver runs. Then a
  // cold start from the paper's guess, and up to `retries` other guesses. With
  // planner.solver = "fast", FastSolver makes these attempts and IPOPT repeats them only if
  // none passes and they did not all end in a local infeasibility certificate (then the plan
  // is kInfeasible); Plan::solver says which solver produced the plan.
  // Budget: the whole request — prechecks, every attempt, the fallback — stops once it has used
  // planner.max_cpu_s of the thread's CPU time (each attempt gets what is left); the plan then
  // says so in its message.
  Plan Solve(const JumpRequest& request);
  // Warm start from a previous plan's solution (e.g. a neighbouring request) with the
  // configured solver; falls back to the cold attempts if the warm attempt fails, all within
  // the one budget of the request.
  // Re-planning: `shift` (s) is the request's time origin on the previous plan's clock (the
  // previous plan's time t is t − shift for this request). With a shift, or a t_j other than
  // the previous plan's, the warm start is the previous plan retimed (RetimedSolution).
  Plan SolveWarm(const JumpRequest& request, const Plan& previous, double shift = 0.0);

  // Plans from a measured start (the CoM's planar state, MeasuredPlanarState; feet x in W) instead of the
  // configured crouch: the plan is then in the world frame of the measurement.
  void SetStart(const Vector6d& x0, double foot_front_x, double foot_rear_x) {
    problem_.SetStart(x0.data(), foot_front_x, foot_rear_x);
  }

  const JumpProblem& problem() const { return problem_; }

 private:
  Plan Finish(const NlpResult& r, int attempts, double total_ms, double cpu_ms, bool fast);
  Plan SolveCold(const JumpRequest& request);  // Solve() within the running budget
  Plan ColdAttempts(bool fast);  // the retry policy with one solver
  NlpResult RunSolver(bool fast, NlpStart start, bool warm);
  bool Precheck(const JumpRequest& request, Plan* plan);  // sets the request (its timing)
  // The request's CPU budget: started by Solve/SolveWarm, read by every attempt.
  void StartBudget();
  double CpuLeftMs() const;
  Plan OutOfBudget(Plan p) const;  // p, marked as stopped by the budget

  PlannerSetup setup_;
  JumpProblem problem_;
  IpoptSolver ipopt_;
  FastSolver fast_;
  bool use_fast_;
  std::vector<double> guess_;
  double budget_start_cpu_ms_ = 0.0;
  std::string last_solver_message_;  // of the latest attempt, for OutOfBudget
};

// The warm start of a re-plan: `previous` (a plan of `problem`'s size) on the clock of
// `problem`'s current request, whose origin is `shift` s after the previous plan's. Take-off
// and hit times shifted (t_t clamped into the stance left), the stance resampled on the new
// knots from problem.t_jump() to t_t (states linearly interpolated along the old knots, held
// before the old t_j; inputs of the old interval the new knot falls in), X_0 the problem's start;
// l_h, θ_h, τ_e kept. Throws std::invalid_argument for a plan of another size.
void RetimedSolution(const JumpProblem& problem, const Plan& previous, double shift,
                     std::vector<double>* w);

// The independent check: rolls the plan's inputs out through the planar model from the
// initial state, flies to the hit, applies the collision law, and measures where the ball
// lands; samples the ball–trunk distance before the hit. Fills max_violation, landing_error,
// early_contact of `plan` and returns whether the plan passes.
bool VerifyPlan(const JumpProblem& problem, const RobotParams& robot, Plan* plan);

}  // namespace bbq
