// The convex jump MPC (control/jump_mpc.h) as the phase machine's JumpController: the thin
// adapter between the two interfaces.
//   Prepare:  reference = JumpReferenceFromPlan(plan, t_release, g)  (times on the RobotState
//             clock: t_release + the plan's times; positions as in the plan's frame).
//   Compute:  JumpMpc::Compute(state, reference, t_release + t), t the plan's clock; its QP
//             solved every jump_mpc.period (and at the first tick of each reference).
#pragma once

#include "bbq/control/jump_controller.h"
#include "bbq/control/jump_mpc.h"
#include "bbq/control/jump_mpc_params.h"
#include "bbq/model/params.h"

namespace bbq {

class MpcJump final : public JumpController {
 public:
  // command_latency: s, ≥ 0 (JumpMpc).
  MpcJump(const JumpMpcParams& params, const RobotParams& robot, const WorldParams& world,
          double command_latency = 0.0);

  void Prepare(const Plan& plan, double t_release) override;
  // The MPC's only carry-over is a QP warm start (speed, not the solution): nothing to reset.
  void Start(const RobotState&, const Plan&, double) override {}
  // Requires Prepare (throws std::logic_error otherwise).
  JointCommand Compute(const RobotState& state, const Plan& plan, double t) override;
  // Re-planning: the next reference built now (JumpReferenceFromPlan on t_origin's clock),
  // swapped in by AdoptNext (the buffers trade places: no allocation). The QP's warm start
  // and the latency history carry over: the MPC continues from the measured state towards
  // the new reference.
  void PrepareNext(const Plan& plan, double t_origin) override;
  void AdoptNext() override;

  const JumpMpc& mpc() const { return mpc_; }
  const JumpReference& reference() const { return reference_; }

 private:
  JumpMpc mpc_;
  double period_;  // s, JumpMpcParams::period
  double gravity_;
  JumpReference reference_, next_reference_;
  double t_release_ = 0.0, next_t_release_ = 0.0;
  bool prepared_ = false, next_prepared_ = false;
};

}  // namespace bbq
