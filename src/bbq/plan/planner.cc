#include "bbq/plan/planner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <stdexcept>
#include <utility>
#include <vector>

#include "bbq/model/cpu_clock.h"
#include "bbq/model/landing.h"
#include "bbq/plan/fast_solver.h"
#include "bbq/plan/ipopt_solver.h"
#include "bbq/plan/prechecks.h"

namespace bbq {

const char* ToString(PlanStatus s) {
  switch (s) {
    case PlanStatus::kSolved:
      return "solved";
    case PlanStatus::kInfeasible:
      return "infeasible";
    case PlanStatus::kFailed:
      return "failed";
  }
  return "failed";
}

namespace {

// Pairs of bounds that ranges alone cannot check. Throws std::invalid_argument.
void CheckBoundPairs(const PlannerParams& p) {
  const struct {
    const char *lo_name, *hi_name;
    double lo, hi;
  } pairs[] = {{"stance_min", "stance_max", p.stance_min, p.stance_max},
               {"flight_min", "flight_max", p.flight_min, p.flight_max},
               {"takeoff_vz_min", "takeoff_vz_max", p.takeoff_vz_min, p.takeoff_vz_max},
               {"leg_extension_min", "leg_extension_max", p.leg_extension_min, p.leg_extension_max},
               {"force_z_min", "force_z_max", p.force_z_min, p.force_z_max}};
  for (const auto& q : pairs)
    if (q.lo > q.hi)
      throw std::invalid_argument("config: planner." + std::string(q.lo_name) + " = " +
                                  std::to_string(q.lo) + " exceeds planner." + q.hi_name + " = " +
                                  std::to_string(q.hi));
}

}  // namespace

PlanStart CrouchedStartOf(const PlannerSetup& s) {
  PlanStart c;
  // The trunk origin is at the thigh joints' height: the crouch height and the foot's radius
  // above the ground; the CoM is crouch_com from it.
  const double trunk_z = s.crouch_height + s.robot.foot_radius;
  c.state(1) = trunk_z + s.robot.crouch_com_z;
  c.foot_front_x = s.robot.hip_x - s.robot.crouch_com_x;
  c.foot_rear_x = -s.robot.hip_x - s.robot.crouch_com_x;
  return c;
}

JumpProblemData MakeProblemData(const PlannerSetup& s) {
  CheckBoundPairs(s.planner);
  const PlanStart crouched = CrouchedStartOf(s);
  JumpProblemData d;
  d.params = s.planner;
  d.robot.mass = s.robot.mass;
  d.robot.inertia = s.robot.inertia_yy;
  d.robot.gravity = s.world.gravity;
  d.robot.foot_front_x = crouched.foot_front_x;
  d.robot.foot_rear_x = crouched.foot_rear_x;
  d.robot.foot_front_z = d.robot.foot_rear_z = 0.0;  // GRFs act at the ground
  d.ball.radius = s.ball.radius;
  d.ball.gravity = s.world.gravity;
  d.ball.restitution = s.collision.restitution;
  d.ball.tangential_keep = s.collision.tangential_keep;
  d.ball.recoil_mass_ratio = s.ball.mass / s.robot.mass;
  d.ball.recoil_inertia_ratio = s.ball.mass / s.robot.inertia_yy;
  // The planar point is the whole-robot CoM; the trunk top and the hips are placed from it with
  // the take-off pose's CoM offset (model/params.h).
  d.ball.contact_height = s.robot.contact_height - s.robot.takeoff_com_z;
  d.friction = s.world.friction;
  d.hip_front_x = s.robot.hip_x - s.robot.takeoff_com_x;
  d.hip_rear_x = -s.robot.hip_x - s.robot.takeoff_com_x;
  d.hip_z = -s.robot.takeoff_com_z;
  d.foot_center_z = s.robot.foot_radius;
  d.thigh_length = s.robot.thigh_length;
  d.calf_length = s.robot.calf_length;
  d.hit_l_max = s.planner.hit_l_fraction * 0.5 * s.robot.trunk_length;
  d.leg_length_min = s.planner.leg_extension_min * s.robot.leg_length();
  d.leg_length_max = s.planner.leg_extension_max * s.robot.leg_length();
  d.calf_speed_limit = s.robot.calf_speed_limit;
  d.trunk_half_width = 0.5 * s.robot.trunk_width;
  d.trunk_front = 0.5 * s.robot.trunk_length - s.robot.takeoff_com_x;
  d.trunk_rear = 0.5 * s.robot.trunk_length + s.robot.takeoff_com_x;
  d.rest_top = s.rest_height + s.robot.foot_radius + s.robot.contact_height;
  std::copy(crouched.state.data(), crouched.state.data() + 6, d.initial_state);
  return d;
}

std::string ValidateRequest(const JumpRequest& r) {
  constexpr int kN = 9;
  const double v[kN] = {r.ball_x,   r.ball_z, r.ball_vx, r.ball_vz, r.target_x,
                        r.target_z, r.ball_y, r.ball_vy, r.target_y};
  const char* names[kN] = {"ball_x",   "ball_z", "ball_vx", "ball_vz", "target_x",
                           "target_z", "ball_y", "ball_vy", "target_y"};
  const bool speed[kN] = {false, false, true, true, false, false, false, true, false};
  constexpr double kMaxPosition = 100.0, kMaxSpeed = 50.0;  // m, m/s: beyond any sane request
  for (int i = 0; i < kN; ++i) {
    if (!std::isfinite(v[i])) return std::string(names[i]) + " is not a finite number";
    const double lim = speed[i] ? kMaxSpeed : kMaxPosition;
    if (std::abs(v[i]) > lim) {
      char buf[160];
      std::snprintf(buf, sizeof buf, "%s = %.6g is outside [%g, %g] %s", names[i], v[i], -lim, lim,
                    speed[i] ? "m/s" : "m");
      return buf;
    }
  }
  if (!std::isnan(r.t_jump) && !(r.t_jump >= 0.0 && r.t_jump <= 5.0)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "t_jump = %.6g s is outside [0, 5] s", r.t_jump);
    return buf;
  }
  if (!(r.stance_done >= 0.0 && r.stance_done <= 5.0)) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "stance_done = %.6g s is outside [0, 5] s", r.stance_done);
    return buf;
  }
  if (r.stance_done > 0.0 && std::isnan(r.t_jump))
    return "stance_done > 0 needs an explicit t_jump (a mid-stance re-plan)";
  if (r.target_z < 0.0) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "target_z = %.6g m is below the ground", r.target_z);
    return buf;
  }
  return "";
}

