// Jump planner parameters (the NLP of DESIGN.md §4). SI units, times from the ball's release.
#pragma once

#include <string>

#include "bbq/model/lateral_motion.h"

namespace bbq {

struct PlannerParams {
  int knots = 20;                 // N, stance knots from t_j to t_t
  double t_jump = 0.08;           // s, jump start after release (the planning budget)
  // Stance duration and take-off state bounds (chosen deliberately, see DESIGN.md §4).
  double stance_min = 0.10;       // s, t_t - t_j lower bound
  double stance_max = 0.50;       // s, t_t - t_j upper bound
  double flight_min = 0.08;       // s, minimum flight time before the hit (legs clear)
  double flight_max = 0.40;       // s
  double takeoff_vz_min = 1.2;    // m/s: a real jump, not a slow rise (DESIGN.md §4)
  double takeoff_vz_max = 2.0;    // m/s
  double takeoff_vx_max = 1.5;    // m/s, |ẋ| at take-off
  double takeoff_pitch_max = 0.25;      // rad, |θ| at take-off
  // rad/s, |θ̇| at take-off (paper: 0.5). Small on purpose: the trunk rate at take-off is not
  // the whole body's (legs still swing), and in MuJoCo freezing the legs after take-off changed
  // the trunk rate by ~0.3 rad/s; aiming with the take-off pitch angle transfers better.
  double takeoff_pitch_rate_max = 0.1;
  double hit_pitch_max = 0.35;    // rad, |θ_h|
  // |l_h|, the contact point along the trunk from the CoM, as a share of the trunk's half-length
  // (Aliengo, 0.3235 m: 0.22 m).
  double hit_l_fraction = 0.68;  // -
  // Hip-to-foot distance (sagittal) at every stance knot, as a share of the leg length l1 + l2
  // (Aliengo, 0.5 m: 0.18-0.40 m).
  double leg_extension_min = 0.36;  // -
  double leg_extension_max = 0.8;   // -
  double leg_speed_fraction = 0.8;  // -, share of the calf speed limit the leg extension may use
  double force_z_min = 0.0;       // N, per leg pair
  double force_z_max = 500.0;     // N, per leg pair
  double approach_speed_min = 0.3;  // m/s, ball approaching the trunk at the hit
  // The lateral rule (README "Lateral offsets"): the ball's centre at the hit must be over the
  // trunk top, within trunk_width / 2 - lateral_margin of its centre (where the sideways motion
  // below takes it), and the trunk roll at the hit that sends the ball to target_y, |φ_h| <=
  // max_hit_roll; else the request is infeasible.
  double lateral_margin = 0.025;  // m, kept between the ball's centre and the trunk's side
  double max_hit_roll = 0.1;      // rad, |φ_h|
  // The trunk's sideways motion (model/lateral_motion.h): in the stance the feet push sideways
  // with a share of the normal force and the CoM flies on, so that the trunk top's centre is
  // under the ball at the hit, within these limits (any of them 0: no motion, the trunk top
  // stays where the robot stands).
  double lateral_force_ratio_max = 0.3;  // -, |f_y| / Σ f_z (friction)
  double lateral_speed_max = 0.3;        // m/s, |ẏ| at take-off
  double lateral_shift_max = 0.06;       // m, |y − y_feet| at take-off (hip abduction)
  double lateral_deadband = 0.03;        // m, the ball off the top's centre that needs no motion
  LateralLimits lateral_limits() const {
    return {lateral_force_ratio_max, lateral_speed_max, lateral_shift_max, lateral_deadband};
  }
  // Keeping clear (README "Keeping the ball clear of the robot"): a ball sent almost straight
  // up must not fall back onto the landed robot. The rest CoM x after the landing is predicted
  // from the take-off state as x_t + ẋ_t (2 ż_t / g + landing_slide_time)
  // + landing_slide_gain ẋ_t |ẋ_t| (a ballistic flight back to the take-off height, then the
  // landing controller's slide; the two constants fitted on 40 closed-loop grid episodes at
  // 8 ms: residual rms 5 mm, max 16 mm). When the ball's descent would cross the robot's trunk
  // there, the plan is re-solved with the robot kept ahead of it or behind it by
  // clearance_margin, or refused with that reason.
  bool keep_clear = true;
  // The margin covers the ball's real post-hit path (~6 cm off the plan's at the trunk's end):
  // 0.03-0.06 m scanned on the grid's 1101 cases where the descent would cross the trunk,
  // 0.045 m the most successes (README).
  double clearance_margin = 0.045;  // m, between the ball's surface and the trunk's end
  double landing_slide_time = 0.089;  // s
  double landing_slide_gain = 0.051;  // s^2/m
  double cost_scale = 1e-4;       // -, weight of Σ uᵀu
  // Solver limits (every solve is bounded) and retries.
  int max_iterations = 200;
  double max_cpu_s = 0.5;         // s, thread CPU per request: all attempts and the fallback
  double tolerance = 1e-8;        // -, IPOPT tol
  double constraint_tolerance = 1e-6;  // -, independent check on the constraint violation
  double landing_tolerance = 1e-3;     // m, independent forward-simulation check
  int retries = 2;                // -, extra attempts from other initial guesses
  std::string solver = "fast";    // fast (real time; IPOPT as its fallback) | ipopt (reference)
  // FastSolver (plan/fast_solver.h): barrier parameter and interior push of the start.
  double fast_mu_init = 1.0;          // -, μ_0 of a cold start (0.01–1 measured: 1 fewest iterations)
  double fast_warm_mu_init = 1e-6;    // -, μ_0 of a warm start (1e-3–1e-6 measured: 1e-6 best p99)
  double fast_bound_push = 1e-3;      // -, cold start: distance to the bounds, × max(1, |bound|)
  double fast_warm_bound_push = 1e-6; // -, warm start: same, and the floor of the multipliers
  double fast_acceptable_tol = 1e-6;  // -, scaled KKT error accepted when the line search stalls
  // Air (config air.enabled; model/ball_flight.h): the NLP's ball is ballistic; JumpPlanner
  // compensates the drag by an outer correction around it (planner.h). Off (false): the
  // planner assumes vacuum whatever the air (the uncompensated figure of issue #11 §4).
  bool drag_compensation = true;
  double drag_tolerance = 0.005;  // m, the drag flight's landing error a plan must reach
  int drag_iterations = 6;        // -, most warm re-plans of the correction per request

