#include "bbq/sim/closed_loop.h"

#include <cmath>
#include <stdexcept>

#include "bbq/control/base_state.h"
#include "bbq/io/errors.h"
#include "bbq/io/plan_json.h"
#include "bbq/sim/failure_cause.h"

namespace bbq {
namespace {

JumpRequest RequestOf(const EpisodeSpec& spec) {
  JumpRequest r;
  r.ball_x = spec.ball_xz.x();
  r.ball_z = spec.ball_xz.y();
  r.ball_vx = spec.ball_v_xz.x();
  r.ball_vz = spec.ball_v_xz.y();
  r.target_x = spec.target_xz.x();
  r.target_z = spec.target_xz.y();
  return r;
}

nlohmann::ordered_json Array6(const Vector6d& v) {
  return nlohmann::ordered_json::array({v[0], v[1], v[2], v[3], v[4], v[5]});
}

// control.phases.command_latency < 0: the controllers know the simulated loop latency.
Config WithKnownLatency(Config c) {
  if (c.control.phases.command_latency < 0.0)
    c.control.phases.command_latency = 1e-3 * c.sim.latency_ms;
  return c;
}

}  // namespace

nlohmann::json RandomizedJson(const std::optional<EpisodeTruth>& truth) {
  nlohmann::json j = nlohmann::json::object();
  if (truth)
    for (const auto& [name, value] : truth->Named()) j[name] = value;
  return j;
}

EpisodeController::EpisodeController(const Config& config, const EpisodeSpec& spec)
    : config_(WithKnownLatency(config)),
      request_(RequestOf(spec)),
      release_time_(config_.sim.release_time),
      legs_(config_.robot),
      planner_(MakePlannerSetup(config_)),
      jump_(config_.control.jump_mpc, config_.robot, config_.world,
            config_.control.phases.command_latency),
      machine_(config_.control, config_.robot, config_.world, jump_,
               [this](const JumpRequest& r) { return planner_.Solve(r); }) {}

JointCommand EpisodeController::Compute(const RobotState& state) {
  if (!released_ && state.t + 1e-9 >= release_time_) {
    // The measured start: the whole-robot CoM's planar state and the stance feet in W.
    start_state_ = MeasuredPlanarState(state);
    const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
    double foot_x[kNumLegs];
    for (int leg = 0; leg < kNumLegs; ++leg) {
      const Eigen::Vector3d p_B = legs_.FootPosition(leg, state.q.segment<3>(3 * leg));
      foot_x[leg] = (state.p_WB + R_WB * p_B).x();
    }
    planner_.SetStart(start_state_, 0.5 * (foot_x[kFR] + foot_x[kFL]),
                      0.5 * (foot_x[kRR] + foot_x[kRL]));
    machine_.ReleaseBall(release_time_, request_);
    released_ = true;
  }
  return machine_.Compute(state);
}

std::any EpisodeController::SavePreRelease() const {
  if (released_) throw std::logic_error("EpisodeController::SavePreRelease after the release");
  return machine_.SavePreRelease();
}

void EpisodeController::RestorePreRelease(const std::any& state) {
  if (released_) throw std::logic_error("EpisodeController::RestorePreRelease after the release");
  machine_.RestorePreRelease(std::any_cast<const PhaseMachine::PreRelease&>(state));
}

nlohmann::ordered_json EpisodeController::Summary() const {
  const EpisodeEvents& e = machine_.events();
  const Plan& p = machine_.plan();
  nlohmann::ordered_json j;
  j["plan"] = e.planned ? PlanToJson(p) : nlohmann::ordered_json(nullptr);
  j["plan_status"] = e.planned ? ToString(e.plan_status) : "none";
  j["plan_message"] = e.plan_message;
  j["plan_ready_after"] = e.plan_ready_after;
  j["jump_allowed"] = e.jump_allowed;
  j["no_jump_reason"] = e.no_jump_reason;
  j["start_state"] = Array6(start_state_);
  const bool have_plan = e.planned && !p.solution.empty();
  j["planned_t_jump"] = have_plan ? nlohmann::ordered_json(p.t_jump) : nullptr;
  j["planned_t_takeoff"] = have_plan ? nlohmann::ordered_json(p.t_takeoff) : nullptr;
  j["planned_t_hit"] = have_plan ? nlohmann::ordered_json(p.t_hit) : nullptr;
  j["planned_takeoff_state"] =
      have_plan ? Array6(p.takeoff_state) : nlohmann::ordered_json(nullptr);
  j["jumped"] = e.jumped;
  j["t_jump"] = e.jumped ? nlohmann::ordered_json(e.jump_time - release_time_) : nullptr;
  j["took_off"] = e.took_off;
  j["t_takeoff"] = e.took_off ? nlohmann::ordered_json(e.takeoff_time - release_time_) : nullptr;
  j["command_latency"] = config_.control.phases.command_latency;
  j["takeoff_trigger"] = ToString(e.takeoff_trigger);
  const bool have_takeoff_state = e.took_off && e.takeoff_state_recorded;
  j["achieved_takeoff_state"] =
      have_takeoff_state ? Array6(e.takeoff_state) : nlohmann::ordered_json(nullptr);
  if (have_plan && have_takeoff_state) {
    const Vector6d d = e.takeoff_state - p.takeoff_state;
    j["takeoff_error"] = {{"position_m", std::hypot(d[0], d[1])},
                          {"velocity_mps", std::hypot(d[3], d[4])},
                          {"pitch_rad", d[2]},
                          {"pitch_rate_radps", d[5]},
                          // The stance ends when the flight torques act: the switch plus
                          // the loop latency the controller compensates.
                          {"time_s", e.takeoff_time + config_.control.phases.command_latency -
                                         release_time_ - p.t_takeoff},
                          {"state", Array6(d)}};
  } else {
    j["takeoff_error"] = nullptr;
  }
  j["landed"] = e.landed;
  j["t_touchdown"] = e.landed ? nlohmann::ordered_json(e.touchdown_time - release_time_) : nullptr;
  nlohmann::ordered_json phases = nlohmann::ordered_json::array();
  for (int i = 0; i < e.num_transitions; ++i)
    phases.push_back({{"t", e.transitions[i].t}, {"to", ToString(e.transitions[i].to)}});
  j["phases"] = phases;
  return j;
}

nlohmann::json RunClosedLoopEpisode(Simulation& sim, const EpisodeSpec& spec, std::ostream* log,
                                    const EpisodeHooks& hooks, Plan* plan_out,
                                    SavedStarts* starts) {
  // The same check as `bbq plan` (one check for every entry point): numbers in range, and no
  // ball released inside or under the robot.
  if (const std::string bad = ValidateRequest(RequestOf(spec), MakePlannerSetup(sim.config()));
      !bad.empty())
    throw UsageError("invalid request: " + bad);
  // What the robot is told (ReleaseMotion::told): the releaser's case as today; a hand's or a
  // toss's true state (the perfect sensor's).
  Config told_config = sim.config();
  EpisodeSpec told = spec;
  if (sim.config().ball.release != "releaser") {
    const ReleaseMotion motion = sim.MotionFor(CaseRelease(sim.config(), spec));
    told_config.sim.release_time = motion.told.time;
    told.ball_xz = Eigen::Vector2d(motion.told.p_W.x(), motion.told.p_W.z());
    told.ball_v_xz = Eigen::Vector2d(motion.told.v_W.x(), motion.told.v_W.z());
  }
  EpisodeController controller(told_config, told);
  EpisodeOutcome o;  // the ball's and the robot's judgement, then the plan's below
  nlohmann::json summary = RunEpisode(sim, controller, spec, log, hooks, starts, &o);
  const nlohmann::ordered_json extra = controller.Summary();
  for (auto it = extra.begin(); it != extra.end(); ++it)
    summary[it.key()] = nlohmann::json(it.value());
  // Judged again with the plan (RunEpisode judged the ball and the robot without one).
  const EpisodeEvents& e = controller.machine().events();
  const Plan& plan = controller.plan();
  o.plan_usable = e.plan_status == PlanStatus::kSolved && e.jump_allowed;
  // Late: solved and well formed, but ready after t_j or the robot not in its crouch at the
  // release (the phase machine's checks, in its order: a late plan is reported as late).
  const bool late = e.plan_ready_after > plan.t_jump || !e.crouched_at_release;
  if (e.plan_status == PlanStatus::kSolved && !e.jump_allowed && late) {
    o.plan_usable = true;
    o.plan_late = true;
  }
  o.jumped = e.jumped;
  const FailureCause cause = ClassifyEpisode(o);
  summary["failure_cause"] = ToString(cause);
  summary["success"] = cause == FailureCause::kNone;
  summary["randomized"] = RandomizedJson(sim.truth());
  if (plan_out) *plan_out = controller.plan();
  return summary;
}

}  // namespace bbq
