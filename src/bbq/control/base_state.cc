#include "bbq/control/base_state.h"

#include <algorithm>
#include <cmath>

namespace bbq {

Eigen::Vector3d EulerZyx(const Eigen::Matrix3d& R_WB) {
  // R_WB(2, 0) = −sin θ, R_WB(2, 1) = cos θ sin φ, R_WB(2, 2) = cos θ cos φ,
  // R_WB(1, 0) = cos θ sin ψ, R_WB(0, 0) = cos θ cos ψ.
  const double pitch = std::asin(std::clamp(-R_WB(2, 0), -1.0, 1.0));
  const double roll = std::atan2(R_WB(2, 1), R_WB(2, 2));
  const double yaw = std::atan2(R_WB(1, 0), R_WB(0, 0));
  return {roll, pitch, yaw};
}

Eigen::Vector3d EulerZyxRates(const Eigen::Vector3d& euler, const Eigen::Vector3d& w_B) {
  const double sr = std::sin(euler[0]), cr = std::cos(euler[0]);
  const double tp = std::tan(euler[1]), cp = std::cos(euler[1]);
  const double a = sr * w_B[1] + cr * w_B[2];
  return {w_B[0] + tp * a, cr * w_B[1] - sr * w_B[2], a / cp};
}

Vector6d PlanarState(const RobotState& state, const Eigen::Vector3d& c_B) {
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  const Eigen::Vector3d p_W = state.p_WB + R_WB * c_B;
  const Eigen::Vector3d v_W = state.v_WB + R_WB * state.w_B.cross(c_B);
  const Eigen::Vector3d euler = EulerZyx(R_WB);
  const Eigen::Vector3d rates = EulerZyxRates(euler, state.w_B);
  Vector6d x;
  x << p_W[0], p_W[2], euler[1], v_W[0], v_W[2], rates[1];
  return x;
}

Vector6d MeasuredPlanarState(const RobotState& state) {
  if (!state.has_centroidal) return PlanarState(state, Eigen::Vector3d::Zero());
  const double pitch = EulerZyx(state.q_WB.toRotationMatrix())[1];
  const Eigen::Vector3d w_locked = state.Ic_W.ldlt().solve(state.L_W);
  Vector6d x;
  x << state.com_W.x(), state.com_W.z(), pitch, state.vcom_W.x(), state.vcom_W.z(), w_locked.y();
  return x;
}

LateralStart MeasuredLateralStart(const RobotState& state, double y_feet) {
  LateralStart s;
  s.y_feet = y_feet;
  if (!state.has_centroidal) {
    s.y = state.p_WB.y();
    s.vy = state.v_WB.y();
    return s;
  }
  s.y = state.com_W.y();
  s.vy = state.vcom_W.y();
  s.base_offset = state.p_WB.y() - state.com_W.y();
  return s;
}

}  // namespace bbq
