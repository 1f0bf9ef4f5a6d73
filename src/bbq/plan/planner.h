// JumpPlanner: the paper's planner. Builds the JumpProblem for a request, solves it (cold start
// with a retry policy, or warm start from a previous plan), and reports a Plan as `solved`
// only after the independent check of DESIGN.md §4 (VerifyPlan).
//
// Air (air.enabled and planner.drag_compensation; the ball flight of model/ball_flight.h with
// k = ρ C_d π r² / (2 m)). The NLP keeps its ballistic ball; an outer correction around it
// makes the plan right for the drag flight:
//   0. plan the request as in vacuum (cold, or warm from a previous plan's correction);
//   1. check the plan against the drag flight (VerifyPlanInAir): the true ball flown with drag
//      from the release to the plan's t_h, the collision law on the plan's trunk there, the drag
//      flight from the hit point with the ball's post-hit velocity down through target_z + r.
//      Its landing error is the residual; done when it is <= planner.drag_tolerance;
//   2. (a) before the hit: the NLP's ball becomes a virtual ballistic release whose parabola
//      has the drag flight's position AND velocity at the plan's t_h (the true release
//      propagated with drag to t_h, then back ballistically to t = 0), so near t_h the NLP
//      sees the true ball; (b) after the hit: the NLP's target x moves by minus the drag
//      landing's miss (the shift accumulates: target_nlp = target + shift);
//   3. re-plan warm (the previous solution and multipliers) and go to 1; at most
//      planner.drag_iterations re-plans.
// All of it within the request's one CPU budget (planner.max_cpu_s). The plan reports the
// re-plans (drag_iterations), the residual after each solve (drag_residuals) and the shift; a
// plan that does not reach the tolerance is kFailed with why. Vacuum (air off): nothing of
// this runs, the planner is bit for bit the ballistic one. Without compensation (air on,
// drag_compensation false) the plan is the vacuum one and only records drag_landing_error.
//
// Keeping clear (planner.keep_clear; JumpProblem's clearance rows): a ball sent almost
// straight up comes down where the robot stands after its landing. Every solved plan is
// checked: if the ball's descent, below the robot's top, crosses the trunk of the robot at its
// predicted rest x (within r + planner.clearance_margin), the plan is re-solved warm with the
// robot kept on the nearer side of the descent (its trunk's rear end past the ball: "ahead",
// or its front end short of it: "behind"), then the other side; if neither solves, the
// request is kInfeasible with that reason (Plan::clearance_refused). A warm re-plan keeps its
// previous plan's side. The check uses the NLP's own (ballistic) ball after the hit.
#pragma once

#include <memory>
#include <string>

#include "bbq/model/ball_flight.h"
#include "bbq/model/params.h"
#include "bbq/plan/jump_problem.h"
#include "bbq/plan/nlp_solver.h"
#include "bbq/plan/plan.h"

