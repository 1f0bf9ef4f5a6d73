// The jump (stance) phase's controller as the phase machine sees it. The convex MPC
// (control/jump_mpc.h) plugs in through a thin adapter; PlanFeedforwardJump
// (control/plan_feedforward.h) is the open-loop baseline.
#pragma once

#include "bbq/control/robot_state.h"
#include "bbq/plan/plan.h"

namespace bbq {

class JumpController {
 public:
  virtual ~JumpController() = default;
  // Once per episode, when the plan is accepted (at the ball's release, outside the control
  // ticks, so it may allocate): build whatever the controller derives from the plan.
  // t_release (s) is the release on the RobotState clock. May throw std::invalid_argument
  // for a plan it cannot track; the phase machine then does not jump.
  virtual void Prepare(const Plan& plan, double t_release) = 0;
  // The jump's first tick, just before the first Compute: reset whatever the controller
  // carries between ticks (warm starts, latched feet). t as in Compute.
  virtual void Start(const RobotState& state, const Plan& plan, double t) = 0;
  // One control tick of the stance phase of `plan` (plan.status == kSolved), from t_jump until
  // take-off is detected. t (s) is the time since the ball's release: the plan's clock, so
  // the plan's t_jump <= t and t is about state.t − release time.
  virtual JointCommand Compute(const RobotState& state, const Plan& plan, double t) = 0;

  // Re-planning (PhaseMachine::Replan). PrepareNext: a plan to switch to later, its times
  // from t_origin (s, RobotState clock); outside the control ticks (may allocate; may throw
  // std::invalid_argument, then the re-plan is not adopted). AdoptNext: the switch to it, at
  // a control tick before that tick's Compute, which then receives the new plan and the new
  // clock (no heap allocation). The defaults suit a controller that reads the plan it is
  // given at every Compute.
  virtual void PrepareNext(const Plan& /*plan*/, double /*t_origin*/) {}
  virtual void AdoptNext() {}
};

}  // namespace bbq
