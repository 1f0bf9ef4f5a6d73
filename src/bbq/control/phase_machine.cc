#include "bbq/control/phase_machine.h"

#include <algorithm>
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <utility>

#include "bbq/control/base_state.h"

namespace bbq {
namespace {

std::string Format(const char* fmt, double a, double b) {
  char buf[256];
  std::snprintf(buf, sizeof(buf), fmt, a, b);
  return buf;
}

bool AnyContact(const RobotState& s) {
  return std::any_of(s.contact.begin(), s.contact.end(), [](bool c) { return c; });
}

}  // namespace

const char* ToString(EpisodePhase phase) {
  switch (phase) {
    case EpisodePhase::kStand:
      return "stand";
    case EpisodePhase::kCrouch:
      return "crouch";
    case EpisodePhase::kPlan:
      return "plan";
    case EpisodePhase::kReady:
      return "ready";
    case EpisodePhase::kJump:
      return "jump";
    case EpisodePhase::kFlight:
      return "flight";
    case EpisodePhase::kLand:
      return "land";
    case EpisodePhase::kSquat:
      return "squat";
    case EpisodePhase::kRest:
      return "rest";
    case EpisodePhase::kHold:
      return "hold";
  }
  return "?";
}

const char* ToString(ReplanOutcome outcome) {
  switch (outcome) {
    case ReplanOutcome::kPending:
      return "pending";
    case ReplanOutcome::kAdopted:
      return "adopted";
    case ReplanOutcome::kFailed:
      return "failed";
    case ReplanOutcome::kLate:
      return "late";
    case ReplanOutcome::kRejected:
      return "rejected";
    case ReplanOutcome::kDropped:
      return "dropped";
  }
  return "?";
}

const char* ToString(TakeoffTrigger trigger) {
  switch (trigger) {
    case TakeoffTrigger::kNone:
      return "none";
    case TakeoffTrigger::kFeetOff:
      return "feet_off";
    case TakeoffTrigger::kTime:
      return "time";
  }
  return "?";
}

PhaseMachine::PreRelease PhaseMachine::SavePreRelease() const {
  if (events_.released) throw std::logic_error("PhaseMachine::SavePreRelease after the release");
  return PreRelease{stand_, events_, phase_, stand_begun_};
}

void PhaseMachine::RestorePreRelease(const PreRelease& state) {
  if (events_.released || state.events.released)
    throw std::logic_error("PhaseMachine::RestorePreRelease after the release");
  stand_ = state.stand;
  events_ = state.events;
  phase_ = state.phase;
  stand_begun_ = state.stand_begun;
}

double ModelledPlanningMs(const PhaseParams& p, const PlanWork& work) {
  return p.cost_per_fast_solve_ms * (work.solves - work.ipopt_solves) +
         p.cost_per_ipopt_solve_ms * work.ipopt_solves +
         p.cost_per_fast_iteration_ms * work.fast_iterations +
         p.cost_per_ipopt_iteration_ms * work.ipopt_iterations;
}

namespace {

// The latency of `plan` under p's model with `floor` (s): the first plan's or a re-plan's.
double LatencyAbove(const PhaseParams& p, const Plan& plan, double floor) {
  const double ms =
      p.planning_latency == "measured" ? plan.cpu_ms : ModelledPlanningMs(p, plan.work);
  return std::max(1e-3 * ms, floor);
}

}  // namespace

double PlanningLatency(const PhaseParams& p, const Plan& plan) {
  if (p.planning_latency == "fixed") return p.planning_latency_fixed;
  return LatencyAbove(p, plan, p.planning_budget);
}

double ReplanLatency(const ControlParams& p, const Plan& plan) {
  if (p.phases.planning_latency == "fixed") return p.replan.budget;
  return LatencyAbove(p.phases, plan, p.replan.budget);
}

PhaseMachine::PhaseMachine(const ControlParams& params, const RobotParams& robot,
                           const WorldParams& world, JumpController& jump, PlannerFn planner,
                           ReplannerFn replanner)
    : params_(params),
      latency_(std::max(params.phases.command_latency, 0.0)),
      jump_(jump),
      planner_(std::move(planner)),
      replanner_(std::move(replanner)),
      stand_(params.stand, robot, world, latency_),
      flight_(params.flight, robot, latency_),
      land_(params.land, params.jump_mpc, robot, world, latency_) {
  const std::string& model = params.phases.planning_latency;
  if (model != "modelled" && model != "measured" && model != "fixed")
    throw std::invalid_argument("control.phases.planning_latency: \"" + model +
                                "\" is not one of modelled, measured, fixed");
  if (!planner_) throw std::invalid_argument("PhaseMachine: no planner");
}

void PhaseMachine::ReleaseBall(double t_release, const JumpRequest& request,
                               const PlanStart& start) {
  PlanBall(t_release, t_release, t_release, request, start);
}

void PhaseMachine::RefuseBall(double t_now, const std::string& reason) {
  if (events_.released) throw std::logic_error("PhaseMachine::RefuseBall after a plan");
  EpisodeEvents& e = events_;
  e.released = true;
  e.release_time = t_now;
  origin_ = t_now;
  e.first_plan_origin = e.first_plan_time = t_now;
  e.crouched_at_release = stand_begun_ && t_now >= stand_.CrouchTime();
  e.planned = false;
  e.jump_allowed = false;
  e.no_jump_reason = reason;
}

void PhaseMachine::PlanBall(double t_release, double t_now, double t_origin,
                            const JumpRequest& request, const PlanStart& start) {
  if (events_.released) throw std::logic_error("PhaseMachine::ReleaseBall called twice");
  EpisodeEvents& e = events_;
  e.released = true;
  e.release_time = t_release;
  e.request = request;
  e.crouched_at_release = stand_begun_ && t_now >= stand_.CrouchTime();
  origin_ = t_origin;
  e.first_plan_origin = t_origin;
  e.first_plan_time = t_now;

  try {
    plan_ = planner_(request, start);
  } catch (const std::exception& ex) {
    plan_ = Plan{};
    plan_.status = PlanStatus::kFailed;
    plan_.message = std::string("planner threw: ") + ex.what();
  }
  e.planned = true;
  e.plan_status = plan_.status;
  e.plan_message = plan_.message;
  e.plan_solve_ms = plan_.solve_ms;
  e.plan_cpu_ms = plan_.cpu_ms;
  e.plan_modelled_ms = ModelledPlanningMs(params_.phases, plan_.work);
  e.plan_ready_after = (t_now - t_origin) + PlanningLatency(params_.phases, plan_);
  e.first_plan_late = e.plan_ready_after > plan_.t_jump;

  if (plan_.status != PlanStatus::kSolved) {
    e.no_jump_reason = std::string("plan ") + ToString(plan_.status) + ": " + plan_.message;
  } else if (e.plan_ready_after > plan_.t_jump) {
    e.no_jump_reason =
        Format("plan late: ready %.1f ms after the release, the jump was due at %.1f ms",
               1e3 * e.plan_ready_after, 1e3 * plan_.t_jump);
  } else if (!e.crouched_at_release) {
    e.no_jump_reason =
        stand_begun_ ? Format("not crouched: ball released at %.3f s, crouch reached at %.3f s",
                              t_now, stand_.CrouchTime())
                     : std::string("not crouched: ball released before the first control tick");
  } else if (plan_.inputs.empty() || plan_.t_takeoff <= plan_.t_jump ||
             plan_.t_hit < plan_.t_takeoff) {
    e.no_jump_reason = "plan malformed: no stance inputs or times out of order";
  }
  if (e.no_jump_reason.empty()) {
    try {
      jump_.Prepare(plan_, t_origin);
    } catch (const std::exception& ex) {
      e.no_jump_reason = std::string("jump controller rejected the plan: ") + ex.what();
    }
  }
  e.jump_allowed = e.no_jump_reason.empty();
}

bool PhaseMachine::CanReplan() const {
  return replanner_ && events_.jump_allowed && !pending_ &&
         (phase_ == EpisodePhase::kReady || phase_ == EpisodePhase::kJump);
}

PhaseMachine::ReplanResult PhaseMachine::Replan(double t_now, double t_origin,
                                                const JumpRequest& request,
                                                const PlanStart& start) {
  if (!replanner_) throw std::logic_error("PhaseMachine::Replan without a re-planner");
  if (!events_.jump_allowed || (phase_ != EpisodePhase::kReady && phase_ != EpisodePhase::kJump))
    return ReplanResult::kNotNow;
  if (pending_) return ReplanResult::kBusy;
  ReplanRecord rec;
  rec.t = t_now;
  rec.t_origin = t_origin;
  rec.in_stance = phase_ == EpisodePhase::kJump;
  Plan p;
  try {
    p = replanner_(request, start, plan_, t_origin - origin_);
  } catch (const std::exception& ex) {
    p = Plan{};
    p.status = PlanStatus::kFailed;
    p.message = std::string("planner threw: ") + ex.what();
  }
  rec.solve_ms = p.solve_ms;
  rec.cpu_ms = p.cpu_ms;
  rec.modelled_ms = ModelledPlanningMs(params_.phases, p.work);
  rec.status = p.status;
  rec.ready_time = t_now + ReplanLatency(params_, p);
  rec.message = p.message;
  const bool solved = p.status == PlanStatus::kSolved && !p.inputs.empty() &&
                      p.t_takeoff > p.t_jump && p.t_hit >= p.t_takeoff;
  if (solved) {
    rec.d_t_jump = (t_origin + p.t_jump) - (origin_ + plan_.t_jump);
    rec.d_t_takeoff = (t_origin + p.t_takeoff) - (origin_ + plan_.t_takeoff);
    rec.d_takeoff_state = p.takeoff_state - plan_.takeoff_state;
  }
  const double lead = latency_ + params_.replan.min_stance_left;  // s, before a take-off
  if (!solved) {
    rec.outcome = ReplanOutcome::kFailed;
    if (p.status == PlanStatus::kSolved) rec.message = "plan malformed";
  } else if (!rec.in_stance && rec.ready_time > t_origin + p.t_jump + 1e-9) {
    rec.outcome = ReplanOutcome::kLate;
    rec.message = Format("late: ready at %.4f s, its jump start at %.4f s", rec.ready_time,
                         t_origin + p.t_jump);
  } else if (rec.in_stance && (rec.ready_time > origin_ + plan_.t_takeoff - lead + 1e-9 ||
                               rec.ready_time > t_origin + p.t_takeoff - lead + 1e-9)) {
    rec.outcome = ReplanOutcome::kLate;
    rec.message = Format("late: ready at %.4f s, take-off at %.4f s", rec.ready_time,
                         std::min(origin_ + plan_.t_takeoff, t_origin + p.t_takeoff));
  } else {
    try {
      jump_.PrepareNext(p, t_origin);
    } catch (const std::exception& ex) {
      rec.outcome = ReplanOutcome::kRejected;
      rec.message = std::string("jump controller rejected the plan: ") + ex.what();
    }
  }
  events_.replans.push_back(std::move(rec));
  if (events_.replans.back().outcome == ReplanOutcome::kPending) {
    pending_ = true;
    pending_plan_ = std::move(p);
    pending_origin_ = t_origin;
    pending_ready_ = events_.replans.back().ready_time;
    pending_in_stance_ = events_.replans.back().in_stance;
    pending_index_ = events_.replans.size() - 1;
  }
  return ReplanResult::kRan;
}

bool PhaseMachine::AdoptPending(double t) {
  if (!pending_) return false;
  ReplanRecord& rec = events_.replans[pending_index_];
  // Its phase: ready (a plan from the crouch; it is due by its jump start, so it acts at the
  // latest at the jump's first tick) or jump (mid-stance).
  const bool phase_ok = pending_in_stance_
                            ? phase_ == EpisodePhase::kJump
                            : (phase_ == EpisodePhase::kReady || phase_ == EpisodePhase::kJump);
  if (!phase_ok) {
    pending_ = false;
    rec.outcome = ReplanOutcome::kDropped;
    return false;
  }
  if (t < pending_ready_ - 1e-9) return false;
  std::swap(plan_, pending_plan_);  // vectors and strings trade buffers: no allocation
  origin_ = pending_origin_;
  jump_.AdoptNext();
  pending_ = false;
  rec.outcome = ReplanOutcome::kAdopted;
  ++events_.replans_adopted;
  return phase_ == EpisodePhase::kJump;
}

void PhaseMachine::Enter(EpisodePhase to, double t) {
  if (to == phase_) return;
  if (events_.num_transitions < EpisodeEvents::kMaxTransitions)
    events_.transitions[events_.num_transitions++] = PhaseTransition{t, phase_, to};
  phase_ = to;
}

void PhaseMachine::RecordTakeoffState(const RobotState& state, double t_rel) {
  if (events_.takeoff_state_recorded || t_rel < plan_.t_takeoff - 1e-9) return;
  events_.takeoff_state = MeasuredPlanarState(state);
  events_.takeoff_state_recorded = true;
}

void PhaseMachine::Advance(const RobotState& state) {
  EpisodeEvents& e = events_;
  const double t = state.t;
  double t_rel = t - origin_;

  if (phase_ == EpisodePhase::kStand || phase_ == EpisodePhase::kCrouch) {
    if (e.released && t >= e.release_time) {
      Enter(EpisodePhase::kPlan, t);
    } else {
      // The stand controller's own stage at this tick: rising/holding, or lowering/crouched.
      const bool standing = t < stand_.CrouchTime() - params_.stand.lower_time;
      Enter(standing ? EpisodePhase::kStand : EpisodePhase::kCrouch, t);
    }
  }
  if (phase_ == EpisodePhase::kPlan && t_rel >= e.plan_ready_after)
    Enter(e.jump_allowed ? EpisodePhase::kReady : EpisodePhase::kHold, t);
  if (pending_) {
    switched_ = AdoptPending(t);
    t_rel = t - origin_;
  }
  if (phase_ == EpisodePhase::kReady && t_rel >= plan_.t_jump) {
    Enter(EpisodePhase::kJump, t);
    e.jumped = true;
    e.jump_time = t;
    jump_.Start(state, plan_, t_rel);
  }
  if (phase_ == EpisodePhase::kJump) {
    const bool all_off = !AnyContact(state);
    TakeoffTrigger trigger = TakeoffTrigger::kNone;
    if (all_off && t_rel >= plan_.t_takeoff - params_.phases.takeoff_window)
      trigger = TakeoffTrigger::kFeetOff;
    else if (t_rel >= plan_.t_takeoff - latency_ - 1e-9)
      trigger = TakeoffTrigger::kTime;
    if (trigger != TakeoffTrigger::kNone) {
      Enter(EpisodePhase::kFlight, t);
      e.took_off = true;
      e.takeoff_time = t;
      e.takeoff_trigger = trigger;
      if (trigger == TakeoffTrigger::kFeetOff) {
        e.airborne = true;
        e.airborne_time = t;
      }
      RecordTakeoffState(state, t_rel);
      const FlightAim aim{origin_ + plan_.t_hit, plan_.hit_roll, plan_.pitch_hit,
                          plan_.takeoff_state[5]};
      flight_.Begin(state, origin_ + plan_.t_hit + params_.flight.impedance_delay, aim);
      return;  // a foot still touching at this tick is not a landing
    }
  }
  if (phase_ == EpisodePhase::kFlight) {
    RecordTakeoffState(state, t_rel);
    const bool any = AnyContact(state);
    if (!any && !e.airborne) {
      e.airborne = true;
      e.airborne_time = t;
    }
    const bool touchdown =
        any &&
        (e.airborne ? t - e.airborne_time >= params_.phases.min_flight_time : t_rel >= plan_.t_hit);
    if (touchdown) {
      Enter(EpisodePhase::kLand, t);
      e.landed = true;
      e.touchdown_time = t;
      e.touchdown_contact = state.contact;
      land_.Begin(state);
    }
  }
  if (phase_ == EpisodePhase::kLand || phase_ == EpisodePhase::kSquat) {
    const LandController::Stage stage = land_.StageAt(t);
    if (stage == LandController::Stage::kSquat) Enter(EpisodePhase::kSquat, t);
    if (stage == LandController::Stage::kRest) {
      Enter(EpisodePhase::kRest, t);
      e.rested = true;
      e.rest_time = t;
    }
  }
}

JointCommand PhaseMachine::JumpCompute(const RobotState& state) {
  const JointCommand c = jump_.Compute(state, plan_, state.t - origin_);
  if (have_last_jump_command_) {
    const double step = (c.tau - last_jump_command_.tau).norm();
    if (switched_)
      events_.replans[pending_index_].switch_torque_step = step;
    else
      events_.max_stance_torque_step = std::max(events_.max_stance_torque_step, step);
  }
  last_jump_command_ = c;
  have_last_jump_command_ = true;
  return c;
}

JointCommand PhaseMachine::Compute(const RobotState& state) {
  if (!stand_begun_) {
    stand_.Begin(state);
    stand_begun_ = true;
  }
  switched_ = false;
  Advance(state);
  switch (phase_) {
    case EpisodePhase::kStand:
    case EpisodePhase::kCrouch:
    case EpisodePhase::kPlan:
    case EpisodePhase::kReady:
    case EpisodePhase::kHold:
      return stand_.Compute(state);
    case EpisodePhase::kJump:
      return JumpCompute(state);
    case EpisodePhase::kFlight:
      return flight_.Compute(state);
    case EpisodePhase::kLand:
    case EpisodePhase::kSquat:
    case EpisodePhase::kRest:
      return land_.Compute(state);
  }
  return stand_.Compute(state);
}

}  // namespace bbq
