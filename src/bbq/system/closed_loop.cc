#include "bbq/system/closed_loop.h"

#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bbq/control/base_state.h"
#include "bbq/io/errors.h"
#include "bbq/io/plan_json.h"
#include "bbq/plan/prechecks.h"
#include "bbq/system/failure_cause.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

// `r` (its target, its times) with the ball at p, v (m, m/s, W) at its time origin.
JumpRequest WithBall(JumpRequest r, const Eigen::Vector3d& p, const Eigen::Vector3d& v) {
  r.ball_x = p.x();
  r.ball_y = p.y();
  r.ball_z = p.z();
  r.ball_vx = v.x();
  r.ball_vy = v.y();
  r.ball_vz = v.z();
  return r;
}

// The request of the ball `ball` (its state at its release) and the target of `spec`.
JumpRequest RequestOf(const EpisodeSpec& spec, const BallRelease& ball) {
  JumpRequest r;
  r.target_x = spec.target_xz.x();
  r.target_z = spec.target_xz.y();
  r.target_y = spec.target_y;
  return WithBall(r, ball.p_W, ball.v_W);
}

// The case's own request: its release state (CaseRelease) and its target.
JumpRequest RequestOf(const EpisodeSpec& spec) {
  return RequestOf(spec, CaseRelease(spec, 0.0));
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

EpisodeController::EpisodeController(const Config& config, const EpisodeSpec& spec,
                                     const BallRelease& told, const BallLoopOptions& options)
    : config_(WithKnownLatency(config)),
      options_(options),
      request_(RequestOf(spec, told)),
      release_time_(told.time),
      legs_(config_.robot),
      planner_(MakePlannerSetup(config_)),
      jump_(config_.control.jump_mpc, config_.robot, config_.world,
            config_.control.phases.command_latency),
      machine_(
          config_.control, config_.robot, config_.world, jump_,
          [this](const JumpRequest& r, const PlanStart& start) { return planner_.Solve(r, start); },
          [this](const JumpRequest& r, const PlanStart& start, const Plan& previous, double shift) {
            const ReplanParams& rp = config_.control.replan;
            return planner_.SolveWarm(r, start, previous, shift, rp.cold_fallback,
                                      rp.max_iterations > 0 ? rp.max_iterations : -1);
          }) {
  loop_ = config_.ball.sensor != "perfect" || options_.loop_on_perfect_ball;
  if (!loop_) return;
  flight_ = BallFlightOf(config_);  // the planner's own (system/setups.h)
  if (config_.ball.sensor != "perfect") estimator_.emplace(config_.estimator, flight_);
  // The trust height: the middle of the ball-centre heights of any hit from the crouch.
  const HitEnvelope env = ComputeHitEnvelope(planner_.problem());
  z_hit_ = 0.5 * (env.z_lo + env.z_hi);
  const PlannerParams& pp = config_.planner;
  refuse_lead_ = pp.t_jump + pp.stance_min + pp.flight_min;
}

void EpisodeController::MeasureFeet(const RobotState& state) {
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  double foot_x[kNumLegs], foot_y = 0.0;
  for (int leg = 0; leg < kNumLegs; ++leg) {
    const Eigen::Vector3d p_W =
        state.p_WB + R_WB * legs_.FootPosition(leg, state.q.segment<3>(3 * leg));
    foot_x[leg] = p_W.x();
    foot_y += p_W.y() / kNumLegs;
  }
  start_.foot_front_x = 0.5 * (foot_x[kFR] + foot_x[kFL]);
  start_.foot_rear_x = 0.5 * (foot_x[kRR] + foot_x[kRL]);
  foot_y_ = foot_y;
}

void EpisodeController::MeasureStart(const RobotState& state) {
  // The whole-robot CoM's planar state, the stance feet in W and the sideways start.
  start_.state = MeasuredPlanarState(state);
  MeasureFeet(state);
  start_.lateral = MeasuredLateralStart(state, foot_y_);
}

JointCommand EpisodeController::Compute(const RobotState& state) {
  if (loop_) {
    if (estimator_ && state.num_ball > 0) {
      for (int i = 0; i < state.num_ball; ++i) estimator_->Add(state.ball[i]);
      if (estimator_->released() && !std::isfinite(t_released_)) {
        t_released_ = state.t;
        tau_released_ = estimator_->release_time();
      }
      logged_.reset();  // the log's estimate: predicted afresh
      // The estimate changes only with a detection: its crossing of the trust height once
      // per detection tick, not at every tick (an RK4 flight to the crossing with its
      // covariance).
      crossing_ = estimator_->has_estimate() ? estimator_->PredictCrossing(z_hit_) : BallCrossing{};
    }
    if (!released_) {
      double t_e;
      Eigen::Vector3d p, v;
      if (KnownBall(state, &t_e, &p, &v)) {
        FirstPlan(state, t_e, p, v);
      } else if (estimator_ && estimator_->has_estimate()) {
        const BallCrossing& c = crossing_;
        if (!c.valid || c.t < state.t + refuse_lead_) {
          char buf[200];
          std::snprintf(buf, sizeof buf,
                        "ball not trusted in time: at %.3f s its hit-point sigma is %.4f m "
                        "(trust at %.4f m), its crossing of z = %.3f m %s",
                        state.t, c.sigma_xy, config_.estimator.trust_sigma, z_hit_,
                        c.valid ? "too soon for a jump" : "not predicted");
          machine_.RefuseBall(state.t, buf);
          released_ = true;
        }
      }
    } else if (config_.control.replan.enabled) {
      MaybeReplan(state);
    }
    return machine_.Compute(state);
  }
  if (!released_ && state.t + 1e-9 >= release_time_) {
    MeasureStart(state);
    machine_.ReleaseBall(release_time_, request_, start_);
    released_ = true;
  }
  return machine_.Compute(state);
}

bool EpisodeController::KnownBall(const RobotState& state, double* t, Eigen::Vector3d* p,
                                  Eigen::Vector3d* v) {
  if (!estimator_) {  // the perfect ball: the release state, propagated
    if (state.t + 1e-9 < release_time_) return false;
    *t = state.t;
    *p = Eigen::Vector3d(request_.ball_x, request_.ball_y, request_.ball_z);
    *v = Eigen::Vector3d(request_.ball_vx, request_.ball_vy, request_.ball_vz);
    PropagateBall(flight_, state.t - release_time_, p, v);
    if (!std::isfinite(t_first_trusted_)) {
      t_first_trusted_ = state.t;
      sigma_hit_ = 0.0;
    }
    return true;
  }
  const BallEstimator& e = *estimator_;
  if (!e.released() || !e.has_estimate()) return false;
  if (!std::isfinite(t_first_trusted_)) {
    // BallEstimator::Trusted(z_hit_), on this tick's crossing_.
    if (!crossing_.valid || crossing_.sigma_xy > config_.estimator.trust_sigma) return false;
    t_first_trusted_ = state.t;
    sigma_hit_ = crossing_.sigma_xy;
  }
  *t = e.latest_time();
  const BallEstimate b = e.Predict(*t);
  *p = b.p;
  *v = b.v;
  return true;
}

JumpRequest EpisodeController::RequestAt(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const {
  return WithBall(request_, p, v);  // the target
}

void EpisodeController::FirstPlan(const RobotState& state, double t_e, const Eigen::Vector3d& p,
                                  const Eigen::Vector3d& v) {
  MeasureStart(state);
  JumpRequest r = RequestAt(p, v);
  r.ball_x += options_.first_request_error[0];
  r.ball_z += options_.first_request_error[1];
  r.ball_vx += options_.first_request_error[2];
  r.ball_vz += options_.first_request_error[3];
  // The jump start: the planning budget after this tick (t_e is at or before it).
  r.t_jump = (state.t - t_e) + config_.planner.t_jump;
  const double t_release = estimator_ ? estimator_->release_time() : release_time_;
  machine_.PlanBall(t_release, state.t, t_e, r, start_);
  released_ = true;
  last_estimate_t_ = t_e;
  last_replan_t_ = state.t;
}

void EpisodeController::MaybeReplan(const RobotState& state) {
  if (!machine_.CanReplan()) return;
  const ReplanParams& rp = config_.control.replan;
  if (state.t - last_replan_t_ < rp.period - 1e-9) return;
  // No new detection since the last request: nothing to predict.
  if (estimator_ && estimator_->latest_time() <= last_estimate_t_) return;
  double t_e;
  Eigen::Vector3d p, v;
  if (!KnownBall(state, &t_e, &p, &v) || t_e <= last_estimate_t_) return;
  const Plan& plan = machine_.plan();
  const double origin = machine_.plan_origin();
  JumpRequest r = RequestAt(p, v);
  PlanStart start = start_;  // ready: the crouch the first plan started from
  if (machine_.phase() == EpisodePhase::kReady) {
    const double t_j = origin + plan.t_jump;  // s, the jump start already decided
    if (state.t + rp.budget > t_j) return;    // it could not act before the jump
    r.t_jump = t_j - t_e;
  } else {  // the stance: from the measured state now
    const double lead = config_.control.phases.command_latency + rp.min_stance_left;
    if (state.t + rp.budget > origin + plan.t_takeoff - lead) return;
    r.t_jump = state.t - t_e;
    r.stance_done = std::max(state.t - machine_.events().jump_time, 0.0);
    // The stance feet, and the robot as it is now.
    start.state = MeasuredPlanarState(state);
    start.lateral = MeasuredLateralStart(state, foot_y_);
  }
  last_estimate_t_ = t_e;
  last_replan_t_ = state.t;
  machine_.Replan(state.t, t_e, r, start);
}

std::any EpisodeController::SavePreRelease() const {
  if (released_) throw std::logic_error("EpisodeController::SavePreRelease after the release");
  return machine_.SavePreRelease();
}

void EpisodeController::RestorePreRelease(const std::any& state) {
  if (released_) throw std::logic_error("EpisodeController::RestorePreRelease after the release");
  machine_.RestorePreRelease(std::any_cast<const PhaseMachine::PreRelease&>(state));
}

std::optional<LoggedBallEstimate> EpisodeController::BallEstimateAt(double t) {
  if (!estimator_ || !estimator_->has_estimate()) return std::nullopt;
  logged_ =
      logged_ && t >= logged_->t ? estimator_->PredictFrom(*logged_, t) : estimator_->Predict(t);
  return LoggedBallEstimate{*logged_, std::isfinite(t_first_trusted_)};
}

nlohmann::ordered_json EpisodeController::Summary() const {
  const EpisodeEvents& e = machine_.events();
  const Plan& p = machine_.plan();
  // The plan's times after the release (its origin is the release for the perfect ball).
  const double shift = machine_.plan_origin() - release_time_;
  nlohmann::ordered_json j;
  j["plan"] = e.planned ? PlanToJson(p) : nlohmann::ordered_json(nullptr);
  j["plan_status"] = e.planned ? ToString(e.plan_status) : "none";
  j["plan_message"] = e.plan_message;
  j["plan_ready_after"] = e.plan_ready_after;
  j["planning_latency"] = config_.control.phases.planning_latency;  // the model behind it
  j["plan_modelled_ms"] = e.plan_modelled_ms;
  j["jump_allowed"] = e.jump_allowed;
  j["no_jump_reason"] = e.no_jump_reason;
  j["start_state"] = Array6(start_.state);
  const bool have_plan = e.planned && !p.solution.empty();
  j["planned_t_jump"] = have_plan ? nlohmann::ordered_json(p.t_jump + shift) : nullptr;
  j["planned_t_takeoff"] = have_plan ? nlohmann::ordered_json(p.t_takeoff + shift) : nullptr;
  j["planned_t_hit"] = have_plan ? nlohmann::ordered_json(p.t_hit + shift) : nullptr;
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
                                         release_time_ - (p.t_takeoff + shift)},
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
  if (loop_) {
    nlohmann::ordered_json replans = nlohmann::ordered_json::array();
    for (const ReplanRecord& r : e.replans) {
      nlohmann::ordered_json o;
      o["t"] = r.t - release_time_;
      o["t_origin"] = r.t_origin - release_time_;
      o["ready"] = r.ready_time - release_time_;
      o["in_stance"] = r.in_stance;
      o["solve_ms"] = r.solve_ms;
      o["cpu_ms"] = r.cpu_ms;
      o["modelled_ms"] = r.modelled_ms;
      o["status"] = ToString(r.status);
      o["outcome"] = ToString(r.outcome);
      o["message"] = r.message;
      o["d_t_jump"] = r.d_t_jump;
      o["d_t_takeoff"] = r.d_t_takeoff;
      o["d_takeoff_state"] = Array6(r.d_takeoff_state);
      o["switch_torque_step"] = std::isfinite(r.switch_torque_step)
                                    ? nlohmann::ordered_json(r.switch_torque_step)
                                    : nlohmann::ordered_json(nullptr);
      replans.push_back(o);
    }
    j["replans"] = replans;
    j["replan_count"] = e.replans.size();
    j["replans_adopted"] = e.replans_adopted;
    j["max_stance_torque_step"] = e.max_stance_torque_step;
    j["first_plan_t"] =
        e.planned ? nlohmann::ordered_json(e.first_plan_time - release_time_) : nullptr;
    j["estimate"] = {
        {"t_first_trusted", std::isfinite(t_first_trusted_)
                                ? nlohmann::ordered_json(t_first_trusted_ - release_time_)
                                : nullptr},
        {"sigma_hit", std::isfinite(sigma_hit_) ? nlohmann::ordered_json(sigma_hit_) : nullptr},
        // s after the true release: the tick the release was first declared (< 0: a false
        // release) and the error of the release time found then.
        {"t_released", std::isfinite(t_released_)
                           ? nlohmann::ordered_json(t_released_ - release_time_)
                           : nullptr},
        {"release_time_error", std::isfinite(tau_released_)
                                   ? nlohmann::ordered_json(tau_released_ - release_time_)
                                   : nullptr},
        {"z_hit", z_hit_},
        {"accepted", estimator_ ? estimator_->accepted() : 0},
        {"rejected", estimator_ ? estimator_->rejected() : 0}};
    if (!released_ && j["no_jump_reason"] == "")
      j["no_jump_reason"] = estimator_ ? "the ball was never trusted (no release seen)"
                                       : "the ball was never released";
  }
  return j;
}

nlohmann::json RunClosedLoopEpisode(const Config& config, Simulation& sim, const EpisodeSpec& spec,
                                    std::ostream* log, const EpisodeHooks& hooks, Plan* plan_out,
                                    SavedStarts* starts, const BallLoopOptions& options) {
  // RunEpisode below checks that `sim` is the simulation of `config` before anything runs.
  // The same check as `bbq plan` (one check for every entry point): numbers in range, and no
  // ball released inside or under the robot.
  if (const std::string bad = ValidateRequest(RequestOf(spec), MakePlannerSetup(config));
      !bad.empty())
    throw UsageError("invalid request: " + bad);
  // What the robot is told (ReleaseMotion::told): the releaser's case as today (a truth's
  // release offsets untold); a hand's or a toss's true state (the perfect sensor's).
  const BallRelease told = config.ball.release == "releaser"
                               ? CaseRelease(config, spec)
                               : sim.MotionFor(CaseRelease(config, spec)).told;
  EpisodeController controller(config, spec, told, options);
  EpisodeOutcome o;  // the ball's and the robot's judgement, then the plan's below
  nlohmann::json summary = RunEpisode(config, sim, controller, spec, log, hooks, starts, &o);
  const nlohmann::ordered_json extra = controller.Summary();
  for (auto it = extra.begin(); it != extra.end(); ++it)
    summary[it.key()] = nlohmann::json(it.value());
  // Judged again with the plan (RunEpisode judged the ball and the robot without one).
  const EpisodeEvents& e = controller.machine().events();
  o.plan_usable = e.plan_status == PlanStatus::kSolved && e.jump_allowed;
  // Late: solved and well formed, but ready after t_j or the robot not in its crouch at the
  // release (the phase machine's checks, in its order: a late plan is reported as late).
  const bool late = e.first_plan_late || !e.crouched_at_release;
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
