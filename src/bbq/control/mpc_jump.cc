#include "bbq/control/mpc_jump.h"

#include <stdexcept>

namespace bbq {

MpcJump::MpcJump(const JumpMpcParams& params, const RobotParams& robot, const WorldParams& world,
                 double command_latency)
    : mpc_(params, robot, world, command_latency), gravity_(world.gravity) {}

void MpcJump::Prepare(const Plan& plan, double t_release) {
  reference_ = JumpReferenceFromPlan(plan, t_release, gravity_);
  reference_.Validate();
  t_release_ = t_release;
  prepared_ = true;
}

JointCommand MpcJump::Compute(const RobotState& state, const Plan&, double t) {
  if (!prepared_) throw std::logic_error("MpcJump::Compute before Prepare");
  return mpc_.Compute(state, reference_, t_release_ + t);
}

}  // namespace bbq