std::string ValidateRequest(const JumpRequest& r, const PlannerSetup& s) {
  if (std::string bad = ValidateRequest(r); !bad.empty()) return bad;
  // The waiting robot (CrouchedStartOf): its trunk box's centre is at −crouch_com from the CoM,
  // its top contact_height above the trunk origin.
  const double cx = -s.robot.crouch_com_x, a = 0.5 * s.robot.trunk_length;
  const double top = s.crouch_height + s.robot.foot_radius + s.robot.contact_height;
  const double rad = s.ball.radius;
  if (r.ball_z <= rad) {
    char buf[128];
    std::snprintf(buf, sizeof buf,
                  "ball_z = %.6g m: the ball (radius %.4g m) would start in the "
                  "ground",
                  r.ball_z, rad);
    return buf;
  }
  // Under or inside: the ball's lowest point below the top, the ball over the trunk's length.
  if (r.ball_z - rad < top && std::abs(r.ball_x - cx) < a + rad) {
    char buf[320];
    std::snprintf(buf, sizeof buf,
                  "ball released at (%.3f, %.3f) m is inside or under the robot: its lowest "
                  "point (%.3f m) is below the crouched trunk's top (%.3f m) over the trunk's "
                  "length (x in [%.3f, %.3f] m with the ball's radius)",
                  r.ball_x, r.ball_z, r.ball_z - rad, top, cx - a - rad, cx + a + rad);
    return buf;
  }
  return "";
}

BallFlight BallFlightOf(const PlannerSetup& s) {
  if (!s.air.enabled) return BallFlight{s.world.gravity, 0.0};
  return BallFlight::FromAir(s.world.gravity, s.air.density, s.air.drag_coefficient, s.ball.radius,
                             s.ball.mass);
}

JumpPlanner::JumpPlanner(const PlannerSetup& setup, NoSolver)
    : setup_(setup),
      flight_(BallFlightOf(setup)),
      compensate_(setup.air.enabled && setup.planner.drag_compensation),
      problem_(MakeProblemData(setup)),
      guess_(problem_.num_variables()) {}

JumpPlanner::JumpPlanner(const PlannerSetup& setup) : JumpPlanner(setup, NoSolver{}) {
  const PlannerParams& pp = setup.planner;
  if (pp.solver == "fast") {
    solver_ = std::make_unique<FastSolver>(problem_, pp);
    fallback_ = std::make_unique<IpoptSolver>(pp);
  } else if (pp.solver == "ipopt") {
    solver_ = std::make_unique<IpoptSolver>(pp);
  } else {
    throw std::invalid_argument("planner.solver = '" + pp.solver + "': allowed: ipopt, fast");
  }
}

JumpPlanner::JumpPlanner(const PlannerSetup& setup, std::unique_ptr<NlpSolver> solver,
                         std::unique_ptr<NlpSolver> fallback)
    : JumpPlanner(setup, NoSolver{}) {
  if (!solver) throw std::invalid_argument("JumpPlanner: no solver given");
  solver_ = std::move(solver);
  fallback_ = std::move(fallback);
}

NlpResult JumpPlanner::RunSolver(NlpSolver& solver, NlpStart start, bool warm) {
  start.cpu_limit_ms = std::max(CpuLeftMs(), 0.0);
  if (iteration_budget_ >= 0)
    start.max_iterations =
        std::max(iteration_budget_ - work_.fast_iterations - work_.ipopt_iterations, 0);
  NlpResult r = solver.Solve(problem_, start, warm);
  last_solver_message_ = r.message;
  ++work_.solves;
  if (std::strcmp(solver.name(), "ipopt") == 0) {
    ++work_.ipopt_solves;
    work_.ipopt_iterations += r.iterations;
  } else {
    work_.fast_iterations += r.iterations;
  }
  return r;
}

void JumpPlanner::StartBudget(bool cold_fallback, int max_iterations) {
  budget_start_cpu_ms_ = ThreadCpuMs();
  work_ = PlanWork{};
  iteration_budget_ = max_iterations;
  cold_fallback_ = cold_fallback;
}

double JumpPlanner::CpuLeftMs() const {
  return 1e3 * setup_.planner.max_cpu_s - (ThreadCpuMs() - budget_start_cpu_ms_);
}

