// Open-loop jump: applies the plan's ground reaction forces as they are, no feedback. The
// baseline the MPC must beat, and a jump controller that needs nothing but the plan.
//
// The plan's input on knot interval k (zero-order hold, as the planner's model):
//   u = [f_fx, f_fz, f_rx, f_rz] = plan.inputs[k],  k = floor((t − t_jump) / δt) clamped to
//   [0, N − 2],  δt = (t_takeoff − t_jump) / (N − 1),
// forces of the ground on the front and rear leg pairs in the plane (W x, z). Each pair's force
// is split equally between its two feet, with no lateral part:
//   f_FR,W = f_FL,W = (f_fx, 0, f_fz) / 2,   f_RR,W = f_RL,W = (f_rx, 0, f_rz) / 2,
// and turned into joint torques with the foot Jacobian in B (DESIGN.md §3.5):
//   τ_i = −J_iᵀ R_WBᵀ f_i,W.
#pragma once

#include "bbq/control/jump_controller.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"

namespace bbq {

class PlanFeedforwardJump final : public JumpController {
 public:
  explicit PlanFeedforwardJump(const RobotParams& robot);

  // Nothing to prepare or reset: the command is a function of (state, plan, t) alone.
  void Prepare(const Plan&, double) override {}
  void Start(const RobotState&, const Plan&, double) override {}
  // Throws std::invalid_argument if the plan has no inputs. No heap allocation.
  JointCommand Compute(const RobotState& state, const Plan& plan, double t) override;

  // The plan's planar input at time t (s, since release), as defined above.
  static Eigen::Vector4d PlanInput(const Plan& plan, double t);

 private:
  LegKinematics kin_;
};

}  // namespace bbq
