#include "bbq/control/stand.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "bbq/control/base_state.h"

namespace bbq {
namespace {

// Cubic ease on [0, 1]: s(0) = 0, s(1) = 1, s'(0) = s'(1) = 0. Returns s and ds/du.
double Ease(double u, double* ds) {
  u = std::clamp(u, 0.0, 1.0);
  *ds = 6.0 * u * (1.0 - u);
  return u * u * (3.0 - 2.0 * u);
}

}  // namespace

StandController::StandController(const StandParams& params, const RobotParams& robot,
                                 const WorldParams& world, double command_latency)
    : p_(params),
      latency_(command_latency >= 0.0
                   ? command_latency
                   : throw std::invalid_argument("StandController: latency < 0")),
      robot_(robot),
      g_(world.gravity),
      kin_(robot),
      q_stand_(kin_.StandJoints(params.StandHeight(robot))),
      q_crouch_(kin_.StandJoints(params.CrouchHeight(robot))) {}

void StandController::Begin(const RobotState& state) {
  t0_ = state.t;
  q_start_ = state.q;
}

double StandController::CrouchTime() const {
  return t0_.value() + p_.rise_time + p_.hold_time + p_.lower_time;
}

Eigen::Vector3d StandController::Reference(int leg, double t, Eigen::Vector3d* dq_ref) const {
  const double tau = t - t0_.value_or(t - p_.rise_time);
  const Eigen::Vector3d q0 = t0_ ? Eigen::Vector3d(q_start_.segment<3>(3 * leg)) : q_stand_;
  double ds = 0.0;
  Eigen::Vector3d q, dq = Eigen::Vector3d::Zero();
  if (tau < p_.rise_time) {
    const double s = Ease(tau / p_.rise_time, &ds);
    q = q0 + s * (q_stand_ - q0);
    dq = ds / p_.rise_time * (q_stand_ - q0);
  } else if (tau < p_.rise_time + p_.hold_time) {
    q = q_stand_;
  } else {
    const double s = Ease((tau - p_.rise_time - p_.hold_time) / p_.lower_time, &ds);
    q = q_stand_ + s * (q_crouch_ - q_stand_);
    dq = ds / p_.lower_time * (q_crouch_ - q_stand_);
  }
  if (dq_ref) *dq_ref = dq;
  return q;
}

JointCommand StandController::Compute(const RobotState& state) {
  if (!t0_) Begin(state);
  t_last_ = state.t;
  double ds_unused = 0.0;
  const double w =
      p_.gravity_ramp_time > 0.0 ? Ease((state.t - *t0_) / p_.gravity_ramp_time, &ds_unused) : 1.0;
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  const Eigen::Vector3d f_W(0.0, 0.0, w * robot_.mass * g_ / kNumLegs);
  const Eigen::Vector3d f_B = R_WB.transpose() * f_W;

  // Roll and pitch for the levelling, low-passed (R_WB = R_z(ψ) R_y(θ) R_x(φ), R_rp = R_y R_x).
  const Eigen::Vector3d euler = EulerZyx(R_WB);
  const Eigen::Vector2d tilt(euler[0], euler[1]);
  const double dt = state.t - t_tilt_;
  if (!tilt_set_ || p_.level_filter <= 0.0 || dt < 0.0 || dt > 0.05) {
    tilt_ = tilt;  // first tick, no filter, or a jump in time: start from the measurement
    tilt_set_ = true;
  } else {
    tilt_ += (dt / (p_.level_filter + dt)) * (tilt - tilt_);
  }
  t_tilt_ = state.t;
  const Eigen::Matrix3d R_rp = (Eigen::AngleAxisd(tilt_[1], Eigen::Vector3d::UnitY()) *
                                Eigen::AngleAxisd(tilt_[0], Eigen::Vector3d::UnitX()))
                                   .toRotationMatrix();

  JointCommand cmd;
  for (int i = 0; i < kNumLegs; ++i) {
    Eigen::Vector3d dq_ref;
    Eigen::Vector3d q_ref = Reference(i, state.t, &dq_ref);
    if (p_.level_feedback) {
      Eigen::Vector3d q_level;
      if (kin_.InverseKinematics(i, R_rp * kin_.FootPosition(i, q_ref), &q_level)) q_ref = q_level;
    }
    const Eigen::Vector3d q = state.q.segment<3>(3 * i);
    const Eigen::Vector3d dq = state.dq.segment<3>(3 * i);
    Eigen::Vector3d tau = -kin_.FootJacobian(i, q).transpose() * f_B;
    for (int j = 0; j < 3; ++j)
      tau[j] += p_.kp[j] * (q_ref[j] - (q[j] + latency_ * dq[j])) + p_.kd[j] * (dq_ref[j] - dq[j]);
    cmd.tau.segment<3>(3 * i) = tau;
    cmd.grf_W[i] = f_W;
  }
  return cmd;
}

std::string_view StandController::Phase() const {
  if (!t0_) return "stand";
  const double tau = t_last_ - *t0_;
  if (tau < p_.rise_time + p_.hold_time) return "stand";
  if (tau < p_.rise_time + p_.hold_time + p_.lower_time) return "lower";
  return "wait";
}

}  // namespace bbq