Plan JumpPlanner::OutOfBudget(Plan p) const {
  p.status = PlanStatus::kFailed;
  char buf[200];
  std::snprintf(buf, sizeof buf,
                "CPU-time budget of the request spent: planner.max_cpu_s = %g s used by %d "
                "attempt%s",
                setup_.planner.max_cpu_s, p.attempts, p.attempts == 1 ? "" : "s");
  p.message = buf;
  if (!last_solver_message_.empty()) p.message += " (last: " + last_solver_message_ + ")";
  return p;
}

bool JumpPlanner::Precheck(const JumpRequest& request, Plan* plan) {
  const std::string bad = ValidateRequest(request, setup_);
  if (!bad.empty()) {
    plan->status = PlanStatus::kFailed;
    plan->message = "invalid request: " + bad;
    return false;
  }
  problem_.SetRequest(request);  // its timing (t_j, the stance left) sets the bounds checked
  const std::string why = InfeasibilityReason(problem_, request);
  if (!why.empty()) {
    plan->status = PlanStatus::kInfeasible;
    plan->message = "no jump can do this: " + why;
    return false;
  }
  return true;
}

void JumpPlanner::UseStart(const PlanStart& start) {
  problem_.SetStart(start.state.data(), start.foot_front_x, start.foot_rear_x, start.lateral);
}

Plan JumpPlanner::Solve(const JumpRequest& request) {
  return Solve(request, CrouchedStartOf(setup_));
}

Plan JumpPlanner::Solve(const JumpRequest& request, const PlanStart& start) {
  UseStart(start);
  StartBudget();
  Plan p = compensate_ ? SolveInAir(request, nullptr, 0.0) : SolveCold(request);
  if (setup_.air.enabled && !compensate_) RecordDragLanding(request, &p);
  p.work = work_;
  return p;
}

Plan JumpPlanner::SolveCold(const JumpRequest& request, bool precheck) {
  Plan plan;
  plan.solver = solver_->name();
  if (precheck && !Precheck(request, &plan)) return plan;
  problem_.SetRequest(request);
  problem_.SetClearance(Clearance::kNone);
  const Plan first = ColdAttempts(*solver_);
  // Solved, infeasible by the solver's certificates, or the budget spent: no fallback.
  if (!fallback_ || first.status != PlanStatus::kFailed || CpuLeftMs() <= 0.0)
    return KeepClear(first);
  Plan p = ColdAttempts(*fallback_);
  p.solve_ms += first.solve_ms;
  p.cpu_ms += first.cpu_ms;
  p.attempts += first.attempts;
  if (p.status == PlanStatus::kFailed && CpuLeftMs() <= 0.0) p = OutOfBudget(p);  // all attempts
  return KeepClear(p);
}

Plan JumpPlanner::KeepClear(Plan p) {
  if (!setup_.planner.keep_clear || p.status != PlanStatus::kSolved || !p.clearance_applies)
    return p;
  const JumpProblem::ClearanceCheck c = problem_.CheckClearance(p.solution.data());
  if (c.clear()) return p;
  // The nearer side first (the larger of two negative distances), then the other; each a warm
  // re-solve from p with the side's bounds on the clearance rows.
  const Clearance first = c.ahead >= c.behind ? Clearance::kAhead : Clearance::kBehind;
  const Clearance second = first == Clearance::kAhead ? Clearance::kBehind : Clearance::kAhead;
  double solve_ms = p.solve_ms, cpu_ms = p.cpu_ms;
  int attempts = p.attempts, sides_tried = 0;
  for (const Clearance side : {first, second}) {
    if (CpuLeftMs() <= 0.0) break;
    ++sides_tried;
    problem_.SetClearance(side);
    NlpStart start;
    start.w = p.solution.data();
    start.lambda = p.multipliers.data();
    start.z_lo = p.bound_multipliers_lo.data();
    start.z_hi = p.bound_multipliers_hi.data();
    const NlpResult r = RunSolver(*solver_, start, true);
    solve_ms += r.wall_ms;
    cpu_ms += r.cpu_ms;
    ++attempts;
    if (r.status != NlpResult::Status::kConverged) continue;
    Plan q = Finish(r, attempts, solve_ms, cpu_ms, *solver_);
    if (q.status == PlanStatus::kSolved && q.clearance_kept >= -1e-6) return q;
    if (q.status == PlanStatus::kInfeasible) return q;  // refused by the lateral rule
  }
  problem_.SetClearance(Clearance::kNone);
  p.solve_ms = solve_ms;
  p.cpu_ms = cpu_ms;
  p.attempts = attempts;
  if (sides_tried < 2) return OutOfBudget(p);  // a side left untried: not a refusal
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "no jump can do this: the ball would fall back onto the landed robot (its "
                "descent at x = %.3f m, the robot resting at x = %.3f m) and no plan keeps the "
                "robot ahead of it or behind it by planner.clearance_margin = %g m",
                c.descent_x, c.rest_x, setup_.planner.clearance_margin);
  p.status = PlanStatus::kInfeasible;
  p.clearance_refused = true;
  p.message = buf;
  return p;
}

