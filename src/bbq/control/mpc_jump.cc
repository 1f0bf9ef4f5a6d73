#include "bbq/control/mpc_jump.h"

#include <stdexcept>
#include <utility>

namespace bbq {

MpcJump::MpcJump(const JumpMpcParams& params, const RobotParams& robot, const WorldParams& world,
                 double command_latency)
    : mpc_(params, robot, world, command_latency),
      period_(params.period),
      gravity_(world.gravity) {}

void MpcJump::Prepare(const Plan& plan, double t_release) {
  reference_ = JumpReferenceFromPlan(plan, t_release, gravity_);
  reference_.Validate();
  t_release_ = t_release;
  prepared_ = true;
  mpc_.ForgetSolve();
}

void MpcJump::PrepareNext(const Plan& plan, double t_origin) {
  next_reference_ = JumpReferenceFromPlan(plan, t_origin, gravity_);
  next_reference_.Validate();
  next_t_release_ = t_origin;
  next_prepared_ = true;
}

void MpcJump::AdoptNext() {
  if (!next_prepared_) throw std::logic_error("MpcJump::AdoptNext before PrepareNext");
  std::swap(reference_, next_reference_);
  t_release_ = next_t_release_;
  prepared_ = true;
  next_prepared_ = false;
  mpc_.ForgetSolve();  // the new reference: solved at the next tick
}

JointCommand MpcJump::Compute(const RobotState& state, const Plan&, double t) {
  if (!prepared_) throw std::logic_error("MpcJump::Compute before Prepare");
  return mpc_.Compute(state, reference_, t_release_ + t, period_);
}

}  // namespace bbq
