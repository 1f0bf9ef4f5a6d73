// Flight controller (paper §IV-B): from take-off to the hit the legs are frozen, then the feet
// are swung to landing positions under a Cartesian impedance. Pure: no simulator, no clock;
// its only state is what Begin latches at take-off and the feet latched on the first impedance
// tick.
//
// Frames (DESIGN.md §2, control/robot_state.h):
//   W  world (x forward, y left, z up).
//   B  base (trunk) frame; R_WB = q_WB. Leg kinematics (model/leg_kinematics.h) give the foot
//      centre p_B = FK(q) relative to the base origin and J = dp_B/dq, both in B.
//   H  heading frame: W rotated about z by the yaw ψ0 of the trunk at take-off, R_WH = R_z(ψ0),
//      fixed for the whole flight. Its z axis is vertical whatever the trunk's pitch and roll,
//      so "feet under the trunk" means the same thing for a pitched trunk.
//
// Phase 1, "freeze" (t < t_impedance, the owner passes t_hit + delay):
//   τ = K_q (q0 + δ − q) − D_q dq,      q0 = q + L dq at take-off: the joints when the freeze
// torques arrive (L = command_latency, the loop latency); δ the attitude servo's offset, δ_φ on
// every hip joint and δ_θ on every thigh joint.
// No gravity term: in flight the whole robot falls freely, gravity does not load the joints.
//
// Attitude servo (δ, until the planned hit). The trunk's roll and pitch at the hit set the
// direction the ball leaves in (on Table I ≈ 8 cm of landing y per mrad of roll, and 5-20 mm,
// typically 8, of landing x per mrad of pitch, measured between the servo off and on), and
// neither the stance nor the take-off leaves them as planned: the crouch stands at −1.9 mrad
// of roll (the robot's mass is not symmetric), and the legs, still swinging and unloading at
// take-off, kick the trunk when the freeze stops them (+4 mrad of pitch at the hit on Table I).
// In flight the angular momentum about the CoM is conserved: turning all four hips by δ_φ
// (joint axes +x in B) turns the trunk the other way about x, φ̇ = −c_φ δ̇_φ (c_φ the legs'
// share of the roll inertia), and all four thighs by δ_θ (axes +y) about y. So an integral law
// on each attitude error drives it to the plan's:
//   δ̇_φ = k_φ (φ + λ ω_x − φ_h),   δ̇_θ = k_θ (θ + λ ω_y − θ_ref(t + λ)),   |δ| ≤ δ_max,
// with θ_ref(t) = θ_h − θ̇_t (t_h − t) the plan's flight pitch (its take-off pitch rate θ̇_t), the
// attitude read ahead by λ = L + τ_s, the loop latency and the joint servo's lag, against the
// phase lag of both (k, τ_s, δ_max: FlightParams attitude_servo_*). After the hit δ is held.
//
// Phase 2, "impedance" (t ≥ t_impedance): per leg i
//   τ_i = J_iᵀ [K_p (p_i^des_B − p_i_B) + K_d (v_i^des_B − v_i_B)]
// with v_i_B = J_i dq_i the foot velocity relative to the base, in B, and K_p, K_d diagonal in
// B. The target is the paper's p^des_i = p + p⁰_i taken relative to the trunk and held in H:
//   r_i^des_H(t) = r_i^start_H + s(u) (p⁰_i_H − r_i^start_H),   u = (t − t_impedance) / T_swing
// where s is a cubic ease (s(0) = 0, s(1) = 1, zero end slopes; a step if T_swing = 0),
// r_i^start_H the foot relative to the base origin in H on the first impedance tick, and
//   p⁰_i_H = (±landing x, ±landing y, z_i^takeoff):  x and y from FlightParams, z the foot's
//   height relative to the base origin in H at take-off (the paper: "as at take-off").
// In B:  p_i^des_B = R_WBᵀ R_WH r_i^des_H, and since d(R_WBᵀ)/dt = −[ω_B]× R_WBᵀ,
//   v_i^des_B = −ω_B × p_i^des_B + R_WBᵀ R_WH ṙ_i^des_H.
// With swing_follows_roll (off by default) H is turned, at every tick, by the trunk's roll about
// its x axis (R_WL = R_WH R_x(φ), φ the roll of R_HB): the legs' sideways swing and the trunk's
// roll exchange angular momentum, so a level frame asked the legs to swing further the more the
// trunk rolled (after sideways jumps by 0.28-0.53 rad: FlightParams); the pitch and yaw still
// leave the targets where H has them. Then v_i^des_B also has R_BL (φ̇ e_x × r_i^des).
// The paper's p is the CoM; we use the base origin. The two differ by a constant offset in B
// (a few mm to cm), which only shifts the configured landing x, y, and it keeps the target
// independent of a CoM estimate.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string_view>