Plan JumpPlanner::ColdAttempts(NlpSolver& solver) {
  const int attempts = 1 + setup_.planner.retries;
  double total_ms = 0.0, total_cpu_ms = 0.0;
  NlpResult last;
  int made = 0, infeasible = 0;
  for (int a = 0; a < attempts; ++a) {
    if (made > 0 && CpuLeftMs() <= 0.0) break;
    if (a == 1)
      problem_.GeometricGuess(guess_.data());
    else
      problem_.PaperGuess(guess_.data());
    if (a == 2)  // a later hit (0.5 s after the release with the configured t_j)
      guess_[problem_.G(JumpProblem::kTh)] = 0.5 + (problem_.t_jump() - setup_.planner.t_jump);
    NlpStart start;
    start.w = guess_.data();
    last = RunSolver(solver, start, false);
    ++made;
    total_ms += last.wall_ms;
    total_cpu_ms += last.cpu_ms;
    infeasible += last.status == NlpResult::Status::kInfeasible;
    if (last.status == NlpResult::Status::kConverged) {
      Plan p = Finish(last, made, total_ms, total_cpu_ms, solver);
      // Solved, or refused by the lateral rule (another start would not move the ball).
      if (p.status != PlanStatus::kFailed) return p;
    }
    if (last.status == NlpResult::Status::kTimeLimit) break;  // the request's budget
  }
  Plan p = Finish(last, made, total_ms, total_cpu_ms, solver);
  if (last.status == NlpResult::Status::kTimeLimit || CpuLeftMs() <= 0.0) return OutOfBudget(p);
  // Every start ended in a certificate of local infeasibility: no feasible jump near any of
  // them (for the fast solver see its infeasibility test, plan/fast_solver.h).
  if (infeasible == made) {
    p.status = PlanStatus::kInfeasible;
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "no feasible jump for this ball and target: %s from %d start%s ended locally "
                  "infeasible (constraints still violated by %.3g)",
                  solver.label(), made, made == 1 ? "" : "s", p.max_violation);
    p.message = buf;
  }
  return p;
}

Plan JumpPlanner::SolveWarm(const JumpRequest& request, const Plan& previous, double shift,
                             bool cold_fallback) {
  return SolveWarm(request, CrouchedStartOf(setup_), previous, shift, cold_fallback);
}

Plan JumpPlanner::SolveWarm(const JumpRequest& request, const PlanStart& start,
                            const Plan& previous, double shift, bool cold_fallback,
                            int max_iterations) {
  if (previous.solution.size() != static_cast<size_t>(problem_.num_variables()) ||
      previous.multipliers.size() != static_cast<size_t>(problem_.num_constraints()))
    return Solve(request, start);
  UseStart(start);
  StartBudget(cold_fallback, max_iterations);
  Plan p = compensate_ ? SolveInAir(request, &previous, shift)
                       : SolveWarmInBudget(request, previous, true, shift);
  if (setup_.air.enabled && !compensate_) RecordDragLanding(request, &p);
  p.work = work_;
  return p;
}

Plan JumpPlanner::SolveWarmInBudget(const JumpRequest& request, const Plan& previous,
                                    bool precheck, double shift) {
  Plan plan;
  plan.solver = solver_->name();
  if (precheck && !Precheck(request, &plan)) return plan;
  problem_.SetRequest(request);
  problem_.SetClearance(previous.clearance);
  NlpStart start;
  start.w = previous.solution.data();
  if (shift != 0.0 || problem_.t_jump() != previous.t_jump) {
    RetimedSolution(problem_, previous, shift, &guess_);
    start.w = guess_.data();
  }
  start.lambda = previous.multipliers.data();
  start.z_lo = previous.bound_multipliers_lo.data();
  start.z_hi = previous.bound_multipliers_hi.data();
  const NlpResult r = RunSolver(*solver_, start, true);
  if (r.status == NlpResult::Status::kConverged) {
    Plan p = Finish(r, 1, r.wall_ms, r.cpu_ms, *solver_);
    if (p.status != PlanStatus::kFailed) return KeepClear(p);  // or refused by the lateral rule
  }
  if (CpuLeftMs() <= 0.0) return OutOfBudget(Finish(r, 1, r.wall_ms, r.cpu_ms, *solver_));
  if (!cold_fallback_) {
    Plan failed = Finish(r, 1, r.wall_ms, r.cpu_ms, *solver_);
    failed.status = PlanStatus::kFailed;
    failed.message = "warm start failed, no cold attempt asked for: " + failed.message;
    return failed;
  }
  Plan p = SolveCold(request, precheck);
  p.solve_ms += r.wall_ms;
  p.cpu_ms += r.cpu_ms;
  p.attempts += 1;
  if (p.status == PlanStatus::kFailed && CpuLeftMs() <= 0.0) p = OutOfBudget(p);  // all attempts
  return p;
}

JumpRequest JumpPlanner::VirtualRequest(const JumpRequest& request, double t_hit,
                                        double shift) const {
  Eigen::Vector3d p(request.ball_x, request.ball_y, request.ball_z),
      v(request.ball_vx, request.ball_vy, request.ball_vz);
  PropagateBall(flight_, t_hit, &p, &v);                            // the drag flight to t_h
  PropagateBall(BallFlight{flight_.gravity, 0.0}, -t_hit, &p, &v);  // back on its tangent parabola
  JumpRequest r = request;
  r.ball_x = p.x(), r.ball_z = p.z();
  r.ball_vx = v.x(), r.ball_vz = v.z();
  r.ball_y = p.y(), r.ball_vy = v.y();
  r.target_x = request.target_x + shift;
  return r;
}

