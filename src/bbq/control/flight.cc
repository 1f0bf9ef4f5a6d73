#include "bbq/control/flight.h"

#include <algorithm>
#include <stdexcept>

#include "bbq/control/base_state.h"
#include "bbq/control/ease.h"

namespace bbq {

FlightController::FlightController(const FlightParams& params, const RobotParams& robot,
                                   double command_latency)
    : p_(params),
      latency_(command_latency >= 0.0
                   ? command_latency
                   : throw std::invalid_argument("FlightController: latency < 0")),
      kin_(robot) {}

Eigen::Matrix3d FlightController::R_WL(const RobotState& state) const {
  if (!p_.swing_follows_roll) return R_WH_;
  const double roll = EulerZyx(R_WH_.transpose() * state.q_WB.toRotationMatrix())[0];
  return R_WH_ * Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()).toRotationMatrix();
}

Eigen::Vector3d FlightController::FootInH(int leg, const RobotState& state) const {
  const Eigen::Vector3d p_B = kin_.FootPosition(leg, state.q.segment<3>(3 * leg));
  return R_WL(state).transpose() * (state.q_WB.toRotationMatrix() * p_B);
}

void FlightController::Begin(const RobotState& takeoff, double t_impedance,
                             const FlightAim& aim) {
  begun_ = true;
  impedance_ = false;
  t_impedance_ = t_impedance;
  aim_ = aim;
  delta_.setZero();
  t_servo_ = takeoff.t;
  q0_ = takeoff.q + latency_ * takeoff.dq;  // the joints when the freeze torques arrive
  const double yaw = EulerZyx(takeoff.q_WB.toRotationMatrix())[2];
  R_WH_ = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  for (int i = 0; i < kNumLegs; ++i) {
    // Under the thigh joint (the hip plus the thigh's offset along y).
    const RobotParams& r = kin_.robot();
    p0_H_[i] = Eigen::Vector3d(LegKinematics::SignX(i) * r.hip_x,
                               LegKinematics::SignY(i) * (r.hip_y + r.thigh_offset_y),
                               FootInH(i, takeoff)[2]);
    r_start_H_[i] = FootInH(i, takeoff);
  }
}

Eigen::Vector3d FlightController::FootTarget_B(int leg, const RobotState& state,
                                               Eigen::Vector3d* v_des_B) const {
  const Eigen::Vector3d start_H = impedance_ ? r_start_H_[leg] : FootInH(leg, state);
  const Eigen::Vector3d delta_H = p0_H_[leg] - start_H;
  Eigen::Vector3d r_H = p0_H_[leg];
  Eigen::Vector3d dr_H = Eigen::Vector3d::Zero();
  if (p_.swing_time > 0.0) {
    double ds = 0.0;
    const double s = CubicEase((state.t - t_impedance_) / p_.swing_time, &ds);
    r_H = start_H + s * delta_H;
    dr_H = (ds / p_.swing_time) * delta_H;
  }
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  const Eigen::Matrix3d R_BL = R_WB.transpose() * R_WL(state);
  const Eigen::Vector3d p_des_B = R_BL * r_H;
  if (v_des_B) {
    // d/dt R_BL = −[ω_B]× R_BL + R_BL [e_x]× φ̇ (the frame turns with the roll φ of R_HB).
    Eigen::Vector3d w = state.w_B;
    if (p_.swing_follows_roll) {
      const Eigen::Vector3d euler = EulerZyx(R_WH_.transpose() * R_WB);
      w -= EulerZyxRates(euler, state.w_B)[0] * R_BL.col(0);
    }
    *v_des_B = -w.cross(p_des_B) + R_BL * dr_H;
  }
  return p_des_B;
}

JointCommand FlightController::Compute(const RobotState& state) {
  if (!begun_) throw std::logic_error("FlightController::Compute before Begin");
  JointCommand cmd;
  if (state.t < t_impedance_) {
    if (state.t < aim_.t_hit) {  // the attitude servo (flight.h); a tick back in time adds nothing
      const double dt = std::clamp(state.t - t_servo_, 0.0, 0.05);
      const double lead = latency_ + p_.attitude_servo_lag;  // λ
      const Eigen::Vector3d euler = EulerZyx(state.q_WB.toRotationMatrix());
      const double pitch_ref = aim_.pitch - aim_.pitch_rate * (aim_.t_hit - state.t - lead);
      const Eigen::Vector2d error(euler[0] + lead * state.w_B[0] - aim_.roll,
                                  euler[1] + lead * state.w_B[1] - pitch_ref);
      for (int a = 0; a < 2; ++a)
        delta_[a] = std::clamp(delta_[a] + p_.attitude_servo_gain[a] * dt * error[a],
                               -p_.attitude_servo_max[a], p_.attitude_servo_max[a]);
      t_servo_ = state.t;
    }
    for (int k = 0; k < kNumJoints; ++k) {
      const int j = k % 3;
      const double q0 = q0_[k] + (j < 2 ? delta_[j] : 0.0);  // hip: δ_φ, thigh: δ_θ
      cmd.tau[k] = p_.freeze_kp[j] * (q0 - state.q[k]) - p_.freeze_kd[j] * state.dq[k];
    }
    return cmd;
  }
  if (!impedance_) {
    for (int i = 0; i < kNumLegs; ++i) r_start_H_[i] = FootInH(i, state);
    impedance_ = true;
  }
  const Eigen::Vector3d kp(p_.impedance_kp[0], p_.impedance_kp[1], p_.impedance_kp[2]);
  const Eigen::Vector3d kd(p_.impedance_kd[0], p_.impedance_kd[1], p_.impedance_kd[2]);
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d q = state.q.segment<3>(3 * i);
    const Eigen::Vector3d dq = state.dq.segment<3>(3 * i);
    const Eigen::Matrix3d J = kin_.FootJacobian(i, q);
    const Eigen::Vector3d p_B = kin_.FootPosition(i, q);
    const Eigen::Vector3d v_B = J * dq;
    Eigen::Vector3d v_des_B;
    const Eigen::Vector3d p_des_B = FootTarget_B(i, state, &v_des_B);
    const Eigen::Vector3d force_B = kp.cwiseProduct(p_des_B - p_B) + kd.cwiseProduct(v_des_B - v_B);
    cmd.tau.segment<3>(3 * i) = J.transpose() * force_B;
  }
  return cmd;
}

}  // namespace bbq
