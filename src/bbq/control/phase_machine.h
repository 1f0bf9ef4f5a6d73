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
// Re-planning (the estimated ball; control.replan). After the first plan, Replan(t_now,
// t_origin, request) while in ready or jump runs the injected re-planner (warm, from the current
// plan) at once; its plan acts from t_now + ReplanLatency (the same honesty as the first plan)
// and only if it is solved and in time:
//   ready (before the jump): ready by its own jump start (the request keeps the current plan's
//     t_j unless it must move), else "late";
//   jump (mid-stance, from the measured state): ready at least command_latency +
//     replan.min_stance_left before the take-off of the current plan and of the new one.
// A failed, late or rejected re-plan keeps the current plan. One re-plan at a time: while one
// is pending (computed, not yet acting: the planner is busy) Replan refuses (kBusy, not logged).
// The switch happens at the first tick at or after its ready time, before the tick's phase
// changes and controllers (JumpController::AdoptNext: the MPC takes the new reference); a
// pending re-plan still waiting when its phase ends (take-off) is dropped. Every re-plan that
// ran is logged in EpisodeEvents::replans.
//
// Plan clock. The current plan's times are from its origin (plan_origin(), RobotState
// clock): the release for a plan of ReleaseBall, the estimate's time for PlanBall and a
// re-plan. Every t_rel above is state.t − plan_origin().
//
// Compute allocates nothing on the heap (beyond what the injected jump controller does);
// ReleaseBall, PlanBall and Replan do (the planner, the plan, the messages, the log).
#pragma once

#include <array>
#include <functional>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "bbq/control/flight.h"
#include "bbq/control/jump_controller.h"
#include "bbq/control/land.h"
#include "bbq/control/params.h"
#include "bbq/control/robot_state.h"
#include "bbq/control/stand.h"
#include "bbq/model/jump_request.h"
#include "bbq/model/params.h"
#include "bbq/plan/plan.h"
#include "bbq/plan/planner.h"  // PlanStart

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

enum class ReplanOutcome { kPending, kAdopted, kFailed, kLate, kRejected, kDropped };
// "pending", "adopted", "failed", "late", "rejected", "dropped".
const char* ToString(ReplanOutcome outcome);

// One re-plan that ran (PhaseMachine::Replan). Times on the RobotState clock.
struct ReplanRecord {
  double t = 0.0;           // s, when it ran
  double t_origin = 0.0;    // s, its request's time origin (the estimate's time)
  double ready_time = 0.0;  // s, t + ReplanLatency: when it could act
  bool in_stance = false;   // ran during the jump (from the measured state)
  double solve_ms = 0.0, cpu_ms = 0.0;  // as measured by the planner
  double modelled_ms = 0.0;             // ModelledPlanningMs of its work
  PlanStatus status = PlanStatus::kFailed;
  std::string message;  // the plan's, or why it was not adopted
  ReplanOutcome outcome = ReplanOutcome::kPending;
  // New − current plan (s on the RobotState clock; the take-off state, W); zero if not solved.
  double d_t_jump = 0.0, d_t_takeoff = 0.0;
  Vector6d d_takeoff_state = Vector6d::Zero();
  // N·m: |Δτ| (all 12 joints) from the tick before the switch to the switch tick (stance only;
  // NaN if not adopted in the stance).
  double switch_torque_step = std::numeric_limits<double>::quiet_NaN();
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
  double plan_modelled_ms = 0.0;                  // ModelledPlanningMs of its work
  // s after the plan's origin (the release for ReleaseBall): PlanningLatency() (PlanBall: plus
  // the time from the origin to when it ran).
  double plan_ready_after = 0.0;
  bool first_plan_late = false;  // plan_ready_after > its t_jump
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
  // Re-planning: the origin of the first plan (s; release_time for ReleaseBall), every
  // re-plan in order, and the largest |Δτ| between consecutive jump ticks without a switch
  // (N·m: what the MPC changes from tick to tick, to compare switch_torque_step with).
  double first_plan_origin = 0.0;
  double first_plan_time = 0.0;  // s, when the first plan ran
  std::vector<ReplanRecord> replans;
  int replans_adopted = 0;
  double max_stance_torque_step = 0.0;
};

// The planner as the owner runs it: a request and the robot's start in, a plan out (status
// says whether it worked; the callable should not throw, but an exception is caught and
// recorded as a failed plan). JumpPlanner::Solve(request, start).
using PlannerFn = std::function<Plan(const JumpRequest& request, const PlanStart& start)>;
// The re-planner: a request on its own clock from `start`, warm-started from the current plan
// `previous` whose origin is `shift` s before the request's (JumpPlanner::SolveWarm).
using ReplannerFn = std::function<Plan(const JumpRequest& request, const PlanStart& start,
                                       const Plan& previous, double shift)>;