void JumpPlanner::RecordDragLanding(const JumpRequest& request, Plan* plan) const {
  if (plan->solution.empty()) return;
  Plan checked = *plan;
  VerifyPlanInAir(problem_, setup_.robot, flight_, request, setup_.planner.drag_tolerance,
                  &checked);
  plan->drag_landing_error = checked.landing_error;
  plan->drag_residuals = {checked.landing_error};
}

Plan JumpPlanner::SolveInAir(const JumpRequest& request, const Plan* previous,
                              double time_shift) {
  Plan plan;
  plan.solver = solver_->name();
  if (!Precheck(request, &plan)) return plan;
  const PlannerParams& pp = setup_.planner;
  double shift = 0.0, solve_ms = 0.0;
  int attempts = 0;
  Plan cur;
  if (previous) {  // warm: the previous plan's correction as the start of this one
    shift = previous->drag_target_shift;
    // (the previous plan's hit time on this request's clock)
    cur = SolveWarmInBudget(VirtualRequest(request, previous->t_hit - time_shift, shift), *previous,
                            false, time_shift);
  } else {
    cur = SolveCold(request, false);  // step 0: the vacuum plan of the true request
  }
  std::vector<double> residuals;
  // Finishes `p` with the correction's record (the whole request's CPU: solves and checks).
  auto done = [&](Plan p, int iterations) {
    p.solve_ms = solve_ms;
    p.cpu_ms = ThreadCpuMs() - budget_start_cpu_ms_;
    p.attempts = attempts;
    p.drag_iterations = iterations;
    p.drag_residuals = residuals;
    p.drag_landing_error =
        residuals.empty() ? std::numeric_limits<double>::infinity() : residuals.back();
    p.drag_target_shift = shift;
    return p;
  };
  for (int it = 0;; ++it) {
    solve_ms += cur.solve_ms;
    attempts += cur.attempts;
    if (cur.status != PlanStatus::kSolved) {
      if (it > 0)
        cur.message = "drag correction, re-plan " + std::to_string(it) + ": " + cur.message;
      return done(cur, it);
    }
    Plan checked = cur;
    const bool ok =
        VerifyPlanInAir(problem_, setup_.robot, flight_, request, pp.drag_tolerance, &checked);
    residuals.push_back(checked.landing_error);
    char buf[240];
    if (checked.landing_error <= pp.drag_tolerance) {
      if (ok) return done(checked, it);
      checked.status = PlanStatus::kFailed;
      std::snprintf(buf, sizeof buf,
                    "independent check against the drag flight failed: violation %.3g%s "
                    "(landing error %.3g m)",
                    checked.max_violation,
                    checked.early_contact ? ", ball touches the trunk before the hit"
                                          : ", ball off the trunk or not approaching at the hit",
                    checked.landing_error);
      checked.message = buf;
      return done(checked, it);
    }
    if (!std::isfinite(checked.landing_error)) {
      checked.status = PlanStatus::kFailed;
      checked.message = "drag correction: the ball does not land through air after the hit";
      return done(checked, it);
    }
    if (it >= pp.drag_iterations || CpuLeftMs() <= 0.0) {
      checked.status = PlanStatus::kFailed;
      std::snprintf(buf, sizeof buf,
                    "drag correction did not reach planner.drag_tolerance = %g m: landing error "
                    "%.3g m after %d re-plan%s",
                    pp.drag_tolerance, checked.landing_error, it, it == 1 ? "" : "s");
      checked.message = buf;
      if (CpuLeftMs() <= 0.0) checked = OutOfBudget(checked);
      return done(checked, it);
    }
    // Step 2: move the NLP's target by the drag landing's miss, its ball onto the drag flight
    // at this plan's hit time; step 3: re-plan warm.
    shift -= checked.predicted_landing[0] - request.target_x;
    cur = SolveWarmInBudget(VirtualRequest(request, cur.t_hit, shift), cur, false);
  }
}

void RetimedSolution(const JumpProblem& problem, const Plan& previous, double shift,
                     std::vector<double>* w_out) {
  const int N = problem.knots();
  if (previous.solution.size() != static_cast<size_t>(problem.num_variables()) ||
      previous.t.size() != static_cast<size_t>(N) ||
      previous.inputs.size() + 1 != previous.t.size())
    throw std::invalid_argument("RetimedSolution: the previous plan has no solution of this size");
  std::vector<double>& w = *w_out;
  w = previous.solution;
  using G = JumpProblem::Global;
  const double t_j = problem.t_jump();
  const double t_t =
      std::clamp(previous.t_takeoff - shift, t_j + problem.stance_lo(), t_j + problem.stance_hi());
  w[problem.G(G::kTt)] = t_t;
  w[problem.G(G::kTh)] = previous.t_hit - shift;
  // The old stance on the new clock: knot k at previous.t[k] − shift.
  const double old_j = previous.t.front() - shift,
               old_dt = (previous.t.back() - previous.t.front()) / (N - 1);
  const double dt = (t_t - t_j) / (N - 1);
  for (int k = 0; k < N; ++k) {
    const double tau = t_j + k * dt;
    const double s = old_dt > 0.0 ? std::clamp((tau - old_j) / old_dt, 0.0, N - 1.0) : 0.0;
    const int i = std::min(static_cast<int>(s), N - 2);
    const double f = s - i;
    const Vector6d x = (1.0 - f) * previous.states[i] + f * previous.states[i + 1];
    std::copy(x.data(), x.data() + JumpProblem::kNx, w.data() + problem.X(k));
    if (k + 1 < N) {
      const Eigen::Vector4d& u = previous.inputs[i];
      std::copy(u.data(), u.data() + JumpProblem::kNu, w.data() + problem.U(k));
    }
  }
  std::copy(problem.data().initial_state, problem.data().initial_state + JumpProblem::kNx,
            w.data() + problem.X(0));
}

