// Cheap necessary conditions for a jump request, checked before any solver (DESIGN.md §4).
//
// Each condition bounds a quantity every point of the jump NLP (plan/jump_problem.h) must have —
// from its variable bounds, the take-off knot's leg reach, the flight rows and the collision law
// (model/ball.h) — and refuses the request when the ball or the target lies outside. They are
// NECESSARY: a request they refuse has no feasible point in the NLP, so no solver could plan it;
// a request they pass may still be infeasible (the solver decides). Relaxations only widen the
// bounds (e.g. quantities coupled through θ_h are bounded independently), never narrow them.
// tests/plan/test_prechecks.cc checks that the paper grid and the shipped case files pass.
#pragma once

#include <string>

#include "bbq/plan/jump_problem.h"
#include "bbq/plan/plan.h"

namespace bbq {

// What a hit can possibly be, whatever the ball: the envelope of the NLP's hit event.
struct HitEnvelope {
  double t_lo = 0.0, t_hi = 0.0;    // s, hit time window (from the release)
  double z_lo = 0.0, z_hi = 0.0;    // m, ball centre height at any hit
  double x_lo = 0.0, x_hi = 0.0;    // m, ball centre x at any hit
  double vx_lo = 0.0, vx_hi = 0.0;  // m/s, contact-point velocity of the trunk at the hit
  double vz_lo = 0.0, vz_hi = 0.0;
  double pitch_lo = 0.0, pitch_hi = 0.0;  // rad, θ_h at any hit
  double l_abs_max = 0.0;                 // m, |l_h| bound
  double tau_max = 0.0;                   // s, τ_e bound (ball flight after the hit)
  double descend_speed = 0.0;             // m/s, the ball's least descent speed at the landing
  bool possible() const { return t_lo <= t_hi; }
};

// The hit envelope of `problem`'s bounds and start (its current initial state and feet).
HitEnvelope ComputeHitEnvelope(const JumpProblem& problem);

// Empty if `request` passes every necessary condition for `problem` (its bounds and current
// start); otherwise a sentence saying why no jump can exist. Pure: does not change `problem`
// (its own request is not used). Expects a valid request (ValidateRequest, plan/planner.h).
std::string InfeasibilityReason(const JumpProblem& problem, const JumpRequest& request);

// The lateral rule (README "Lateral offsets"). The planar NLP keeps the robot in its sagittal
// plane y = 0 (it does not step sideways), so the ball must come down over the trunk top: its
// centre at the hit within the reach L = trunk_half_width − planner.lateral_margin,
// |y_b + v_y t_h| <= L; and the target's lateral shift from a level hit must be made by a trunk
// roll at the hit within planner.max_hit_roll (Plan::hit_roll).
// LateralReachReason: empty unless |y_b(t)| > L over the whole hit window the hit envelope
// and the ball's height allow (a necessary condition, like InfeasibilityReason's; it calls it).
// LateralReason: the rule on a plan's own hit (t_h, hit_roll; VerifyPlan filled them): empty if
// it holds, else why not, e.g. "the ball is 6.1 cm to the side at the hit; the trunk top
// reaches 5.0 cm (trunk_width / 2 − planner.lateral_margin)". JumpPlanner refuses such a plan
// as kInfeasible before any jump.
double LateralReach(const JumpProblemData& data);  // m, L
std::string LateralReason(const JumpProblemData& data, const JumpRequest& request,
                          const Plan& plan);

}  // namespace bbq