  template <class V>
  void visit(V& v) {
    v("knots", knots, 5, 200, "-");
    v("t_jump", t_jump, 0.0, 5.0, "s");
    v("stance_min", stance_min, 0.01, 2.0, "s");
    v("stance_max", stance_max, 0.01, 2.0, "s");
    v("flight_min", flight_min, 0.0, 2.0, "s");
    v("flight_max", flight_max, 0.0, 2.0, "s");
    v("takeoff_vz_min", takeoff_vz_min, 0.0, 10.0, "m/s");
    v("takeoff_vz_max", takeoff_vz_max, 0.0, 10.0, "m/s");
    v("takeoff_vx_max", takeoff_vx_max, 0.0, 10.0, "m/s");
    v("takeoff_pitch_max", takeoff_pitch_max, 0.0, 1.5, "rad");
    v("takeoff_pitch_rate_max", takeoff_pitch_rate_max, 0.0, 20.0, "rad/s");
    v("hit_pitch_max", hit_pitch_max, 0.0, 1.5, "rad");
    v("hit_l_fraction", hit_l_fraction, 0.0, 1.0, "-");
    v("leg_extension_min", leg_extension_min, 0.0, 1.0, "-");
    v("leg_extension_max", leg_extension_max, 0.0, 1.0, "-");
    v("leg_speed_fraction", leg_speed_fraction, 0.05, 1.0, "-");
    v("force_z_min", force_z_min, 0.0, 10000.0, "N");
    v("force_z_max", force_z_max, 0.0, 10000.0, "N");
    v("approach_speed_min", approach_speed_min, 0.0, 10.0, "m/s");
    v("lateral_margin", lateral_margin, 0.0, 1.0, "m");
    v("max_hit_roll", max_hit_roll, 0.0, 0.5, "rad");
    v("lateral_force_ratio_max", lateral_force_ratio_max, 0.0, 2.0, "-");
    v("lateral_speed_max", lateral_speed_max, 0.0, 3.0, "m/s");
    v("lateral_shift_max", lateral_shift_max, 0.0, 0.3, "m");
    v("lateral_deadband", lateral_deadband, 0.0, 0.3, "m");
    v("keep_clear", keep_clear);
    v("clearance_margin", clearance_margin, 0.0, 1.0, "m");
    v("landing_slide_time", landing_slide_time, 0.0, 2.0, "s");
    v("landing_slide_gain", landing_slide_gain, 0.0, 2.0, "s^2/m");
    v("cost_scale", cost_scale, 1e-12, 1e3, "-");
    v("max_iterations", max_iterations, 1, 100000, "-");
    v("max_cpu_s", max_cpu_s, 1e-3, 600.0, "s");
    v("tolerance", tolerance, 1e-14, 1e-2, "-");
    v("constraint_tolerance", constraint_tolerance, 1e-14, 1.0, "-");
    v("landing_tolerance", landing_tolerance, 1e-9, 1.0, "m");
    v("retries", retries, 0, 10, "-");
    v("solver", solver, {"fast", "ipopt"});
    v("fast_mu_init", fast_mu_init, 1e-12, 1e3, "-");
    v("fast_warm_mu_init", fast_warm_mu_init, 1e-12, 1e3, "-");
    v("fast_bound_push", fast_bound_push, 1e-12, 0.5, "-");
    v("fast_warm_bound_push", fast_warm_bound_push, 1e-12, 0.5, "-");
    v("fast_acceptable_tol", fast_acceptable_tol, 1e-14, 1e-2, "-");
    v("drag_compensation", drag_compensation);
    v("drag_tolerance", drag_tolerance, 1e-6, 1.0, "m");
    v("drag_iterations", drag_iterations, 1, 50, "-");
  }
};

}  // namespace bbq