Plan JumpPlanner::Finish(const NlpResult& r, int attempts, double total_ms, double cpu_ms,
                         const NlpSolver& solver) {
  Plan p;
  p.solver = solver.name();
  p.solve_ms = total_ms;
  p.cpu_ms = cpu_ms;
  p.iterations = r.iterations;
  p.attempts = attempts;
  p.cost = r.cost;
  p.solution = r.w;
  p.multipliers = r.lambda;
  p.bound_multipliers_lo = r.z_lo;
  p.bound_multipliers_hi = r.z_hi;
  const JumpProblemData& d = problem_.data();
  p.restitution = d.ball.restitution;
  p.tangential_keep = d.ball.tangential_keep;
  p.ball_radius = d.ball.radius;
  p.contact_height = d.ball.contact_height;
  p.gravity = d.ball.gravity;
  p.friction = d.friction;
  p.mass = d.robot.mass;
  p.inertia = d.robot.inertia;
  p.foot_front = {d.robot.foot_front_x, d.robot.foot_front_z};
  p.foot_rear = {d.robot.foot_rear_x, d.robot.foot_rear_z};
  if (r.w.empty()) {
    p.status = PlanStatus::kFailed;
    p.message = r.message;
    return p;
  }
  const double* w = r.w.data();
  const int N = problem_.knots();
  const double dt = problem_.TimeStep(w);
  p.t_jump = problem_.t_jump();
  p.t_takeoff = w[problem_.G(JumpProblem::kTt)];
  p.t_hit = w[problem_.G(JumpProblem::kTh)];
  p.l_hit = w[problem_.G(JumpProblem::kLh)];
  p.pitch_hit = w[problem_.G(JumpProblem::kThetaH)];
  p.t.resize(N);
  p.states.resize(N);
  p.inputs.resize(N - 1);
  for (int k = 0; k < N; ++k) {
    p.t[k] = p.t_jump + k * dt;
    p.states[k] = Eigen::Map<const Vector6d>(w + problem_.X(k));
    if (k + 1 < N) p.inputs[k] = Eigen::Map<const Eigen::Vector4d>(w + problem_.U(k));
  }
  p.takeoff_state = p.states[N - 1];
  const JumpProblem::ClearanceCheck clear = problem_.CheckClearance(w);
  p.clearance = problem_.clearance();
  p.clearance_applies = clear.applies;
  p.rest_x = clear.rest_x;
  p.descent_x = clear.descent_x;
  p.clearance_kept = std::max(clear.ahead, clear.behind);
  if (r.status != NlpResult::Status::kConverged) {
    p.status = PlanStatus::kFailed;
    p.message = "solver did not converge: " + r.message;
    VerifyPlan(problem_, setup_.robot, &p);
    return p;
  }
  if (VerifyPlan(problem_, setup_.robot, &p)) {
    p.status = PlanStatus::kSolved;
    // The lateral rule on the plan's own hit (plan/prechecks.h): refused before any jump.
    if (const std::string why = LateralReason(d, problem_.request(), p); !why.empty()) {
      p.status = PlanStatus::kInfeasible;
      p.message = "no jump can do this: " + why;
    }
  } else {
    p.status = PlanStatus::kFailed;
    p.message = "independent check failed: violation " + std::to_string(p.max_violation) +
                ", landing error " + std::to_string(p.landing_error) + " m" +
                (p.early_contact ? ", ball touches the trunk before the hit" : "");
  }
  return p;
}

namespace {

// Distance from point (px, pz) to the trunk rectangle (half sizes a, b, centre at (ox, oz) in the
// body frame of the planar point) of a robot at q.
double DistanceToTrunk(const double* q, double a, double b, double ox, double oz, double px,
                       double pz) {
  const double dx = px - q[0], dz = pz - q[1];
  const double c = std::cos(q[2]), s = std::sin(q[2]);
  const double bx = c * dx - s * dz - ox, bz = s * dx + c * dz - oz;  // Rᵀ (p − p_com) − o
  const double ex = std::max(std::abs(bx) - a, 0.0), ez = std::max(std::abs(bz) - b, 0.0);
  return std::hypot(ex, ez);
}

// The plan's inputs rolled out through the planar model from the initial state (not reading
// the planned states): the N knot states.
std::vector<Vector6d> RollOut(const JumpProblem& problem, const Plan& plan) {
  const JumpProblemData& d = problem.data();
  const int N = problem.knots();
  std::vector<Vector6d> roll(N);
  roll[0] = Eigen::Map<const Vector6d>(d.initial_state);
  const double dt = (plan.t_takeoff - plan.t_jump) / (N - 1);
  for (int k = 0; k + 1 < N; ++k)
    PlanarStep(d.robot, roll[k].data(), plan.inputs[k].data(), dt, roll[k + 1].data());
  return roll;
}

// The plan's landing gradient, or why it has none (then zero: the MPC's landing term is off).
void SetLandingGradient(const LandingGradient& g, Plan* plan) {
  plan->landing_gradient = g.gradient;
  plan->landing_gradient_failure = g.ok() ? "" : g.failure;
}

// Whether the ball touches the trunk before the hit: the trunk's motion sampled every 0.5 ms,
// the ball's centre at t from ball_at(t) (called with increasing t). The trunk's centre (its
// origin) is at −takeoff_com from the CoM.
template <class BallAt>
bool TouchesTrunkBeforeHit(const JumpProblem& problem, const RobotParams& robot, const Plan& plan,
                           const std::vector<Vector6d>& roll, BallAt ball_at) {
  const JumpProblemData& d = problem.data();
  const int N = problem.knots();
  const double g = d.ball.gravity;
  const double dt = (plan.t_takeoff - plan.t_jump) / (N - 1);
  const double a = 0.5 * robot.trunk_length, b = 0.5 * robot.trunk_height;
  const double ox = -robot.takeoff_com_x, oz = -robot.takeoff_com_z;
  constexpr double kSample = 5e-4, kGuard = 1e-3;  // s
  for (double t = 0.0; t < plan.t_hit - kGuard; t += kSample) {
    Vector6d q;
    if (t <= plan.t_jump) {
      q = roll[0];
    } else if (t < plan.t_takeoff) {
      const int k = std::min(N - 2, static_cast<int>((t - plan.t_jump) / dt));
      PlanarStep(d.robot, roll[k].data(), plan.inputs[k].data(), t - plan.t[k], q.data());
    } else {
      PlanarFlight(roll[N - 1].data(), t - plan.t_takeoff, g, q.data());
    }
    double p[2];
    ball_at(t, p);
    if (DistanceToTrunk(q.data(), a, b, ox, oz, p[0], p[1]) < d.ball.radius) return true;
  }
  return false;
}

}  // namespace

