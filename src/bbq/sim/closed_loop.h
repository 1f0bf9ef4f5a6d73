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
// No MuJoCo here beyond the Controller interface of sim/controller.h.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string_view>

#include "bbq/control/mpc_jump.h"
#include "bbq/control/phase_machine.h"
#include "bbq/io/config.h"
#include "bbq/io/randomize.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/plan/planner.h"
#include "bbq/sim/controller.h"
#include "bbq/sim/episode.h"

namespace bbq {

class EpisodeController final : public Controller {
 public:
  // The ball is released at config.sim.release_time (s, simulation clock) as in `spec`.
  EpisodeController(const Config& config, const EpisodeSpec& spec);

  JointCommand Compute(const RobotState& state) override;
  std::string_view Phase() const override { return machine_.Phase(); }
  // The phase machine's PhaseMachine::PreRelease (the rest of this controller is not touched
  // before the release). RestorePreRelease throws std::bad_any_cast for another type.
  std::any SavePreRelease() const override;
  void RestorePreRelease(const std::any& state) override;

  const PhaseMachine& machine() const { return machine_; }
  const Plan& plan() const { return machine_.plan(); }
  // The episode's controller-side summary: plan (with trajectory), planned and achieved
  // take-off state and time, take-off errors, phase transitions, why there was no jump.
  nlohmann::ordered_json Summary() const;

 private:
  Config config_;
  JumpRequest request_;
  double release_time_;
  bool released_ = false;
  LegKinematics legs_;
  JumpPlanner planner_;
  MpcJump jump_;
  PhaseMachine machine_;
  Vector6d start_state_ = Vector6d::Zero();
};

// The summary's `randomized` object: {name: value} of every value of the truth
// (io/randomize.h, names with their unit), {} without one.
nlohmann::json RandomizedJson(const std::optional<EpisodeTruth>& truth);

// Runs one closed-loop episode: RunEpisode (sim/episode.h) with an EpisodeController, and the
// controller's summary merged into the episode's (`plan`, `planned_takeoff_state`,
// `achieved_takeoff_state`, ..., `randomized`: the simulation's truth, RandomizedJson), and the
// episode judged again with its plan: `failure_cause` by ClassifyEpisode (sim/failure_cause.h: a
// plan not solved, malformed or rejected by the jump controller is plan_infeasible; one ready
// after t_j or a robot not crouched at the release is plan_late), `success` iff it is "none".
// `plan_out` (may be null) receives the plan. Throws UsageError (io/errors.h) for a request
// ValidateRequest refuses, before anything runs. `starts`: the cache of saved starts used with
// sim.start "saved" (RunEpisode; null: the process's).
nlohmann::json RunClosedLoopEpisode(Simulation& sim, const EpisodeSpec& spec, std::ostream* log,
                                    const EpisodeHooks& hooks, Plan* plan_out = nullptr,
                                    SavedStarts* starts = nullptr);

}  // namespace bbq
