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
// plane (it does not step sideways); the trunk moves sideways in the stance and flies on
// (Plan::lateral, model/lateral_motion.h), so the ball must come down over the trunk top where
// that motion can take it: its centre at the hit within L = trunk_half_width −
// planner.lateral_margin of the top's centre; and the target's lateral shift from a level hit
// must be made by a trunk roll at the hit within planner.max_hit_roll (Plan::hit_roll). With
// a lateral limit 0 there is no motion and the top's centre stays at y = 0.
// InfeasibilityReason's reach test: empty unless |y_b(t) − y_feet| > LateralReachMax over the
// whole hit window the hit envelope and the ball's height allow (a necessary condition).
// LateralReason: the rule on a plan's own hit (t_h, hit_roll, lateral; VerifyPlan filled them):
// empty if it holds, else why not, e.g. "the ball is 6.1 cm to the side of the trunk top's
// centre at the hit; the trunk top reaches 5.0 cm (...)". JumpPlanner refuses such a plan
// as kInfeasible before any jump.
double LateralReach(const JumpProblemData& data);  // m, L (the trunk top's own)
// The largest reach with the trunk's sideways motion (Plan::lateral; L without it), m, from
// LateralReachCentre (the stance feet's middle y; 0 without the motion), and the words that
// say what limits it.
double LateralReachMax(const JumpProblemData& data);
double LateralReachCentre(const JumpProblemData& data);
std::string LateralReachWords(const JumpProblemData& data);
std::string LateralReason(const JumpProblemData& data, const JumpRequest& request,
                          const Plan& plan);

}  // namespace bbq