namespace bbq {

struct PlannerSetup {
  PlannerParams planner;
  RobotParams robot;
  BallParams ball;
  CollisionParams collision;
  WorldParams world;
  AirParams air;  // off: vacuum (the paper's)
  // The poses of the controllers the plan starts from and ends in (io MakePlannerSetup), as
  // hip-to-foot heights (thigh joint to foot centre, feet below the thigh joints), m:
  //   crouch_height  the crouched waiting pose (control.stand): the plan's initial state
  //                  (CrouchedStart) when the robot's own is not measured;
  //   rest_height    the landing's rest pose (control.land), whose trunk top the ball must
  //                  keep clear of.
  double crouch_height = RobotParams::kUnset;
  double rest_height = RobotParams::kUnset;
};

// The ball's true flight for `setup`: with air, BallFlight::FromAir(world.gravity, air.density,
// air.drag_coefficient, ball.radius, ball.mass); vacuum (drag_k = 0) with air off.
BallFlight BallFlightOf(const PlannerSetup& setup);

// Where a plan starts from: the robot's CoM (planar state [x, z, θ, ẋ, ż, θ̇], the whole-robot
// CoM with the locked pitch rate: control/base_state.h MeasuredPlanarState), the x of its front
// and rear stance feet, and its sideways start (where the plan's lateral motion starts from:
// Plan::lateral), all in the world frame the plan is then in.
struct PlanStart {
  Vector6d state = Vector6d::Zero();
  double foot_front_x = 0.0, foot_rear_x = 0.0;  // m
  LateralStart lateral;
};

// The robot crouched at x = 0 in the pose of setup.crouch_height, at rest: the CoM at
// (0, crouch_height + foot_radius + crouch_com_z), the feet below the thigh joints at
// ±hip_x − crouch_com_x, no sideways offset.
PlanStart CrouchedStartOf(const PlannerSetup& setup);

// The problem data for a configuration (crouched initial state, feet, models).
JumpProblemData MakeProblemData(const PlannerSetup& setup);

// Empty if the request can be planned at all; otherwise why not (NaN, out-of-range numbers).
std::string ValidateRequest(const JumpRequest& request);
// The same, and the release checked against the robot of `setup` as it waits for the ball:
// crouched at x = 0 (CrouchedStartOf), its trunk box placed from the CoM
// with the take-off CoM offset as the planner does. Refuses a ball released inside the trunk's
// box or under the robot: the ball's lowest point below the trunk top while the ball overlaps
// the trunk's length. The one check for a request that plan, sim and batch use (sim and batch
// can call it before an episode starts); JumpPlanner::Solve refuses such a request as
// kFailed "invalid request: ...".
std::string ValidateRequest(const JumpRequest& request, const PlannerSetup& setup);

class JumpPlanner {
 public:
  // The solvers of planner.solver: "fast" (FastSolver, with IPOPT, the reference, as its
  // fallback) or "ipopt" (IPOPT alone); throws std::invalid_argument for another name.
  explicit JumpPlanner(const PlannerSetup& setup);
  // Plans with `solver` and, unless null, `fallback` behind it (Solve: the cold attempts
  // repeated with it); planner.solver is not read. Throws std::invalid_argument if `solver` is
  // null.
  JumpPlanner(const PlannerSetup& setup, std::unique_ptr<NlpSolver> solver,
              std::unique_ptr<NlpSolver> fallback);

  // Refuses an invalid request (ValidateRequest: kFailed) and one the necessary conditions of
  // plan/prechecks.h rule out (kInfeasible, with their reason) before any solver runs. Then a
  // cold start from the paper's guess, and up to `retries` other guesses. With
  // planner.solver = "fast", FastSolver makes these attempts and IPOPT, its fallback, repeats
  // them only if none passes and they did not all end in a local infeasibility certificate
  // (then the plan is kInfeasible); Plan::solver says which solver produced the plan.
  // Budget: the whole request — prechecks, every attempt, the fallback — stops once it has used
  // planner.max_cpu_s of the thread's CPU time (each attempt gets what is left); the plan then
  // says so in its message.
  // From the configured crouch (CrouchedStartOf), or from `start` (a measured one).
  Plan Solve(const JumpRequest& request);
  Plan Solve(const JumpRequest& request, const PlanStart& start);
  // Warm start from a previous plan's solution (e.g. a neighbouring request) with the
  // configured solver; falls back to the cold attempts if the warm attempt fails, all within
  // the one budget of the request.
  // Re-planning: `shift` (s) is the request's time origin on the previous plan's clock (the
  // previous plan's time t is t − shift for this request). With a shift, or a t_j other than
  // the previous plan's, the warm start is the previous plan retimed (RetimedSolution).
  // cold_fallback false: a failed warm attempt is the answer (kFailed), no cold attempts (a
  // re-plan that keeps its last good plan instead: bounded time).
  // max_iterations ≥ 0: the request's iteration budget, over all its solves (the drag
  // correction's re-solves, the keep-clear sides): a solve stops when it is spent (kFailed,
  // "iteration limit"); < 0: planner.max_iterations per solve.
  Plan SolveWarm(const JumpRequest& request, const Plan& previous, double shift = 0.0,
                 bool cold_fallback = true);
  Plan SolveWarm(const JumpRequest& request, const PlanStart& start, const Plan& previous,
                 double shift = 0.0, bool cold_fallback = true, int max_iterations = -1);

  const JumpProblem& problem() const { return problem_; }
  const PlannerSetup& setup() const { return setup_; }

