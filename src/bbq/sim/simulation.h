// The MuJoCo harness: steps models/aliengo/scene.xml (robot + free ball) and runs a Controller at
// the control rate. The only folder that includes mujoco.h is src/bbq/sim; this header does not.
//
// One control tick (Tick) of length control_dt:
//   1. measure: the true state at t_k plus seeded Gaussian noise -> RobotState (what the
//      controller sees; feet in contact when their touch sensor reads > foot_contact_force);
//   2. compute: command = controller.Compute(measurement);
//   3. the command is queued and becomes active at t_k + latency (rounded up to a physics step);
//      until then the previous command acts (loop latency, DESIGN.md §6); with a truth, latency
//      = truth.latency_ms + u_k truth.latency_jitter_ms, u_k = EpisodeUniform(seed,
//      "latency_jitter", k) for the k-th tick since the reset, and never before the activation
//      of the tick before;
//   4. physics steps of `timestep` until t_k + control_dt; at each, the active torques are
//      clamped to the torque limits (and, if enabled, the torque-speed curve) and written to the
//      motors. Nothing else ever pushes the robot: no external force on the trunk.
// Faults. A tick ends early, and the simulation stops for good (Fault() says why, every later
// Tick throws std::logic_error), when
//   - the controller commands a non-finite torque (it is never sent to the motors), or
//   - the state becomes invalid: MuJoCo's BADQPOS / BADQVEL / BADQACC warnings (MuJoCo then
//     resets the state, time back to 0, which would otherwise restart the episode), or any
//     position or velocity non-finite or beyond kMaxStateMagnitude.
// The ball is held kinematically (position and velocity set every physics step) until the release
// time, then set free with the release velocity: by ball.release (sim/ball_release.h,
// sim/release_params.h) still at its release position (releaser, toss) or on the hand's path.
//
// Ball sensors (ball.sensor != perfect; sim/ball_sensor.h states the models and the timing):
// frames are captured inside the physics loop at the first step boundary at or after each
// frame's due time (the true state then, the ball as held or flying), queued, and delivered in
// RobotState::ball of the tick whose measurement time t has t_arrival in (t − control_dt, t];
// they are drawn from their own seeded streams, so the robot's noise (and everything with
// ball.sensor = perfect) is as without them. The controller is never given the true ball.
//
// Randomised episodes (sim/randomize.h): a Simulation may run a truth, the robot and ball as
// they really are, different from the nominal config. The truth changes the MuJoCo model
// (masses, inertias, trunk CoM, actuator gear, damping, foot and floor friction, ball mass,
// radius and ball-trunk damping ratio), the latency queue, the sensor-noise scales, the harness
// friction torque and the ball's release state (truth.release_d*). setup() stays nominal, and
// so does everything a controller gets: the measurement's centroidal fields are computed with
// the nominal model (FillCentroidal). config/default.yaml (section randomize) lists each factor.
//
// The centroidal fields (TrueState, FillCentroidal, the measurement of each Tick) are computed
// by model/centroidal.h from the robot's description setup.robot.bodies (robot.yaml: the
// bodies of the scene's MJCF, checked against MuJoCo by tests/sim/centroidal_vs_mujoco_test.cc),
// not by MuJoCo: the same code a hardware driver would run on its readings.
//
// Frames: W world (x forward, y left, z up); B trunk (URDF trunk frame). Ball state in W.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "bbq/control/robot_state.h"
#include "bbq/sim/ball_release.h"
#include "bbq/sim/ball_sensor.h"
#include "bbq/sim/controller.h"
#include "bbq/sim/randomize.h"
#include "bbq/sim/sim_setup.h"

