#include "bbq/control/land.h"

#include <stdexcept>

#include "bbq/control/ease.h"

namespace bbq {

StandParams LandController::SquatParams(const LandParams& p) {
  StandParams s;
  s.stand_fraction = p.rest_fraction;
  s.crouch_fraction = p.rest_fraction;
  s.rise_time = p.squat_time;
  s.hold_time = 0.0;
  // Lowering from the rest height to itself keeps the joints: any positive duration will do.
  s.lower_time = p.squat_time;
  s.gravity_ramp_time = 0.0;
  s.level_feedback = p.squat_level_feedback;
  s.kp = p.squat_kp;
  s.kd = p.squat_kd;
  return s;
}

LandController::LandController(const LandParams& params, const JumpMpcParams& mpc,
                               const RobotParams& robot, const WorldParams& world,
                               double command_latency)
    : p_(params),
      robot_(robot),
      g_(world.gravity),
      kin_(robot),
      squat_(SquatParams(params), robot, world, command_latency),
      mpc_(mpc, robot, world, command_latency) {
  constexpr int kSamples = 21;
  squat_ref_.t.resize(kSamples);
  squat_ref_.x.resize(kSamples);
}

void LandController::BeginSquatReference(const RobotState& state) {
  const Srbm3d::State x_s = mpc_.MeasuredState(state);
  const double z_rest =
      p_.RestHeight(robot_) + robot_.foot_radius + (x_s(Srbm3d::kPos + 2) - state.p_WB.z());
  const int n = static_cast<int>(squat_ref_.t.size());
  for (int k = 0; k < n; ++k) {
    const double u = double(k) / (n - 1);
    double ds = 0.0;
    const double s = CubicEase(u, &ds);
    const double rate = ds / p_.squat_time;  // ds/dt
    Srbm3d::State x = Srbm3d::State::Zero();
    x(Srbm3d::kPos + 0) = x_s(Srbm3d::kPos + 0);
    x(Srbm3d::kPos + 1) = x_s(Srbm3d::kPos + 1);
    const double dz = z_rest - x_s(Srbm3d::kPos + 2);
    x(Srbm3d::kPos + 2) = x_s(Srbm3d::kPos + 2) + s * dz;
    x(Srbm3d::kVel + 2) = rate * dz;
    for (int a = 0; a < 2; ++a) {  // roll and pitch to level; yaw kept
      x(Srbm3d::kTheta + a) = (1.0 - s) * x_s(Srbm3d::kTheta + a);
      x(Srbm3d::kOmega + a) = -rate * x_s(Srbm3d::kTheta + a);
    }
    x(Srbm3d::kTheta + 2) = x_s(Srbm3d::kTheta + 2);
    x(Srbm3d::kGravity) = g_;
    squat_ref_.t[k] = state.t + u * p_.squat_time;
    squat_ref_.x[k] = x;
  }
  squat_ref_.t_takeoff = state.t + p_.squat_time;
}

void LandController::Begin(const RobotState& touchdown) {
  begun_ = true;
  squat_begun_ = false;
  pd_begun_ = false;
  t_td_ = touchdown.t;
  q_td_ = touchdown.q;
  stage_ = Stage::kDamp;
}

double LandController::RestTime() const {
  return t_td_ + p_.damp_time + p_.squat_time;
}

LandController::Stage LandController::StageAt(double t) const {
  if (t < t_td_ + p_.damp_time) return Stage::kDamp;
  if (t < RestTime()) return Stage::kSquat;
  return Stage::kRest;
}

std::string_view LandController::Phase() const {
  switch (stage_) {
    case Stage::kDamp:
      return "land";
    case Stage::kSquat:
      return "squat";
    case Stage::kRest:
      return "rest";
  }
  return "land";
}

JointCommand LandController::Compute(const RobotState& state) {
  if (!begun_) throw std::logic_error("LandController::Compute before Begin");
  stage_ = StageAt(state.t);
  const bool any_contact =
      state.contact[0] || state.contact[1] || state.contact[2] || state.contact[3];
  if (stage_ == Stage::kSquat && p_.squat_mpc && any_contact) {
    if (!squat_begun_) {
      BeginSquatReference(state);
      mpc_.ForgetSolve();  // the squat's own reference: solved at its first tick
      squat_begun_ = true;
    }
    return mpc_.Compute(state, squat_ref_, state.t, p_.squat_mpc_period);
  }
  if (stage_ != Stage::kDamp) {
    // The PD squat (or the MPC's stand-in while no foot is down), then the rest hold: eased
    // from the joints where it begins.
    if (!pd_begun_) {
      squat_.Begin(state);
      pd_begun_ = true;
    }
    return squat_.Compute(state);
  }

  JointCommand cmd;
  int n_contact = 0;
  for (bool c : state.contact) n_contact += c ? 1 : 0;
  const bool feed_forward = p_.damp_gravity_compensation && n_contact > 0;
  const Eigen::Vector3d f_W(0.0, 0.0, feed_forward ? robot_.mass * g_ / n_contact : 0.0);
  const Eigen::Vector3d f_B = state.q_WB.toRotationMatrix().transpose() * f_W;
  for (int i = 0; i < kNumLegs; ++i) {
    Eigen::Vector3d tau;
    for (int j = 0; j < 3; ++j) {
      const int k = 3 * i + j;
      tau[j] = p_.damp_kp[j] * (q_td_[k] - state.q[k]) - p_.damp_kd[j] * state.dq[k];
    }
    if (feed_forward && state.contact[i]) {
      tau -= kin_.FootJacobian(i, state.q.segment<3>(3 * i)).transpose() * f_B;
      cmd.grf_W[i] = f_W;
    }
    cmd.tau.segment<3>(3 * i) = tau;
  }
  return cmd;
}

}  // namespace bbq
