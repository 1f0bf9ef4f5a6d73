// Why an episode failed: one cause from the fixed list of issue #12 (the `failure_cause` of
// the episode summary; the batch adds "crashed" and "timed_out" for episodes that never
// returned). Pure: no MuJoCo, no JSON.
//
// Precedence (the first that applies is the cause; an episode can fail in several ways, e.g. a
// missed hit also leaves no landing, and the cause is the earliest link of the chain that broke):
//   1. simulation_error       a Simulation fault (invalid state, non-finite torque) or any
//                             MuJoCo warning (contact buffer full, ...): the physics of the
//                             episode cannot be trusted, whatever else happened.
//   2. plan_infeasible        the planner ran and gave no usable plan: not solved (infeasible,
//                             failed, refused request), or the jump controller rejected it, or
//                             it was malformed.
//   3. plan_late              a usable plan the robot could not start on time: ready after the
//                             jump start t_j, or the robot was not in its crouch (the plan's
//                             start) at the release.
//   4. missed_hit             no jump, or no contact of the ball with the robot.
//   5. second_contact         the ball touched the robot again after the hit contact had ended,
//                             before its landing (system/ball_judge.h).
//   6. fell                   the robot is not upright at the end, or a joint went past its
//                             position limit by more than the tolerance (MuJoCo's limits are
//                             soft: on the robot that is a hard stop, i.e. a crash of the
//                             landing, so it counts with the robot's failures).
//   7. landing_beyond_radius  no landing after the hit (the ball never came down through the
//                             target height), or one farther than success_radius from the target.
//   none                      success.
#pragma once

#include <limits>

namespace bbq {

enum class FailureCause {
  kNone,
  kSimulationError,
  kPlanInfeasible,
  kPlanLate,
  kMissedHit,
  kSecondContact,
  kFell,
  kLandingBeyondRadius,
};
// "none", "simulation_error", "plan_infeasible", "plan_late", "missed_hit", "second_contact",
// "fell", "landing_beyond_radius".
const char* ToString(FailureCause cause);

// What the episode's judges found (the defaults: an episode without a planner, e.g. the stand
// controller alone, has no plan to fail and counts as having jumped).
struct EpisodeOutcome {
  bool simulation_fault = false;
  int mujoco_warnings = 0;
  bool plan_usable = true;  // solved, well formed and accepted by the jump controller
  bool plan_late = false;   // usable, but ready after t_j or the robot not crouched at release
  bool jumped = true;
  bool hit = false;
  bool second_contact = false;
  bool upright = false;
  bool joints_within_limits = true;
  double landing_error_m = std::numeric_limits<double>::quiet_NaN();  // NaN: no landing
  double success_radius = 0.1;                                        // m
};

// The cause by the precedence of the header comment; kNone iff the episode succeeded.
FailureCause ClassifyEpisode(const EpisodeOutcome& outcome);

}  // namespace bbq
