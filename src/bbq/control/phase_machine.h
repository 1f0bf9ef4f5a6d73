// The episode logic: which controller runs when, and what happened (for the summary).
//
//   stand ─> crouch ─(ball released)─> plan ─(plan ready by t_j)─> ready ─(t_j)─> jump
//     ─(take-off)─> flight ─(touchdown)─> land ─> squat ─> rest
//   plan ─(infeasible / failed / late / not crouched at the release)─> hold
//
// Phases and their controllers:
//   stand, crouch  StandController (control/stand.h): rise to the stance, lower to the crouch,
//                  hold it ("crouch" once the stand controller lowers or waits).
//   plan           crouch held; the ball is falling and the plan is not available yet.
//   ready          crouch held; the plan is available, waiting for the jump start t_j.
//   jump           the injected JumpController (convex MPC, or PlanFeedforwardJump).
//   flight         FlightController (control/flight.h), impedance from t_hit + delay.
//   land, squat, rest   LandController (control/land.h) stages.
//   hold           no jump: the crouch is held indefinitely; events().no_jump_reason says why.
//
// Time. Every time in EpisodeEvents is on the RobotState clock (s) unless named *_after
// (s after the release). The plan's times are after the release: t_rel = state.t − release_time.
//
// Planning is honest about time. ReleaseBall runs the injected planner at once (the owner's
// simulated clock stands still meanwhile) but the plan takes effect in simulated time only at
//   release_time + ready_after,   ready_after = PlanningLatency(params.phases, plan)
// (the planning-latency model: the plan's measured thread-CPU time floored at planning_budget,
// or a fixed latency; never the host's wall clock, so an episode does not depend on how busy
// the machine is). The jump
// goes ahead only if the plan is solved, ready_after <= plan.t_jump (ready by t_j), and the
// robot had reached the crouch (the planner's initial state) at the release.
//
// Take-off: on the first jump tick with t_rel >= t_takeoff − takeoff_window and no foot in
// contact (trigger kFeetOff), or with t_rel >= t_takeoff − command_latency (kTime: the stance
// plan is over once the torques sent now arrive; the MPC has no reference left). The window keeps a
// contact flicker early in the push from ending the stance. Landing: on the first flight tick with
// a foot in contact, at least min_flight_time after the robot became airborne (all feet off), so
// that a foot still leaving the ground at take-off is not a landing; or, if it never became
// airborne, once t_rel >= t_hit. Rest: by time, once the land controller's squat is over.
//
// Take-off state: MeasuredPlanarState(state) (control/base_state.h) at the first tick at or
// after the plan's t_takeoff (the stance may end earlier: feet off, or the command latency),
// the planner's [x, z, θ, ẋ, ż, θ̇] of the whole-robot CoM with the locked pitch rate
// L_y / I_yy: what the ballistic flight keeps (the CoM's motion, the angular momentum).
//
// Compute allocates nothing on the heap (beyond what the injected jump controller does);
// ReleaseBall does (the planner, the plan, the messages).
#pragma once

#include <array>
#include <functional>
#include <string>
#include <string_view>

#include "bbq/control/flight.h"
#include "bbq/control/jump_controller.h"
#include "bbq/control/land.h"
#include "bbq/control/params.h"
#include "bbq/control/robot_state.h"
#include "bbq/control/stand.h"
#include "bbq/model/params.h"
#include "bbq/plan/jump_problem.h"
#include "bbq/plan/plan.h"

namespace bbq {

enum class EpisodePhase {
  kStand,
  kCrouch,
  kPlan,
  kReady,
  kJump,
  kFlight,
  kLand,
  kSquat,
  kRest,
  kHold
};
// "stand", "crouch", "plan", "ready", "jump", "flight", "land", "squat", "rest", "hold".
const char* ToString(EpisodePhase phase);

enum class TakeoffTrigger { kNone, kFeetOff, kTime };
const char* ToString(TakeoffTrigger trigger);  // "none", "feet_off", "time"

struct PhaseTransition {
  double t = 0.0;  // s, RobotState clock
  EpisodePhase from = EpisodePhase::kStand, to = EpisodePhase::kStand;
};

struct EpisodeEvents {
  static constexpr int kMaxTransitions = 16;

