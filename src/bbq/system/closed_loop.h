// The whole bbq episode's controller (DESIGN.md §1): the phase machine (stand, crouch, plan,
// jump MPC, flight, land, rest) with the planner, driven by the ball releaser.
//
// With ball.release = hand or toss the robot is told the true release (ReleaseMotion::told: the
// hand's release, the state a toss passes the case point with), as a perfect sensor would.
// At the release the releaser tells the robot the ball's state (the paper's assumption) and
// the robot its own measured start: the whole-robot CoM's planar state (MeasuredPlanarState)
// and the stance feet, read from the RobotState of that tick. The planner plans from that start, so
// the plan is in the world frame; the request is the ball's release state and the target, both in
// W.
//
// The estimated ball (ball.sensor != perfect; control.replan). The robot is told nothing: each
// tick's detections (RobotState::ball) go to a BallEstimator (estimate/ball_estimator.h). The
// first plan runs at the first tick at which the estimator has released() the ball and
// Trusted(z_hit) it, z_hit the middle of the planner's hit envelope (plan/prechecks.h: the ball
// centre heights of any hit the robot can make); its request is the estimate at the latest
// measurement's time t_e (Predict(t_e), the plane y = 0 of the planner), its clock's origin,
// with the jump start planner.t_jump after the tick (the planning budget, as after a release),
// from the measured crouch. Then, with replan.enabled, a re-plan (PhaseMachine::Replan, warm)
// at every new estimate the planner is free for (at most one per replan.period):
//   ready  the same jump start (t_j on the new clock), the start of the first plan; skipped
//          when it could not act before the jump (t + replan.budget > t_j);
//   jump   from the measured state now (MeasuredPlanarState), t_j = now, the stance done so
//          far; skipped when it could not act min_stance_left before the take-off.
// A ball that is not trusted while a hit is still possible (its predicted crossing of the
// envelope's top sooner than planner.t_jump + stance_min + flight_min) is refused
// (PhaseMachine::RefuseBall, with the reason); one the planner refuses holds with its reason.
// With ball.sensor = perfect the episode is today's (one plan at the release, told the ball).
//
// No MuJoCo here: the simulation is reached through sim/simulation.h and the controller
// interface of sim/controller.h.
#pragma once

#include <cmath>
#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "bbq/control/mpc_jump.h"
#include "bbq/control/phase_machine.h"
#include "bbq/estimate/ball_estimator.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/plan/planner.h"
#include "bbq/sim/controller.h"
#include "bbq/sim/randomize.h"
#include "bbq/system/config.h"
#include "bbq/system/episode.h"

namespace bbq {

// Studies and tests of the re-planning loop on a known ball.
struct BallLoopOptions {
  // With ball.sensor = perfect: run the estimated ball's loop (first plan, re-plans) on the
  // true ball (the release state propagated, BallFlight of the config: what a perfect sensor
  // reports, trusted from the release) instead of today's single plan.
  bool loop_on_perfect_ball = false;
  // Added to the first plan's ball state [x, z, ẋ, ż] (m, m/s): a first estimate that is off.
  Eigen::Vector4d first_request_error = Eigen::Vector4d::Zero();
};

class EpisodeController final : public Controller {
 public:
  // `told`: the ball's release the robot is told with ball.sensor = perfect (its time on the
  // simulation clock and its state: ReleaseMotion::told, or CaseRelease(config, spec) for the
  // releaser), the one release time of this controller; with an estimated ball the robot is
  // told nothing and finds the release itself (told.time is then only the summary's time
  // origin). `spec`: the target.
  EpisodeController(const Config& config, const EpisodeSpec& spec, const BallRelease& told,
                    const BallLoopOptions& options = {});

  JointCommand Compute(const RobotState& state) override;
  std::string_view Phase() const override { return machine_.Phase(); }
  // The phase machine's PhaseMachine::PreRelease (the rest of this controller is not touched
  // before the release). RestorePreRelease throws std::bad_any_cast for another type.
  std::any SavePreRelease() const override;
  void RestorePreRelease(const std::any& state) override;
  // The estimator's free flight predicted to t once it has one: BallEstimator::Predict after
  // a detection, then PredictFrom the last answer (a tick's flight, not all of it since the
  // detection: the camera loses the ball after the hit and the filter coasts for seconds);
  // trusted from the tick of the first plan on. Empty with ball.sensor = perfect.
  std::optional<LoggedBallEstimate> BallEstimateAt(double t) override;

