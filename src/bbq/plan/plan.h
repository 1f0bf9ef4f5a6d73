// A jump plan: what the planner found, and what the controllers track.
// Times are from the ball's release (t = 0). States are planar [x, z, θ, ẋ, ż, θ̇] of the CoM.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "bbq/model/lateral_motion.h"

namespace bbq {

using Vector6d = Eigen::Matrix<double, 6, 1>;

enum class PlanStatus { kSolved, kInfeasible, kFailed };
const char* ToString(PlanStatus s);

// Which side of the ball's descent the robot rests on after its landing (JumpProblem's
// clearance rows; "none", "ahead", "behind").
enum class Clearance { kNone, kAhead, kBehind };
const char* ToString(Clearance c);

// The planner's work for one request: every solver run it made (the attempts, the fallback,
// the keep-clear and drag re-solves) and their iterations, by solver. Unlike its CPU time it
// does not depend on the machine or its load: control/phase_machine.h's "modelled" planning
// latency charges it at fixed costs.
struct PlanWork {
  int solves = 0;            // all solver runs
  int ipopt_solves = 0;      // of which IPOPT's
  int fast_iterations = 0;   // of FastSolver (and any other non-IPOPT solver)
  int ipopt_iterations = 0;  // of IPOPT (the reference, or the fallback)
};

struct Plan {
  PlanStatus status = PlanStatus::kFailed;
  std::string message;        // why, when not solved
  std::string solver;         // "ipopt" | "fast"
  double solve_ms = 0.0;      // elapsed time of all attempts
  double cpu_ms = 0.0;        // CPU time of the planning thread over all attempts
  int iterations = 0;         // of the attempt that succeeded (or the last one)
  int attempts = 0;
  PlanWork work;  // the whole request's (JumpPlanner::Solve, SolveWarm)
  double cost = 0.0;

  double t_jump = 0.0, t_takeoff = 0.0, t_hit = 0.0;  // s
  double l_hit = 0.0, pitch_hit = 0.0;                // m, rad
  Vector6d takeoff_state = Vector6d::Zero(), hit_state = Vector6d::Zero();
  Eigen::Vector2d ball_hit_position = Eigen::Vector2d::Zero();
  Eigen::Vector2d ball_velocity_after_hit = Eigen::Vector2d::Zero();
  Eigen::Vector2d predicted_landing = Eigen::Vector2d::Zero();
  // ∂ landing x / ∂ take-off state (m per unit of [x, z, θ, ẋ, ż, θ̇]) of the flight model
  // (model/landing.h): how a take-off error moves the landing; the jump MPC's terminal cost.
  Vector6d landing_gradient = Vector6d::Zero();
  // Empty, or why the flight model has no gradient at this plan (model/landing.h: "no hit", "no
  // landing", "grazing hit"); landing_gradient is then zero.
  std::string landing_gradient_failure;
  // ∂ landing y / ∂ roll at the hit (m/rad): a roll φ tilts the trunk's normal by −φ along y,
  // so the ball leaves with v_y = −Δv_n φ and lands −Δv_n τ_e φ aside (Δv_n = (1 + e) × the
  // approach speed, τ_e its flight time). The planar planner keeps φ = 0; the MPC holds it.
  double lateral_landing_gain = 0.0;
  // The lateral part of the request (JumpRequest y; the lateral rule of plan/prechecks.h). The
  // planar plan is in the robot's sagittal plane y = 0: the ball meets the trunk top at
  // ball_hit_y across it (the top is flat, so the planar hit is the same anywhere along its
  // width), leaves with k_t v_y sideways and, after a level hit (no roll), lands at
  // level_landing_y. The wanted lateral shift target_y − level_landing_y is made by the roll
  // φ_h = hit_roll = lateral_shift / lateral_landing_gain at the hit (the jump MPC's terminal
  // target). The robot does not step: its trunk moves sideways in the stance and flies on
  // (`lateral`, model/lateral_motion.h) to put the trunk top's centre under the ball at the hit.
  double ball_hit_y = 0.0;       // m, y_b + v_y t_h
  double level_landing_y = 0.0;  // m, ball_hit_y + k_t v_y τ (τ: the flight after the hit)
  double lateral_shift = 0.0;    // m, target_y − level_landing_y
  double hit_roll = 0.0;         // rad, φ_h (0 when no shift is wanted)
  // The CoM's sideways motion from the start (JumpProblemData::lateral_start) at t_jump: its
  // `wanted` y at the hit puts the trunk top's centre under the ball there, its hit_y is what
  // the planner's lateral limits allow. lateral_moves false (a limit 0): no motion, the trunk
  // top stays at y = 0 and the reach is the trunk top's alone (the MPC holds y = 0).
  bool lateral_moves = false;
  LateralMotion lateral;
  Eigen::Vector2d foot_front = Eigen::Vector2d::Zero(), foot_rear = Eigen::Vector2d::Zero();

  // Keeping clear (JumpProblem's clearance rows, planner.h): the side of the ball's descent the
  // plan keeps the landed robot on (kNone: no side was needed), whether the descent comes
  // below the robot's top at all, the predicted rest CoM x, the ball's x where it descends
  // through the robot's top, and the distance kept beyond r + planner.clearance_margin (m, the
  // larger of the two sides; ≥ 0 is clear); clearance_refused: kInfeasible because no plan
  // keeps clear (planner.keep_clear).
  Clearance clearance = Clearance::kNone;
  bool clearance_applies = false, clearance_refused = false;
  double rest_x = 0.0, descent_x = 0.0, clearance_kept = 0.0;

  // The model used (enough to re-check the plan independently).
  double restitution = 0.0, tangential_keep = 1.0, ball_radius = 0.0, contact_height = 0.0;
  double gravity = 0.0, friction = 0.0, mass = 0.0, inertia = 0.0;

  // Stance trajectory on the knots: t[k], states[k] (N), inputs[k] (N − 1, [f_fx f_fz f_rx f_rz]).
  std::vector<double> t;
  std::vector<Vector6d> states;
  std::vector<Eigen::Vector4d> inputs;

  // The independent check (DESIGN.md §4).
  double max_violation = 0.0;   // bounds and constraints
  double landing_error = 0.0;   // m, forward simulation vs target
  bool early_contact = false;   // ball touched the trunk before t_hit

  // Air (air.enabled; JumpPlanner's drag correction, planner.h). Empty / 0 in vacuum. With the
  // correction the check above is against the drag flight (VerifyPlanInAir): landing_error,
  // predicted_landing, ball_hit_position, ball_velocity_after_hit are the drag flight's.
  int drag_iterations = 0;             // warm re-plans the correction made
  std::vector<double> drag_residuals;  // m, drag flight's landing error after each NLP solve
  // m, the drag flight's landing error of this plan (the last residual); without compensation
  // (planner.drag_compensation false) what the drag does to the vacuum plan (for the record).
  double drag_landing_error = 0.0;
  double drag_target_shift = 0.0;  // m, NLP target x − true target x (warm starts reuse it)

  // The raw decision vector and multipliers (JumpProblem layout), for warm starts.
  std::vector<double> solution, multipliers, bound_multipliers_lo, bound_multipliers_hi;
};

}  // namespace bbq
