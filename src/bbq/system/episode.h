// One bbq sim episode (DESIGN.md §1, §7): the robot starts, the ball is released at
// config.sim.release_time from a given state, the controller runs until the ball has landed
// and the robot has settled (or the duration runs out). Writes the per-tick log and returns
// the summary. Until the jump controllers exist the controller is the stand controller.
//
// The ball is judged by system/ball_judge.h (BallJudge, its header states the conventions): the
// hit is the ball's first contact with any robot body; the landing is the first descending
// crossing of z = target_z + r by the ball centre after the hit contact has ended (only what
// the ball did after the hit; without a hit, the first one after the release, reported for a
// failed episode); a second contact is the ball touching the robot again after the hit
// contact ended and before the landing. The episode fails with one cause of
// system/failure_cause.h. Times in the summary are relative to the release (t = 0 at release),
// like a plan's: `release_time` is the release the robot is told with ball.sensor = perfect
// (ReleaseMotion::told: the releaser's and the hand's release, the moment a toss passes the case
// point). The summary also has `ball_sensor`, `ball_release` (the config words), `release_truth`
// {t, p: [x, y, z], v: [x, y, z]} (the true release: the ball let go, or thrown; W, s on the
// simulation clock) and, for a toss, `toss` {apex_z, case_point: {t, p, v}}.
// With a ball sensor the log's rows end in meas_count, meas_t_capture, meas_x, meas_y, meas_z:
// the detections delivered in the tick and the last of them (empty cells when none), then
// est_valid, est_trusted, est_x, est_y, est_z, est_vx, est_vy, est_vz, est_sx, est_sy, est_sz,
// est_svx, est_svy, est_svz: the controller's ball estimate (Controller::BallEstimateAt)
// predicted to the row's t, W, m and m/s, the s columns σ = √ of the covariance's diagonal
// (est_valid 0 and empty cells when it has none; est_trusted 1 once the controller plans on
// it); with ball.sensor = perfect the log is as before (no such columns). Saved starts are
// only used with ball.sensor = perfect and ball.release = releaser (Simulation::Save).
#pragma once

#include <Eigen/Core>
#include <any>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "bbq/sim/controller.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/failure_cause.h"

namespace bbq {

struct EpisodeSpec {
  Eigen::Vector2d ball_xz = Eigen::Vector2d(0.3, 1.8);    // m, ball centre at release
  Eigen::Vector2d ball_v_xz = Eigen::Vector2d::Zero();    // m/s
  Eigen::Vector2d target_xz = Eigen::Vector2d(1.0, 0.0);  // m, desired landing point
  // The lateral part (y, across the robot; the lateral rule of plan/prechecks.h).
  double ball_y = 0.0, ball_vy = 0.0;  // m, m/s: ball centre and velocity at release
  double target_y = 0.0;               // m
};

// The case's release state of `spec` (the ball at rest or moving as the case says, at
// sim.release_time): what Simulation::Reset turns into ball.release's true motion.
BallRelease CaseRelease(const Config& config, const EpisodeSpec& spec);
// The same at the release time `time` (s).
BallRelease CaseRelease(const EpisodeSpec& spec, double time);

struct EpisodeHooks {
  // Called every `frame_period` s of simulated time (0 = never) after the tick, e.g. to render.
  double frame_period = 0.0;
  std::function<void(const Simulation&)> on_frame;
  // Called about every 0.25 s of simulated time with (t, duration, real-time factor so far).
  std::function<void(double, double, double)> on_progress;
};

// Pre-release starts (sim.start: saved). A start is the state of the simulation
// (Simulation::Save), of the controller (Controller::SavePreRelease) and of the episode's own
// bookkeeping (peak torques, joint ranges, tick count) before the first tick that reaches the
// release (the last tick boundary t with t + control_dt <= release_time): nothing before it
// depends on the ball, which is held still, or on the target. Its key is everything that
// determines it: DumpConfig(config) (every parameter, seed, latency, release time, init pose)
// and Simulation::ModelDigest() (the model as loaded, e.g. randomised masses). An episode in
// saved mode whose key is cached starts there; else it runs in full and caches its start.
// Thread-safe. Holds at most kCapacity starts (~3 MB each: a copy of MuJoCo's mjData, njmax
// 600); once full, new keys are not kept. A Monte Carlo whose every case has its own key (a
// seed or latency per row, randomised models) simply runs every stand-up: no gain there.
struct SavedStart {
  std::shared_ptr<const Simulation::Snapshot> sim;
  std::any controller;
  long tick = 0;
  Vector12d peak_tau, q_min, q_max;
};

class SavedStarts {
 public:
  static constexpr size_t kCapacity = 16;
  // The process's cache: what RunEpisode uses when it is given none.
  static SavedStarts& Process();

  std::shared_ptr<const SavedStart> Find(const std::string& key);
  void Insert(const std::string& key, std::shared_ptr<const SavedStart> start);
  long hits() const;
  long misses() const;
  size_t size() const;
  void Clear();

 private:
  mutable std::mutex mutex_;
  std::map<std::string, std::shared_ptr<const SavedStart>> starts_;
  long hits_ = 0, misses_ = 0;
};

// The key of `sim`'s start (SavedStarts): its configuration's text and its model's digest.
std::string SavedStartKey(const Simulation& sim);

// Throws std::logic_error unless `sim` was built from `config` (SimSetupOf(config), with or
// without a truth: SimSetup::config_text is DumpConfig(config)).
void CheckSimulationOf(const Config& config, const Simulation& sim);

// Runs the episode of `config` on `sim`, the simulation of `config` (CheckSimulationOf: else
// std::logic_error). `log` (may be null) receives the CSV log, header first. Returns the summary
// JSON (release_time, hit, t_hit, hit_geom, t_hit_last_contact, second_contact,
// t_second_contact, landing, landing_error_m, target, upright_at_end, peak torques, success,
// failure_cause, ...). `success` is failure_cause == "none" (ClassifyEpisode with no plan).
// MuJoCo warnings are reported in `mujoco_warnings` and make `success` false. A simulation fault
// (Simulation::Fault: invalid state, non-finite torque) ends the episode at once: `error` says why
// (null otherwise) and `success` is false. The loop runs at most duration / control_dt ticks. The
// wall time (and real-time factor) includes logging and the hooks.
// With sim.start "saved" the episode may start from a saved start (SavedStarts; `starts`, or
// SavedStarts::Process() if null): the log then begins at the release and the hooks are not
// called for the skipped stand-up; wall and CPU times count only what was simulated.
// `outcome` (may be null) receives what the judges found, the input of ClassifyEpisode (for a
// caller that judges again with its plan, RunClosedLoopEpisode).
nlohmann::json RunEpisode(const Config& config, Simulation& sim, Controller& controller,
                          const EpisodeSpec& spec, std::ostream* log,
                          const EpisodeHooks& hooks = {}, SavedStarts* starts = nullptr,
                          EpisodeOutcome* outcome = nullptr);

// Roll, pitch, yaw (rad) of R = R_z(yaw) R_y(pitch) R_x(roll).
Eigen::Vector3d RollPitchYaw(const Eigen::Quaterniond& q_WB);

}  // namespace bbq