void PlanLateral(const JumpProblemData& d, Plan* plan) {
  LateralLimits limits = d.params.lateral_limits();
  // No motion (or no stance to move in): the reach is from y = 0 (the robot in its plane).
  plan->lateral_moves = limits.enabled() && !plan->states.empty();
  if (!plan->lateral_moves) {
    plan->lateral = LateralMotion{};
    plan->lateral.wanted = plan->ball_hit_y;
    return;
  }
  // The sideways push shares the friction cone with the plan's own forward force: |κ| <=
  // sqrt(μ² − ρ²), ρ the largest |f_x| / f_z of either leg pair over the stance.
  double rho = 0.0;
  for (const Eigen::Vector4d& u : plan->inputs)  // [f_fx f_fz f_rx f_rz]
    for (int pair = 0; pair < 2; ++pair)
      if (u(2 * pair + 1) > 1.0) rho = std::max(rho, std::abs(u(2 * pair)) / u(2 * pair + 1));
  const double cone = std::sqrt(std::max(0.0, d.friction * d.friction - rho * rho));
  limits.force_ratio_max = std::min(limits.force_ratio_max, cone);
  // The trunk top's centre (the base origin's y, its roll turning the top about the CoM) under
  // the ball's centre: base_y = y_b + (r + h) sin φ_h, h the CoM-to-top height (model/ball.h).
  const LateralStart& s = d.lateral_start;
  const double wanted = plan->ball_hit_y +
                        (d.ball.radius + d.ball.contact_height) * std::sin(plan->hit_roll) -
                        s.base_offset;
  const Vector6d& x0 = plan->states.front();  // [x, z, θ, ẋ, ż, θ̇]
  const Vector6d& xt = plan->states.back();
  plan->lateral = PlanLateralMotion(limits, d.ball.gravity, s.y, s.vy, s.y_feet, x0(1), x0(4),
                                    xt(1), xt(4), plan->t_takeoff - plan->t_jump,
                                    plan->t_hit - plan->t_takeoff, wanted);
}

bool VerifyPlan(const JumpProblem& problem, const RobotParams& robot, Plan* plan) {
  const JumpProblemData& d = problem.data();
  const JumpRequest& req = problem.request();
  const int N = problem.knots();
  const double g = d.ball.gravity;
  plan->max_violation = problem.MaxViolation(plan->solution.data());

  const std::vector<Vector6d> roll = RollOut(problem, *plan);
  const double dur = plan->t_hit - plan->t_takeoff;
  Vector6d hit;
  PlanarFlight(roll[N - 1].data(), dur, g, hit.data());
  plan->hit_state = hit;

  // The ball at the hit, in the trunk frame: on the top surface, within the trunk's length.
  const double p0[2] = {req.ball_x, req.ball_z}, v0[2] = {req.ball_vx, req.ball_vz};
  double pb[2], vb[2];
  BallisticState(p0, v0, g, plan->t_hit, pb, vb);
  plan->ball_hit_position = {pb[0], pb[1]};
  const double c = std::cos(hit[2]), s = std::sin(hit[2]);
  const double dx = pb[0] - hit[0], dz = pb[1] - hit[1];
  const double l = c * dx - s * dz, h = s * dx + c * dz;
  const double surface_error = std::abs(h - (d.ball.contact_height + d.ball.radius));
  double v_out[2], approach;
  CollideBall(d.ball, hit.data(), l, vb, v_out, &approach);
  plan->ball_velocity_after_hit = {v_out[0], v_out[1]};
  const double z_land = req.target_z + d.ball.radius;
  const double tau = LandingTime(pb[1], v_out[1], z_land, g);
  if (std::isfinite(tau)) {
    plan->predicted_landing = {pb[0] + v_out[0] * tau, req.target_z};
    plan->landing_error = std::hypot(plan->predicted_landing[0] - req.target_x, surface_error);
  } else {
    plan->predicted_landing = {std::nan(""), std::nan("")};
    plan->landing_error = std::numeric_limits<double>::infinity();
  }

  // No ball–trunk contact before the hit.
  plan->early_contact =
      TouchesTrunkBeforeHit(problem, robot, *plan, roll, [&](double t, double* p) {
        double v[2];
        BallisticState(p0, v0, g, t, p, v);
      });
  const double a = 0.5 * robot.trunk_length, ox = -robot.takeoff_com_x;
  const bool on_trunk = std::abs(l - ox) <= a;
  const BallRelease release = ReleaseOf(req);
  if (std::isfinite(tau))
    plan->lateral_landing_gain = -(1.0 + d.ball.restitution) * std::max(-approach, 0.0) * tau;
  // The lateral part (Plan's comment): a level hit keeps k_t of the ball's v_y (the trunk's
  // contact point has no planned lateral speed); the roll makes up the rest to target_y.
  plan->ball_hit_y = req.ball_y + req.ball_vy * plan->t_hit;
  plan->level_landing_y = plan->ball_hit_y;
  if (std::isfinite(tau)) plan->level_landing_y += d.ball.tangential_keep * req.ball_vy * tau;
  plan->lateral_shift = req.target_y - plan->level_landing_y;
  plan->hit_roll = plan->lateral_shift != 0.0 && plan->lateral_landing_gain < 0.0
                       ? plan->lateral_shift / plan->lateral_landing_gain
                       : 0.0;
  PlanLateral(d, plan);
  SetLandingGradient(LandingGradientOf(d.ball, release, roll[N - 1].data(), plan->t_takeoff,
                                       plan->t_hit, d.params.flight_max, z_land),
                     plan);
  return plan->max_violation <= d.params.constraint_tolerance &&
         plan->landing_error <= d.params.landing_tolerance && !plan->early_contact && on_trunk &&
         approach < 0.0;
}

