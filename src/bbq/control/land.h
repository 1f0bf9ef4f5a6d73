// Landing controller (paper §IV-C): on the first foot contact, a joint-space PD that damps the
// impact, then a squat to a rest pose which is held. Pure: no simulator, no clock; its state is
// the touchdown (latched by Begin) and the start of the squat (latched on its first tick).
//
// Frames: W world, B base (robot_state.h); J_i the foot Jacobian in B (leg_kinematics.h).
//
// Phase "land" (t_td <= t < t_td + damp_time):
//   τ = K_d (q_td − q) − D_d dq − Σ_{i in contact} J_iᵀ R_WBᵀ f_W,   f_W = (0, 0, m g / n_c)
// q_td the joints at touchdown, n_c the number of feet in contact at this tick (no
// feed-forward if none; off if damp_gravity_compensation is false). f_W is the force of the
// ground on the robot, hence the minus sign (DESIGN.md §3.5). The PD is soft in position and
// stiff in damping: it absorbs the impact rather than holding a pose.
//
// Phase "squat" (t_td + damp_time <= t < t_td + damp_time + squat_time), squat_mpc: the jump's
// convex MPC (control/jump_mpc.h, same parameters and loop latency) tracks an SRBM reference
// from the state at the start of the squat (CoM c_s, angles Θ_s, yaw kept) to rest, eased by
// s(u) = CubicEase((t − t_s) / squat_time):
//   c(t) = (c_s,x, c_s,y, c_s,z + s (z_rest − c_s,z)),  Θ(t) = (1 − s) Θ_s + s (0, 0, ψ_s),
//   velocities and rates their time derivatives, z_rest = rest_height + foot_radius + (c − p_WB)_z
// (the CoM under the hips' rest height), with the horizon ending at the end of the squat; its
// QP solved every squat_mpc_period, the ticks between applying that solve's forces.
// Without squat_mpc (or with no foot down), and in "rest" after the squat, the stand
// controller's law (control/stand.h) with the stance and crouch both at the rest height:
// joints eased from the joints at its start to StandJoints(rest_height) over squat_time, joint
// PD with the squat gains, and gravity compensation m g / 4 on every foot. The rest pose is
// held indefinitely.
#pragma once

#include <string_view>

#include "bbq/control/jump_mpc.h"
#include "bbq/control/params.h"
#include "bbq/control/robot_state.h"
#include "bbq/control/stand.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"

namespace bbq {

class LandController {
 public:
  enum class Stage { kDamp, kSquat, kRest };

  // Throws std::invalid_argument if rest_height is not reachable. `mpc`: the squat MPC's
  // parameters; `command_latency` (s): the loop latency it compensates.
  LandController(const LandParams& params, const JumpMpcParams& mpc, const RobotParams& robot,
                 const WorldParams& world, double command_latency = 0.0);

  // Latches the touchdown: time and joints of `state`.
  void Begin(const RobotState& touchdown);
  // Requires Begin (throws std::logic_error otherwise). No heap allocation.
  JointCommand Compute(const RobotState& state);

  // Stage at time t (s, RobotState clock); requires Begin.
  Stage StageAt(double t) const;
  // "land", "squat" or "rest" of the last Compute ("land" before any).
  std::string_view Phase() const;
  // Time (s) from which the rest pose is held; requires Begin.
  double RestTime() const;
  const Vector12d& touchdown_joints() const { return q_td_; }
  const Eigen::Vector3d& rest_joints() const { return squat_.crouch_joints(); }

 private:
  static StandParams SquatParams(const LandParams& p);
  void BeginSquatReference(const RobotState& state);

  LandParams p_;
  RobotParams robot_;
  double g_;
  LegKinematics kin_;
  StandController squat_;
  JumpMpc mpc_;
  JumpReference squat_ref_;
  bool begun_ = false;
  bool squat_begun_ = false;  // the MPC squat's reference is built
  bool pd_begun_ = false;     // the PD law (squat or rest hold) has latched its start
  double t_td_ = 0.0;
  Vector12d q_td_ = Vector12d::Zero();
  Stage stage_ = Stage::kDamp;
};

}  // namespace bbq