#include "bbq/control/params.h"
#include "bbq/control/robot_state.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"

namespace bbq {

// What the attitude servo aims at: the plan's trunk at the hit (times on RobotState's clock).
struct FlightAim {
  double t_hit = 0.0;       // s; ≤ the take-off's time: no servo
  double roll = 0.0;        // rad, φ_h (Plan::hit_roll)
  double pitch = 0.0;       // rad, θ_h (Plan::pitch_hit)
  double pitch_rate = 0.0;  // rad/s, θ̇_t: the plan's flight pitch rate (Plan::takeoff_state[5])
};

class FlightController {
 public:
  // command_latency (s, ≥ 0): the loop latency; the freeze holds the joints predicted for when
  // its torques arrive.
  FlightController(const FlightParams& params, const RobotParams& robot,
                   double command_latency = 0.0);

  // Latches the take-off: joints to hold, heading ψ0, feet heights in H. From `t_impedance`
  // (s, same clock as RobotState::t) on, the impedance law runs.
  // The attitude servo runs until aim.t_hit.
  void Begin(const RobotState& takeoff, double t_impedance, const FlightAim& aim);
  // Requires Begin (throws std::logic_error otherwise). No heap allocation.
  JointCommand Compute(const RobotState& state);
  // "freeze" before t_impedance, "impedance" after (of the last Compute).
  std::string_view Phase() const { return impedance_ ? "impedance" : "freeze"; }

  // The impedance target of `leg` at `state` in B (m) and its velocity in B (m/s, optional).
  // Before the first impedance tick the start of the swing is the current foot.
  Eigen::Vector3d FootTarget_B(int leg, const RobotState& state,
                               Eigen::Vector3d* v_des_B = nullptr) const;
  // p⁰_i in H (m): the landing foot position relative to the base origin. Requires Begin.
  const Eigen::Vector3d& landing_offset_H(int leg) const { return p0_H_[leg]; }
  const Vector12d& frozen_joints() const { return q0_; }
  const Eigen::Matrix3d& R_WH() const { return R_WH_; }
  double t_impedance() const { return t_impedance_; }
  // δ = (δ_φ, δ_θ): the attitude servo's offset of every frozen hip and thigh joint (rad).
  const Eigen::Vector2d& servo_offset() const { return delta_; }

 private:
  // Foot `leg` relative to the base origin, in H (turned by the trunk's roll about H's x axis
  // with swing_follows_roll: R_WL).
  Eigen::Vector3d FootInH(int leg, const RobotState& state) const;
  Eigen::Matrix3d R_WL(const RobotState& state) const;

  FlightParams p_;
  double latency_;  // s
  LegKinematics kin_;
  bool begun_ = false;
  bool impedance_ = false;  // the first impedance tick has latched r_start_H_
  double t_impedance_ = 0.0;
  Vector12d q0_ = Vector12d::Zero();
  FlightAim aim_;
  Eigen::Vector2d delta_ = Eigen::Vector2d::Zero();  // δ_φ, δ_θ (rad)
  double t_servo_ = 0.0;                             // s, the servo's last update
  Eigen::Matrix3d R_WH_ = Eigen::Matrix3d::Identity();
  std::array<Eigen::Vector3d, kNumLegs> p0_H_{};
  std::array<Eigen::Vector3d, kNumLegs> r_start_H_{};
};

}  // namespace bbq