bool VerifyPlanInAir(const JumpProblem& problem, const RobotParams& robot, const BallFlight& flight,
                     const JumpRequest& request, double tolerance, Plan* plan) {
  const JumpProblemData& d = problem.data();
  const int N = problem.knots();
  const double g = d.ball.gravity;
  plan->max_violation = problem.MaxViolation(plan->solution.data());

  const std::vector<Vector6d> roll = RollOut(problem, *plan);
  Vector6d hit;
  PlanarFlight(roll[N - 1].data(), plan->t_hit - plan->t_takeoff, g, hit.data());
  plan->hit_state = hit;

  // The true ball at the hit, flown with drag from its release; in the trunk frame there.
  const Eigen::Vector3d p0(request.ball_x, 0.0, request.ball_z);
  const Eigen::Vector3d v0(request.ball_vx, 0.0, request.ball_vz);
  Eigen::Vector3d p = p0, v = v0;
  PropagateBall(flight, plan->t_hit, &p, &v);
  plan->ball_hit_position = {p.x(), p.z()};
  const double c = std::cos(hit[2]), s = std::sin(hit[2]);
  const double dx = p.x() - hit[0], dz = p.z() - hit[1];
  const double l = c * dx - s * dz, h = s * dx + c * dz;
  const double surface_error = std::abs(h - (d.ball.contact_height + d.ball.radius));
  const double vb[2] = {v.x(), v.z()};
  double v_out[2], approach;
  CollideBall(d.ball, hit.data(), l, vb, v_out, &approach);
  plan->ball_velocity_after_hit = {v_out[0], v_out[1]};

  // The drag flight after the hit, down through z_land (10 s: far beyond any bump).
  const double z_land = request.target_z + d.ball.radius;
  v = Eigen::Vector3d(v_out[0], 0.0, v_out[1]);
  double tau = 0.0;
  if (BallDescendsThrough(flight, z_land, 10.0, &p, &v, &tau)) {
    plan->predicted_landing = {p.x(), request.target_z};
    plan->landing_error = std::hypot(p.x() - request.target_x, surface_error);
    plan->lateral_landing_gain = -(1.0 + d.ball.restitution) * std::max(-approach, 0.0) * tau;
  } else {
    plan->predicted_landing = {std::nan(""), std::nan("")};
    plan->landing_error = std::numeric_limits<double>::infinity();
  }

  // No ball–trunk contact before the hit, on the drag path (propagated sample to sample).
  Eigen::Vector3d pt = p0, vt = v0;
  double t_ball = 0.0;
  plan->early_contact =
      TouchesTrunkBeforeHit(problem, robot, *plan, roll, [&](double t, double* out) {
        PropagateBall(flight, t - t_ball, &pt, &vt);
        t_ball = t;
        out[0] = pt.x(), out[1] = pt.z();
      });
  const double a = 0.5 * robot.trunk_length, ox = -robot.takeoff_com_x;
  const bool on_trunk = std::abs(l - ox) <= a;
  // ∂ landing / ∂ take-off of the NLP's ballistic ball (its virtual release).
  const JumpRequest& nlp = problem.request();
  const BallRelease release = ReleaseOf(nlp);
  SetLandingGradient(LandingGradientOf(d.ball, release, roll[N - 1].data(), plan->t_takeoff,
                                       plan->t_hit, d.params.flight_max,
                                       nlp.target_z + d.ball.radius),
                     plan);
  return plan->max_violation <= d.params.constraint_tolerance && plan->landing_error <= tolerance &&
         !plan->early_contact && on_trunk && approach < 0.0;
}

}  // namespace bbq