namespace bbq {

struct BallState {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();  // m/s
};

// Per-tick record of what happened (for logs and episode bookkeeping).
struct TickInfo {
  JointCommand command;  // what the controller asked for
  // N m, after clamping, as active at the tick end: the torque delivered to the joint (with a
  // truth, motor_strength_scale times the clamped command).
  Vector12d tau_applied = Vector12d::Zero();
  bool ball_trunk_contact = false;  // ball touched the trunk during this tick
  // Ball touched any robot body (trunk, hip, thigh, calf, foot) during this tick; the first
  // robot geom it touched in the tick (a name of the model, e.g. "trunk", "FR_calf"; null if
  // none). Touching: a contact of the ball with penetration (dist < 0) after a physics step.
  bool ball_robot_contact = false;
  const char* ball_contact_geom = nullptr;
  bool ball_released = false;
  // The ball detections delivered to the controller this tick (RobotState::ball; none with
  // ball.sensor = perfect).
  int num_ball = 0;
  std::array<BallMeasurement, RobotState::kMaxBallMeasurements> ball{};
  // Non-empty if the simulation cannot go on (Simulation::Fault()): set on the tick it happens.
  std::string fault;
};

class Simulation {
 public:
  // Loads setup.scene and applies the setup (timestep, damping, friction, armature, contact
  // parameters, ball mass and radius, torque limits). With setup.randomize.enabled it then
  // applies the truth SampleEpisodeTruth(setup.randomize, setup.sim.seed). Throws
  // std::runtime_error with MuJoCo's message if the model does not load or the setup is
  // inconsistent, std::invalid_argument if setup.robot.bodies is not a valid rigid-body tree
  // (CentroidalModel's refusals).
  explicit Simulation(const SimSetup& setup);
  // The same with a given truth (e.g. recorded in a results.csv row), whatever
  // setup.randomize says.
  Simulation(const SimSetup& setup, const EpisodeTruth& truth);
  ~Simulation();
  Simulation(const Simulation&) = delete;
  Simulation& operator=(const Simulation&) = delete;

  // Back to t = 0: robot in setup.sim.init_joints just above the floor, ball held until its
  // release. `release` is the case's release state (with a truth plus its release offsets);
  // ball.release turns it into the true motion (MakeReleaseMotion, release_motion()): the
  // releaser holds the ball at `release.p_W` until `release.time`. Also resets the noise
  // generator (seed), the latency queue, the ball sensor and the fault. Throws
  // std::invalid_argument for a non-finite release state or one beyond kMaxStateMagnitude
  // (requests are checked before, by ValidateRequest).
  void Reset(const BallRelease& release);
  // Puts the robot in a given state (trunk pose, joint angles; velocities zero) instead.
  void SetRobotPose(const Eigen::Vector3d& p_WB, const Eigen::Quaterniond& q_WB,
                    const Vector12d& q);

  // Saved starts (sim.start: saved, system/episode.h). Save copies the whole simulation state:
  // MuJoCo's mjData (state, solver warm start, the sensor readings of the last step, warning
  // counters) and the harness's (noise generator, latency queue, active and applied torques).
  // Restore puts it back into a Simulation of the same model and setup (ModelDigest and
  // DumpConfig equal; checked: sizes and the release time, else std::logic_error) with the
  // ball held at `release.p_W` instead: a held ball touches nothing, so where it is held has no
  // effect on the robot. Both require the ball not yet released (std::logic_error). The
  // profile restarts at zero. Only with ball.sensor = perfect and ball.release = releaser
  // (std::logic_error otherwise): a sensor's measurements of the held ball, or a hand's path,
  // would depend on where the ball is held.
  class Snapshot;
  std::shared_ptr<const Snapshot> Save() const;
  void Restore(const Snapshot& snapshot, const BallRelease& release);
  // FNV-1a digest of the loaded model's arrays (every mass, inertia, joint, geom, contact and
  // actuator parameter, after the config was applied) and options, except the visual target
  // marker (SetTargetMarker): equal digests and equal configs evolve alike.
  uint64_t ModelDigest() const;

  // The ball's true motion of the last Reset (ball.release), and the one a Reset with
  // `case_release` would give (the truth's release offsets added first, as Reset does).
  const ReleaseMotion& release_motion() const;
  ReleaseMotion MotionFor(const BallRelease& case_release) const;