 private:
  struct NoSolver {};
  JumpPlanner(const PlannerSetup& setup, NoSolver);  // all but the solvers
  // The plan of `r`, solved by `solver` (Plan::solver), checked independently.
  Plan Finish(const NlpResult& r, int attempts, double total_ms, double cpu_ms,
              const NlpSolver& solver);
  // Solve() within the running budget; `precheck` false for the drag correction's virtual
  // requests (the true request was checked).
  Plan SolveCold(const JumpRequest& request, bool precheck = true);
  // SolveWarm() within the running budget.
  // `time_shift`: the new request's clock origin minus the previous plan's (s), as SolveWarm.
  Plan SolveWarmInBudget(const JumpRequest& request, const Plan& previous, bool precheck = true,
                         double time_shift = 0.0);
  // The drag correction (header comment), from `previous`'s correction if given.
  Plan SolveInAir(const JumpRequest& request, const Plan* previous, double time_shift);
  // The NLP's request of the correction: the virtual ballistic release matching the drag flight
  // at t_hit, and the target x shifted by `shift`.
  JumpRequest VirtualRequest(const JumpRequest& request, double t_hit, double shift) const;
  // The drag flight's landing error of a vacuum plan (air on, no compensation), for the record.
  void RecordDragLanding(const JumpRequest& request, Plan* plan) const;
  Plan ColdAttempts(NlpSolver& solver);  // the retry policy with one solver
  // Keeping clear (header): a solved plan whose ball would fall back onto the landed robot,
  // re-solved warm with the robot on the nearer side of the ball's descent, then the other;
  // kInfeasible with the reason if neither solves. Any other plan unchanged.
  Plan KeepClear(Plan p);
  NlpResult RunSolver(NlpSolver& solver, NlpStart start, bool warm);  // within the budget
  bool Precheck(const JumpRequest& request, Plan* plan);  // sets the request (its timing)
  // The request's budgets, started by Solve/SolveWarm and read by every attempt: its CPU time,
  // its iterations (max_iterations < 0: none; SolveWarm) and its work record (Plan::work); with
  // them whether a failed warm attempt may fall back to the cold ones (SolveWarm).
  void StartBudget(bool cold_fallback = true, int max_iterations = -1);
  double CpuLeftMs() const;
  // The start of this request's solves (JumpProblem::SetStart): every Solve / SolveWarm sets it.
  void UseStart(const PlanStart& start);
  Plan OutOfBudget(Plan p) const;  // p, marked as stopped by the budget

  PlannerSetup setup_;
  BallFlight flight_;  // the ball's true flight (BallFlightOf)
  bool compensate_;    // air on and planner.drag_compensation
  JumpProblem problem_;
  std::unique_ptr<NlpSolver> solver_;    // makes every attempt first
  std::unique_ptr<NlpSolver> fallback_;  // repeats the cold attempts solver_ failed, or null
  std::vector<double> guess_;
  double budget_start_cpu_ms_ = 0.0;
  PlanWork work_;              // of the request in progress (StartBudget resets it, RunSolver adds)
  int iteration_budget_ = -1;  // of the request in progress (< 0: none)
  bool cold_fallback_ = true;  // of the request in progress (StartBudget)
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
// The plan's sideways motion (Plan::lateral, model/lateral_motion.h) from d.lateral_start over
// its stance to its hit, aiming the trunk top's centre at ball_hit_y (hit_roll, ball_hit_y and
// the times must be set; VerifyPlan calls it).
void PlanLateral(const JumpProblemData& d, Plan* plan);
// The same check against the drag flight (air; the correction's step 1): the ball flies from
// `request` (the true release and target, not problem.request(), the NLP's virtual one) through
// `flight` before the hit (its ball–trunk distance sampled on that path) and after it (landing
// where it descends through target_z + r); the landing error (that miss and the ball's distance
// from the trunk surface at t_h) must be <= `tolerance`. Fills max_violation (of the NLP),
// landing_error, predicted_landing, ball_hit_position, ball_velocity_after_hit, early_contact,
// hit_state, lateral_landing_gain (with the drag flight's time) and landing_gradient (of the
// NLP's ballistic model: the drag changes it by a few per cent).
bool VerifyPlanInAir(const JumpProblem& problem, const RobotParams& robot, const BallFlight& flight,
                     const JumpRequest& request, double tolerance, Plan* plan);

}  // namespace bbq