  const PhaseMachine& machine() const { return machine_; }
  const Plan& plan() const { return machine_.plan(); }
  // The episode's controller-side summary: plan (with trajectory), planned and achieved
  // take-off state and time, take-off errors, phase transitions, why there was no jump.
  // With the estimated ball also `replans` (each re-plan), `replan_count` (those that ran)
  // and `estimate` ({t_first_trusted: s after the release, sigma_hit: m, the trusted
  // hit-point σ, z_hit: m}; null for the perfect ball).
  nlohmann::ordered_json Summary() const;
  // Whether this episode runs the estimated ball's loop (not today's single plan).
  bool estimated_loop() const { return loop_; }

 private:
  // The ball as the loop knows it at this tick: false if not (yet) trusted.
  bool KnownBall(const RobotState& state, double* t, Eigen::Vector3d* p, Eigen::Vector3d* v);
  void FirstPlan(const RobotState& state, double t_e, const Eigen::Vector3d& p,
                 const Eigen::Vector3d& v);
  void MaybeReplan(const RobotState& state);
  JumpRequest RequestAt(const Eigen::Vector3d& p, const Eigen::Vector3d& v) const;
  void MeasureFeet(const RobotState& state);
  // The planner's start measured at `state` (start_: the CoM, the feet, the sideways start).
  void MeasureStart(const RobotState& state);

  Config config_;
  BallLoopOptions options_;
  JumpRequest request_;
  double release_time_;
  bool released_ = false;
  LegKinematics legs_;
  JumpPlanner planner_;
  MpcJump jump_;
  PhaseMachine machine_;
  // Measured at the release (or the first plan): CoM, stance feet, y. The first plan and the
  // re-plans in the crouch start from it; a mid-stance re-plan from the robot as it is then.
  PlanStart start_;
  double foot_y_ = 0.0;  // m, W, their middle's y

  // The estimated ball's loop.
  bool loop_ = false;
  BallFlight flight_;
  std::optional<BallEstimator> estimator_;
  double z_hit_ = 0.0;        // m, the trust height
  BallCrossing crossing_;     // the estimate's crossing of z_hit_, as of the last detection
  double refuse_lead_ = 0.0;  // s, least time from now to the hit envelope's top for a plan
  double last_estimate_t_ = -1e300, last_replan_t_ = -1e300;  // s
  double t_first_trusted_ = std::nan(""), sigma_hit_ = std::nan("");
  // s: when the estimator first declared a release (the tick), and the release time it found.
  double t_released_ = std::nan(""), tau_released_ = std::nan("");
  std::optional<BallEstimate> logged_;  // BallEstimateAt's last answer (none since a detection)
};

// The summary's `randomized` object: {name: value} of every value of the truth
// (sim/randomize.h, names with their unit), {} without one.
nlohmann::json RandomizedJson(const std::optional<EpisodeTruth>& truth);

// Runs one closed-loop episode of `config` on its simulation `sim`: RunEpisode (system/episode.h)
// with an EpisodeController, and the controller's summary merged into the episode's (`plan`,
// `planned_takeoff_state`, `achieved_takeoff_state`, ..., `randomized`: the simulation's truth,
// RandomizedJson), and the episode judged again with its plan: `failure_cause` by ClassifyEpisode
// (system/failure_cause.h: a plan not solved, malformed or rejected by the jump controller is
// plan_infeasible; one ready after t_j or a robot not crouched at the release is plan_late),
// `success` iff it is "none". `plan_out` (may be null) receives the plan. Throws UsageError
// (io/errors.h) for a request ValidateRequest refuses, before anything runs. `starts`: the cache of
// saved starts used with sim.start "saved" (RunEpisode; null: the process's). `options`: the loop
// on a known ball (BallLoopOptions; the default: as the config says).
nlohmann::json RunClosedLoopEpisode(const Config& config, Simulation& sim, const EpisodeSpec& spec,
                                    std::ostream* log, const EpisodeHooks& hooks,
                                    Plan* plan_out = nullptr, SavedStarts* starts = nullptr,
                                    const BallLoopOptions& options = {});

}  // namespace bbq