  // The camera (config sensors.camera) on the true trunk now: T_WC (sim/ball_sensor.h).
  Eigen::Isometry3d CameraPoseW() const;
  struct Handles;
  // camera_render's hook: with ball.sensor = camera_render, each camera frame's detection is
  // detector(frame) instead of the camera model's; the constructor installs
  // RenderedCameraDetector(config) (sim/camera_render.h), a test may wrap or replace it (an
  // empty detector: a std::logic_error at the first frame). The frame's `state` are the model
  // and a scratch mjData holding the true state at t_capture with its kinematics and cameras computed
  // (mj_kinematics, mj_camlight): what an offscreen render of that instant needs; `ball_W` is
  // the truth (for statistics only). The Simulation stamps t_capture and t_arrival. Not called
  // for a frame before ReleaseMotion::visible_from (a toss in the thrower's hand).
  struct CameraFrame {
    long frame = 0;
    double t_capture = 0.0;                                  // s
    Eigen::Isometry3d T_WC = Eigen::Isometry3d::Identity();  // camera in W (true trunk)
    Eigen::Vector3d ball_W = Eigen::Vector3d::Zero();        // m, true centre
    bool visible = true;  // false before ReleaseMotion::visible_from
    const Handles* state = nullptr;
  };
  using CameraDetector = std::function<std::optional<BallMeasurement>(const CameraFrame&)>;
  void SetCameraDetector(CameraDetector detector);

  // Moves the (visual only) target marker of the scene to p_W.
  void SetTargetMarker(const Eigen::Vector3d& p_W);

  // One control tick (see the header comment). Returns what happened.
  TickInfo Tick(Controller& controller);

  double time() const;
  // Noise-free, now. Without `centroidal` the centroidal fields are left unset
  // (has_centroidal false): it saves the pass of FillCentroidal.
  RobotState TrueState(bool centroidal = true) const;
  // Fills the centroidal fields of `s` (robot_state.h) from its base and joint state, with
  // the nominal masses and inertias, setup.robot.bodies (what the controllers assume: the true
  // ones without a truth; rotor inertia, armature, is not rigid-body inertia and is left out):
  // control/robot_state.h's FillCentroidal. Does not touch the simulation's own state.
  // TrueState's centroidal fields use the true bodies (those with the truth's mass, inertia
  // and trunk-CoM changes, as in the MuJoCo model).
  void FillCentroidal(RobotState* s) const;
  BallState Ball() const;
  bool BallReleased() const;
  // World position of each foot centre (m), true.
  std::array<Eigen::Vector3d, kNumLegs> FootPositions() const;
  // Whole-robot centre of mass in W (m), true.
  Eigen::Vector3d RobotCoM() const;

  // Why the simulation stopped (see the header comment); empty while it runs.
  const std::string& Fault() const;
  // |qpos|, |qvel| beyond this (m, rad, m/s, rad/s) mean the state has diverged.
  static constexpr double kMaxStateMagnitude = 1e4;

  // Where a tick's thread-CPU time goes (bench sim, issue #12 "Simulation speed"), summed over
  // the ticks since Reset while profiling is on (EnableProfile; off by default: the clock reads,
  // 4 per tick, cost ~1 % of an episode). measure_s: the noisy measurement (TrueState, noise,
  // centroidal fill); control_s: Controller::Compute; physics_s: the physics steps (torque
  // clamps, ball hold, mj_step, fault and contact checks). contacts / constraints: summed
  // MuJoCo ncon / nefc after each step (divide by steps for the mean).
  struct TickProfile {
    double measure_s = 0.0, control_s = 0.0, physics_s = 0.0;  // s, thread CPU
    long ticks = 0, steps = 0;
    double contacts = 0.0, constraints = 0.0;
  };
  void EnableProfile(bool on);
  const TickProfile& Profile() const;

  // MuJoCo warnings raised since Reset (contact buffer full, bad qacc = instability / NaN...).
  int WarningCount() const;
  std::string WarningText() const;  // e.g. "CONTACTFULL x3; BADQACC x1", empty if none

  // The nominal setup (the configuration's sections the controllers are given too), whatever
  // the truth.
  const SimSetup& setup() const { return setup_; }
  // The truth this simulation runs (none: the nominal model).
  const std::optional<EpisodeTruth>& truth() const;
  // Torque limit of joint i (N m).
  double TorqueLimit(int joint) const;
  // Position limits of joint i (rad); false if the joint is unlimited (the URDF's continuous
  // thigh joints).
  bool PositionLimits(int joint, double* lower, double* upper) const;

  // For the renderer (src/bbq/sim only): the mjModel / mjData behind this simulation.
  const Handles& handles() const;

 private:
  struct Impl;
  void Build(const std::optional<EpisodeTruth>& truth);
  SimSetup setup_;
  std::unique_ptr<Impl> impl_;
};

// Resolves a config path: absolute as is, relative ones from the source tree (BBQ_SOURCE_DIR).
std::string ResolveSourcePath(const std::string& path);

}  // namespace bbq