  bool released = false;
  double release_time = 0.0;  // s
  JumpRequest request;
  bool crouched_at_release = false;
  // The plan (the plan itself: PhaseMachine::plan()).
  bool planned = false;
  PlanStatus plan_status = PlanStatus::kFailed;
  std::string plan_message;
  double plan_solve_ms = 0.0, plan_cpu_ms = 0.0;  // as measured by the planner
  double plan_ready_after = 0.0;                  // s after release: PlanningLatency()
  bool jump_allowed = false;
  std::string no_jump_reason;  // empty iff jump_allowed
  // What happened.
  bool jumped = false;
  double jump_time = 0.0;  // s, first jump tick
  bool took_off = false;
  double takeoff_time = 0.0;  // s
  TakeoffTrigger takeoff_trigger = TakeoffTrigger::kNone;
  // MeasuredPlanarState at the plan's take-off time (the first tick at or after it, W): the
  // state to compare with the plan's, whichever tick ended the stance.
  Vector6d takeoff_state = Vector6d::Zero();
  bool takeoff_state_recorded = false;
  bool airborne = false;       // all feet left the ground after take-off
  double airborne_time = 0.0;  // s
  bool landed = false;
  double touchdown_time = 0.0;  // s
  std::array<bool, kNumLegs> touchdown_contact = {false, false, false, false};
  bool rested = false;
  double rest_time = 0.0;  // s
  // Phase changes in order (the first kMaxTransitions; there are at most 9 in an episode).
  std::array<PhaseTransition, kMaxTransitions> transitions{};
  int num_transitions = 0;
};

// The planner as the owner runs it: a request in, a plan out (status says whether it worked;
// the callable should not throw, but an exception is caught and recorded as a failed plan).
using PlannerFn = std::function<Plan(const JumpRequest&)>;

// The planning-latency model (PhaseParams::planning_latency): s after the release at which
// `plan` is available. "measured": max(plan.cpu_ms, planning_budget); "fixed":
// planning_latency_fixed.
double PlanningLatency(const PhaseParams& params, const Plan& plan);

class PhaseMachine {
 public:
  // `jump` must outlive the machine. Throws std::invalid_argument for a bad planning_latency or
  // an unreachable stand/land height.
  PhaseMachine(const ControlParams& params, const RobotParams& robot, const WorldParams& world,
               JumpController& jump, PlannerFn planner);

  // The ball was (or will be) released at t_release (s, RobotState clock) with `request` in
  // the planner's frame. Runs the planner now and decides whether the jump may go ahead; the
  // phases follow in simulated time. Throws std::logic_error on a second call.
  void ReleaseBall(double t_release, const JumpRequest& request);

  // One control tick. No heap allocation.
  JointCommand Compute(const RobotState& state);

  EpisodePhase phase() const { return phase_; }
  std::string_view Phase() const { return ToString(phase_); }
  const EpisodeEvents& events() const { return events_; }
  // The plan of the release (status kFailed with an empty message before it).
  const Plan& plan() const { return plan_; }
  const StandController& stand() const { return stand_; }
  const FlightController& flight() const { return flight_; }

  // Saved starts (sim.start: saved, sim/episode.h): the machine's whole state before the
  // release (stand controller, phase, events so far), copied out and put back into a machine
  // built with the same parameters. Only the stand controller has run before the release; the
  // jump, flight and land controllers and the planner are untouched until then.
  // SavePreRelease and RestorePreRelease throw std::logic_error once the ball is released.
  struct PreRelease {
    StandController stand;
    EpisodeEvents events;
    EpisodePhase phase;
    bool stand_begun;
  };
  PreRelease SavePreRelease() const;
  void RestorePreRelease(const PreRelease& state);
  const LandController& land() const { return land_; }

 private:
  void Enter(EpisodePhase to, double t);
  // The achieved take-off state: at the first tick at or after the plan's t_takeoff.
  void RecordTakeoffState(const RobotState& state, double t_rel);
  // Phase changes due at this tick (several may cascade within one tick).
  void Advance(const RobotState& state);

  ControlParams params_;
  double latency_;  // s, the loop latency the controllers compensate (command_latency, >= 0)
  JumpController& jump_;
  PlannerFn planner_;
  StandController stand_;
  FlightController flight_;
  LandController land_;
  Plan plan_;
  EpisodeEvents events_;
  EpisodePhase phase_ = EpisodePhase::kStand;
  bool stand_begun_ = false;
};

}  // namespace bbq
