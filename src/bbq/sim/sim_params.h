// Simulation parameters (MuJoCo harness, src/bbq/sim): part of the simulation's SimSetup
// (sim/sim_setup.h) and a section of the whole configuration (system/config.h). Pure struct: no
// MuJoCo here. Contact parameters use MuJoCo's conventions: solref = (time constant s, damping ratio -), solimp = (dmin,
// dmax, width m, midpoint, power); see models/aliengo/scene.xml and
// tests/sim/contact_calibration_test.cc for how the ball-trunk ones were chosen.
#pragma once

#include <array>
#include <string>

namespace bbq {

struct SimParams {
  // Stepping and loop.
  // MJCF; relative paths are from the source tree. Empty: the robot's, models/<robot>/scene.xml
  // (system/config.h SceneOf).
  std::string scene;
  double timestep = 0.0005;   // s, MuJoCo step (ball impacts need <= 0.5 ms, DESIGN.md §6)
  double control_dt = 0.001;  // s, control loop period (1 kHz); a multiple of timestep
  double latency_ms = 0.0;    // ms, sensor-to-actuator loop latency (command applied late)
  int seed = 1;               // -, seed of the sensor noise
  double duration = 8.0;      // s, longest episode (simulated time; it ends once the ball
                              // has landed and the robot is still)

  // Sensor noise: zero-mean Gaussian, standard deviations, added to what controllers see.
  double noise_joint_pos = 0.0005;  // rad
  double noise_joint_vel = 0.02;    // rad/s
  double noise_base_pos = 0.001;    // m
  double noise_base_rot = 0.002;    // rad, small rotation applied to q_WB
  double noise_base_vel = 0.01;     // m/s
  double noise_gyro = 0.005;        // rad/s
  double foot_contact_force = 5.0;  // N, touch-sensor normal force above which a foot is in contact

  // Joints and motors (applied on top of models/aliengo/aliengo.xml at load time).
  double joint_damping = 0.1;  // N m s/rad, viscous, every joint
  // Coulomb joint friction, smoothed: tau_f = -joint_friction tanh(w / joint_friction_speed),
  // applied as a joint torque by the harness (MuJoCo's frictionloss constraint costs ~25 % of
  // the step time here).
  double joint_friction = 0.1;         // N m, every joint
  double joint_friction_speed = 0.05;  // rad/s, smoothing speed of the friction
  // The joints' armature (reflected rotor inertia) is the robot's: RobotParams::armature_*.
  // Torque-speed limit (motoring quadrant only; braking keeps the full torque):
  // |tau| <= tau_max * clamp((w_max - |w|) / (w_max - w_knee), 0, 1), w_knee = knee * w_max,
  // w_max = robot.*_speed_limit.
  bool motor_speed_limit = true;
  double motor_knee_fraction = 0.6;  // -, fraction of the speed limit where torque starts to fall

  // Contacts.
  double impratio = 10.0;  // -, elliptic cone (scene.xml)
  // MuJoCo noslip solver: 0 = off (loaded feet creep ~0.2 mm/s under the stand's internal
  // forces); 2 stops the creep (< 0.02 mm in 5 s) for ~12 % more step time.
  int noslip_iterations = 2;                         // -
  std::array<double, 2> foot_solref = {0.005, 1.0};  // s, -: feet on the floor
  // Ball-trunk (frictionless pair): a linear spring-damper, e ~ exp(-pi z / sqrt(1 - z^2)) for
  // damping ratio z, but the 0.5 ms step scatters e with the phase of the first contact step by
  // ~ omega dt (omega = 1 / (dmax tc z)). tc = 0.03 s keeps the scatter within +-0.013 of 0.80
  // over 1-6 m/s and 0-60 deg (tests/sim/contact_calibration_test.cc), at 12 mm penetration at
  // 6 m/s and a 6.5 ms contact (a real tennis ball: ~5 ms). 0.02 s scattered +-0.02.
  std::array<double, 2> ball_trunk_solref = {0.03, 0.075};        // s, -: sets e (calibrated)
  std::array<double, 3> ball_trunk_solimp = {0.99, 0.99, 0.001};  // -, -, m
  std::array<double, 2> ball_floor_solref = {0.02, 0.1};  // s, -: tennis ball on a hard floor
  std::array<double, 3> ball_floor_solimp = {0.99, 0.99, 0.001};  // -, -, m

