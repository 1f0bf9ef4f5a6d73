// Stand controller: from the initial joints to the nominal stance, down to the crouched
// waiting pose, then holds it indefinitely. Pure: no simulator, no clock; the only state is the
// start (time and joints) latched on the first Compute call or by Begin, and the levelling's
// filtered tilt.
//
// Reference (per leg, all legs alike): q_ref(t) is a smooth (cubic ease, zero end velocities)
// interpolation in joint space
//   q_start --rise_time--> q_stand --hold_time--> q_stand --lower_time--> q_crouch (held)
// with q_stand = StandJoints(stand_height), q_crouch = StandJoints(crouch_height): foot straight
// below the thigh joint (so the feet stay under the hips, as the planner assumes).
// Levelling (level_feedback): the reference foot position p_B = FK(q_ref) is replaced by
// R_rp p_B, R_rp the roll-pitch part of R_WB (R_WB = R_z(yaw) R_rp) from the measured roll and
// pitch low-passed with time constant level_filter, and q_ref by its IK. With the feet fixed on the ground, p_B(level) = R_rp p_B(now): the legs are asked for
// the shape they would have under a level trunk, so they push the trunk back to level (the
// reference is kept as is where the IK fails).
// Command:
//   tau = kp (q_ref - q_L) + kd (dq_ref - dq) - w(t) J(q)^T R_WB^T f_W,   f_W = (0, 0, m g / 4)
// with q_L = q + L dq the joints predicted over the loop latency L (command_latency: the torque
// acts L after the measurement); without it the PD oscillated in pitch at 20 ms (measured).
// with J the foot Jacobian in B (LegKinematics), m the robot mass, and w(t) ramping 0 -> 1 over
// gravity_ramp_time (the robot starts with its feet just above the floor). f_W is the force of
// the ground on the robot (DESIGN.md §3.5); it is reported in JointCommand::grf_W.
#pragma once

#include <optional>
#include <string_view>

#include "bbq/control/params.h"
#include "bbq/control/robot_state.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"

namespace bbq {

class StandController {
 public:
  // Throws std::invalid_argument if a height is not reachable (LegKinematics::StandJoints) or
  // command_latency < 0. command_latency (s): the loop latency the PD compensates.
  StandController(const StandParams& params, const RobotParams& robot, const WorldParams& world,
                  double command_latency = 0.0);

  // Latches the start: time and joints of `state`. Called by the first Compute if not before.
  void Begin(const RobotState& state);
  JointCommand Compute(const RobotState& state);
  // "stand" while rising and holding the stance, "lower", then "wait" once crouched.
  std::string_view Phase() const;

  // The joint reference of `leg` at time t (s, absolute); dq_ref (rad/s) optional. Before
  // Begin, the start is taken as q_stand.
  Eigen::Vector3d Reference(int leg, double t, Eigen::Vector3d* dq_ref = nullptr) const;
  // Time (s, absolute) at which the crouch is reached; requires Begin.
  double CrouchTime() const;
  const Eigen::Vector3d& stand_joints() const { return q_stand_; }
  const Eigen::Vector3d& crouch_joints() const { return q_crouch_; }

 private:
  StandParams p_;
  double latency_;  // s
  RobotParams robot_;
  double g_;
  LegKinematics kin_;
  Eigen::Vector3d q_stand_, q_crouch_;
  std::optional<double> t0_;
  Vector12d q_start_ = Vector12d::Zero();
  double t_last_ = 0.0;
  // Levelling: filtered (roll, pitch), rad, and the time of its last update.
  Eigen::Vector2d tilt_ = Eigen::Vector2d::Zero();
  double t_tilt_ = 0.0;
  bool tilt_set_ = false;
};

}  // namespace bbq