// The modelled computing time of a plan's work (ms): its solver runs and each solver's
// iterations at PhaseParams' costs. A function of the plan alone: the same on every machine.
double ModelledPlanningMs(const PhaseParams& params, const PlanWork& work);
// The planning-latency model (PhaseParams::planning_latency): s after the release at which
// `plan` is available. "modelled": max(ModelledPlanningMs(plan.work), planning_budget);
// "measured": max(plan.cpu_ms, planning_budget); "fixed": planning_latency_fixed.
double PlanningLatency(const PhaseParams& params, const Plan& plan);
// The same for a re-plan (s after it started), with replan.budget as the floor ("modelled",
// "measured") or the whole latency ("fixed").
double ReplanLatency(const ControlParams& params, const Plan& plan);

class PhaseMachine {
 public:
  // `jump` must outlive the machine. Throws std::invalid_argument for a bad planning_latency or
  // an unreachable stand/land height.
  PhaseMachine(const ControlParams& params, const RobotParams& robot, const WorldParams& world,
               JumpController& jump, PlannerFn planner, ReplannerFn replanner = nullptr);

  // The ball was (or will be) released at t_release (s, RobotState clock) with `request` in
  // the planner's frame. Runs the planner now from `start` (the robot as measured then, in the
  // same frame) and decides whether the jump may go ahead; the phases follow in simulated time.
  // Throws std::logic_error on a second call.
  void ReleaseBall(double t_release, const JumpRequest& request, const PlanStart& start);
  // The estimated ball's first plan: run at t_now (s) from the estimate at t_origin (<= t_now;
  // the request's clock), the ball's release estimated at t_release. The plan acts from
  // t_now + PlanningLatency, i.e. plan_ready_after = t_now − t_origin + PlanningLatency on
  // the plan's clock; the robot must be crouched at t_now. ReleaseBall(t, r) is
  // PlanBall(t, t, t, r, start). Throws std::logic_error on a second call (either).
  void PlanBall(double t_release, double t_now, double t_origin, const JumpRequest& request,
                const PlanStart& start);
  // No jump for this ball (the loop refused it before any plan, e.g. never trusted in time):
  // the crouch is held, events().no_jump_reason = reason. Throws std::logic_error once planned.
  void RefuseBall(double t_now, const std::string& reason);

  enum class ReplanResult { kRan, kBusy, kNotNow };
  // A re-plan at t_now (s) of `request` from `start` (its clock from t_origin, s; its t_jump
  // and stance_done, and the start — the crouch, or the robot now in the stance — set by the
  // caller). kNotNow: no jump allowed or not in ready/jump
  // (nothing ran); kBusy: a re-plan is pending (nothing ran); kRan: logged in
  // events().replans (its outcome pending until it acts). Throws std::logic_error without a
  // re-planner.
  ReplanResult Replan(double t_now, double t_origin, const JumpRequest& request,
                      const PlanStart& start);
  // Whether Replan would run now (not kBusy / kNotNow).
  bool CanReplan() const;
  double plan_origin() const { return origin_; }

  // One control tick. No heap allocation.
  JointCommand Compute(const RobotState& state);

  EpisodePhase phase() const { return phase_; }
  std::string_view Phase() const { return ToString(phase_); }
  const EpisodeEvents& events() const { return events_; }
  // The plan of the release (status kFailed with an empty message before it).
  // The current plan (the latest adopted; status kFailed with an empty message before it).
  const Plan& plan() const { return plan_; }
  const StandController& stand() const { return stand_; }
  const FlightController& flight() const { return flight_; }

  // Saved starts (sim.start: saved, system/episode.h): the machine's whole state before the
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
  // The pending re-plan at this tick: adopted if due and still in time, dropped if its phase
  // ended. Returns true if it was adopted in the stance (the switch tick).
  bool AdoptPending(double t);
  // The jump controller's tick, with the torque steps recorded.
  JointCommand JumpCompute(const RobotState& state);

  ControlParams params_;
  double latency_;  // s, the loop latency the controllers compensate (command_latency, >= 0)
  JumpController& jump_;
  PlannerFn planner_;
  ReplannerFn replanner_;
  StandController stand_;
  FlightController flight_;
  LandController land_;
  Plan plan_;
  double origin_ = 0.0;  // s, RobotState clock: t = 0 of plan_
  // The pending re-plan (computed, acting from pending_ready_).
  bool pending_ = false;
  Plan pending_plan_;
  double pending_origin_ = 0.0, pending_ready_ = 0.0;
  bool pending_in_stance_ = false;
  size_t pending_index_ = 0;  // in events_.replans
  bool switched_ = false;     // this tick adopted a re-plan in the stance
  JointCommand last_jump_command_;
  bool have_last_jump_command_ = false;
  EpisodeEvents events_;
  EpisodePhase phase_ = EpisodePhase::kStand;
  bool stand_begun_ = false;
};

}  // namespace bbq