  // Initial state: joints of every leg [hip, thigh, calf] and the trunk dropped so the lowest
  // foot is `init_clearance` above the floor.
  std::array<double, 3> init_joints = {0.0, 0.8, -1.6};  // rad
  double init_clearance = 0.0;                           // m

  // Episode (bbq sim).
  // How an episode starts (system/episode.h, SavedStarts): "stand_up" simulates the stand-up from
  // the initial joints; "saved" starts from the pre-release state a full run with the same
  // config and model saved in this process (the first episode of each such key runs in full),
  // with the same results (landing, torques, joint ranges, summary) but a log that begins at
  // the release.
  std::string start = "stand_up";
  double release_time = 2.5;      // s, ball release after the start (robot is crouched by then)
  double settle_speed = 0.05;     // m/s, base speed below which the robot counts as settled
  double upright_tilt_max = 0.3;  // rad, |roll| and |pitch| limit for `upright_at_end`
  double success_radius = 0.1;    // m, landing error that still counts as success
  double video_fps = 30.0;        // Hz
  int video_width = 640;          // px
  int video_height = 360;         // px
  int strip_frames = 6;           // -, frames in the snapshot strip PNG

  template <class V>
  void visit(V& v) {
    v("scene", scene);
    v("timestep", timestep, 1e-5, 0.01, "s");
    v("control_dt", control_dt, 1e-4, 0.05, "s");
    v("latency_ms", latency_ms, 0.0, 20.0, "ms");
    v("seed", seed, 0, 1000000000, "-");
    v("duration", duration, 0.01, 600.0, "s");
    v("noise_joint_pos", noise_joint_pos, 0.0, 0.1, "rad");
    v("noise_joint_vel", noise_joint_vel, 0.0, 10.0, "rad/s");
    v("noise_base_pos", noise_base_pos, 0.0, 0.1, "m");
    v("noise_base_rot", noise_base_rot, 0.0, 0.1, "rad");
    v("noise_base_vel", noise_base_vel, 0.0, 1.0, "m/s");
    v("noise_gyro", noise_gyro, 0.0, 1.0, "rad/s");
    v("foot_contact_force", foot_contact_force, 0.0, 1000.0, "N");
    v("joint_damping", joint_damping, 0.0, 10.0, "N m s/rad");
    v("joint_friction", joint_friction, 0.0, 10.0, "N m");
    v("joint_friction_speed", joint_friction_speed, 1e-4, 10.0, "rad/s");
    v("motor_speed_limit", motor_speed_limit);
    v("motor_knee_fraction", motor_knee_fraction, 0.0, 0.99, "-");
    v("impratio", impratio, 1.0, 100.0, "-");
    v("noslip_iterations", noslip_iterations, 0, 100, "-");
    v("foot_solref", foot_solref, 0.0, 1.0, "s, -");
    v("ball_trunk_solref", ball_trunk_solref, 0.0, 1.0, "s, -");
    v("ball_trunk_solimp", ball_trunk_solimp, 0.0, 1.0, "-, -, m");
    v("ball_floor_solref", ball_floor_solref, 0.0, 1.0, "s, -");
    v("ball_floor_solimp", ball_floor_solimp, 0.0, 1.0, "-, -, m");
    v("init_joints", init_joints, -3.5, 3.5, "rad");
    v("init_clearance", init_clearance, 0.0, 1.0, "m");
    v("start", start, {"stand_up", "saved"});
    v("release_time", release_time, 0.0, 600.0, "s");
    v("settle_speed", settle_speed, 0.0, 10.0, "m/s");
    v("upright_tilt_max", upright_tilt_max, 0.0, 3.2, "rad");
    v("success_radius", success_radius, 0.0, 10.0, "m");
    v("video_fps", video_fps, 1.0, 240.0, "Hz");
    v("video_width", video_width, 16, 3840, "px");
    v("video_height", video_height, 16, 2160, "px");
    v("strip_frames", strip_frames, 1, 20, "-");
  }
};

}  // namespace bbq
