#include "bbq/control/plan_feedforward.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace bbq {

PlanFeedforwardJump::PlanFeedforwardJump(const RobotParams& robot) : kin_(robot) {}

Eigen::Vector4d PlanFeedforwardJump::PlanInput(const Plan& plan, double t) {
  const int n_inputs = static_cast<int>(plan.inputs.size());
  if (n_inputs < 1) throw std::invalid_argument("PlanFeedforwardJump: the plan has no inputs");
  const double dt = (plan.t_takeoff - plan.t_jump) / n_inputs;
  const int k = dt > 0.0 ? static_cast<int>(std::floor((t - plan.t_jump) / dt)) : 0;
  return plan.inputs[std::clamp(k, 0, n_inputs - 1)];
}

JointCommand PlanFeedforwardJump::Compute(const RobotState& state, const Plan& plan, double t) {
  const Eigen::Vector4d u = PlanInput(plan, t);
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  JointCommand cmd;
  for (int i = 0; i < kNumLegs; ++i) {
    const bool front = LegKinematics::SignX(i) > 0.0;
    const Eigen::Vector3d f_W =
        0.5 * (front ? Eigen::Vector3d(u[0], 0.0, u[1]) : Eigen::Vector3d(u[2], 0.0, u[3]));
    const Eigen::Matrix3d J = kin_.FootJacobian(i, state.q.segment<3>(3 * i));
    cmd.tau.segment<3>(3 * i) = -J.transpose() * (R_WB.transpose() * f_W);
    cmd.grf_W[i] = f_W;
  }
  return cmd;
}

}  // namespace bbq
