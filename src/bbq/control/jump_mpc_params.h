// Parameters of the jump controller's convex MPC (control/jump_mpc.h); section `jump_mpc` of
// ControlParams. SI units.
#pragma once

#include <array>

namespace bbq {

struct JumpMpcParams {
  int horizon = 10;          // knots, h (the most; cut near take-off by the dynamic horizon)
  double dt_min = 0.01;      // s, shortest knot (DESIGN.md §3.3)
  double friction = 0.6;     // μ of the friction pyramids, -
  double force_max = 250.0;  // N, normal force bound per foot
  // Diagonal state weights Q (per unit² of the state), [x, y, z] components of each block.
  std::array<double, 3> q_angle = {20.0, 20.0, 5.0};           // 1/rad², roll pitch yaw
  // Added to the roll weight per metre the stance moves the CoM sideways (JumpReference::
  // stance_lateral_shift): the legs, abducting under a trunk that moves over fixed feet, turn it
  // (a rate offset up to 0.44 rad/s). Measured at 8 ms with the ball 5-12 cm aside: with the
  // roll weight alone the trunk left the ground 12-34 mrad past the plan's roll (1.8-2.7 cm of
  // landing), with this 4-7 mrad (0.4-1.3 cm).
  double lateral_roll_weight = 4000.0;                         // 1/(rad² m)
  std::array<double, 3> q_position = {50.0, 50.0, 100.0};      // 1/m²
  std::array<double, 3> q_angular_velocity = {1.0, 1.0, 1.0};  // s²/rad²
  std::array<double, 3> q_velocity = {5.0, 5.0, 10.0};         // s²/m²
  double terminal_scale = 5.0;  // Q_p = terminal_scale Q at the last knot (≥ 1: Q_p ≥ Q), -
  // Weight of the predicted landing error (∇x_land · take-off error)² in the terminal cost,
  // 1/m² (0: off).
  double landing_weight = 1e4;
  // W, 1/N² (same cost units as Q). In MuJoCo (8 ms latency, push to ż = 1.6 m/s in 0.2 s)
  // 1e-6 reached ż = 1.55, ẋ = 0.495 m/s at take-off (ref. 1.6, 0.5); 1e-5 only 1.52, 0.475.
  double force_weight = 1e-6;
  // CoM in the base frame B (m), used only for a RobotState without the centroidal estimate.
  std::array<double, 3> com_offset = {0.0, 0.0, 0.0};
  // The model's mass is the robot's (RobotParams::mass; the paper used 35 kg against ~22 kg).
  // Add the torque I_r q̈_ref that spins the rotors instead of pushing the ground, I_r the
  // robot's reflected rotor inertia (RobotParams::armature_*) and q̈_ref the stance legs' joint
  // accelerations along the reference.
  bool rotor_feedforward = true;
  // Also carry the thigh and calf masses (RobotParams) along the reference: the torque that
  // accelerates them and holds their weight, which −Jᵀf alone leaves to the GRF.
  bool link_feedforward = true;
  // The joints' viscous and Coulomb friction (N m s/rad, N m; smoothed over
  // joint_friction_speed, rad/s), also compensated along the reference: b q̇ + f tanh(q̇ / v).
  double joint_damping = 0.1;
  double joint_friction = 0.1;
  double joint_friction_speed = 0.05;
  bool warm_start = true;  // start each QP from the previous tick's active set (speed only)
  // s, how often the jump's stance solves its QP (MpcJump; 0: every tick). The ticks between
  // apply the last solve's forces for their knot, mapped to torques at the measured state
  // (JumpMpc::Compute with this resolve period). A re-plan's new reference is solved at once.
  double period = 0.0;

  template <class V>
  void visit(V& v) {
    v("horizon", horizon, 1, 16, "knots");
    v("dt_min", dt_min, 1e-4, 0.1, "s");
    v("friction", friction, 0.01, 5.0, "-");
    v("force_max", force_max, 1.0, 5000.0, "N");
    v("q_angle", q_angle, 0.0, 1e6, "1/rad^2");
    v("lateral_roll_weight", lateral_roll_weight, 0.0, 1e8, "1/(rad^2 m)");
    v("q_position", q_position, 0.0, 1e6, "1/m^2");
    v("q_angular_velocity", q_angular_velocity, 0.0, 1e6, "s^2/rad^2");
    v("q_velocity", q_velocity, 0.0, 1e6, "s^2/m^2");
    v("terminal_scale", terminal_scale, 1.0, 1e3, "-");
    v("landing_weight", landing_weight, 0.0, 1e9, "1/m^2");
    v("force_weight", force_weight, 1e-12, 1.0, "1/N^2");
    v("com_offset", com_offset, -0.5, 0.5, "m");
    v("rotor_feedforward", rotor_feedforward);
    v("link_feedforward", link_feedforward);
    v("joint_damping", joint_damping, 0.0, 10.0, "N m s/rad");
    v("joint_friction", joint_friction, 0.0, 10.0, "N m");
    v("joint_friction_speed", joint_friction_speed, 1e-4, 10.0, "rad/s");
    v("warm_start", warm_start);
    v("period", period, 0.0, 0.1, "s");
  }
};

}  // namespace bbq
