// The phase machine's re-planning on synthetic states (1 kHz ticks, no simulator) with the real
// planner: a re-plan acts only after its latency, a failed one keeps the plan, a late one is
// refused, one at a time, the torque at a mid-stance switch of the MPC's reference.
#include <gtest/gtest.h>

#include <cmath>

#include "../test_setup.h"
#include "bbq/control/base_state.h"
#include "bbq/control/mpc_jump.h"
#include "bbq/control/phase_machine.h"
#include "bbq/control/plan_feedforward.h"
#include "bbq/plan/planner.h"
#include "states.h"

namespace bbq {
namespace {

using testing::PoseState;

constexpr double kDt = 0.001;           // s, control tick
constexpr double kJumpStart = 0.25;     // s after the release (a wide planning margin)
constexpr double kRelease = 0.6;        // s, crouched at 0.45 s
constexpr double kReplanBudget = 0.01;  // s, the fixed re-plan latency of these tests

ControlParams Params() {
  ControlParams c;
  c.stand.rise_time = 0.2;
  c.stand.hold_time = 0.05;
  c.stand.lower_time = 0.2;
  c.phases.planning_latency = "fixed";  // the episode does not depend on the solve time
  c.phases.planning_latency_fixed = 0.2;
  c.replan.budget = kReplanBudget;
  return c;
}

using testing::Showcase;  // tests/test_setup.h

// `r`'s ball (vacuum) `dt` s later: the request of an estimate then.
JumpRequest Later(JumpRequest r, double dt) {
  const double g = WorldParams{}.gravity;
  r.ball_x += r.ball_vx * dt;
  r.ball_z += r.ball_vz * dt - 0.5 * g * dt * dt;
  r.ball_vz -= g * dt;
  return r;
}

template <class Jump>
struct Rig {
  Rig()
      : planner([] {
          PlannerSetup s = testing::UnlimitedPlannerSetup();
          s.planner.t_jump = kJumpStart;
          return s;
        }()),
        machine(
            params, testing::Aliengo(), WorldParams{}, jump,
            [this](const JumpRequest& r, const PlanStart& s) { return planner.Solve(r, s); },
            [this](const JumpRequest& r, const PlanStart& s, const Plan& previous, double shift) {
              ++replanner_calls;
              return planner.SolveWarm(r, s, previous, shift);
            }) {}
  // The crouch the plans start from.
  PlanStart Crouch() const { return CrouchedStartOf(planner.setup()); }
  RobotState At(double t) const {
    return PoseState(t, params.stand.CrouchHeight(testing::Aliengo()));
  }
  double Run(double t0, double t1) {
    double t = t0;
    for (; t < t1 - 1e-12; t += kDt) machine.Compute(At(t));
    return t;
  }
  // Stand, crouch, release, ready: returns the next tick's time (in ready).
  double ToReady() {
    double t = Run(0.0, kRelease);
    machine.ReleaseBall(kRelease, Showcase(), Crouch());
    EXPECT_TRUE(machine.events().jump_allowed) << machine.events().no_jump_reason;
    t = Run(t, kRelease + machine.events().plan_ready_after + 0.002);
    EXPECT_EQ(machine.phase(), EpisodePhase::kReady);
    return t;
  }

  ControlParams params = Params();
  JumpPlanner planner;
  Jump jump{testing::Aliengo()};
  PhaseMachine machine;
  int replanner_calls = 0;
};

TEST(Replan, BeforeTheJumpItActsOnlyAfterItsLatencyAndKeepsTheJumpStart) {
  Rig<PlanFeedforwardJump> rig;
  PhaseMachine& m = rig.machine;
  double t = rig.ToReady();
  const Plan first = m.plan();
  const double t_j = kRelease + first.t_jump;
  EXPECT_EQ(m.plan_origin(), kRelease);
  EXPECT_TRUE(m.CanReplan());
  // An estimate at t − 3 ms moved the target by 5 cm (a changed request).
  const double t_e = t - 0.003;
  JumpRequest r = Later(Showcase(), t_e - kRelease);
  r.target_x = 1.05;
  r.t_jump = t_j - t_e;
  ASSERT_EQ(m.Replan(t, t_e, r, rig.Crouch()), PhaseMachine::ReplanResult::kRan);
  ASSERT_EQ(m.events().replans.size(), 1u);
  const ReplanRecord& rec = m.events().replans[0];
  ASSERT_EQ(rec.status, PlanStatus::kSolved) << rec.message;
  EXPECT_EQ(rec.outcome, ReplanOutcome::kPending);
  EXPECT_DOUBLE_EQ(rec.ready_time, t + kReplanBudget);
  EXPECT_NEAR(rec.d_t_jump, 0.0, 1e-12);  // the jump start kept
  EXPECT_NE(rec.d_t_takeoff, 0.0);
  // One at a time: the planner is busy until it acts.
  EXPECT_FALSE(m.CanReplan());
  EXPECT_EQ(m.Replan(t, t_e, r, rig.Crouch()), PhaseMachine::ReplanResult::kBusy);
  EXPECT_EQ(rig.replanner_calls, 1);
  // Not before its latency...
  t = rig.Run(t, rec.ready_time - 1e-6);
  EXPECT_EQ(m.plan_origin(), kRelease);
  EXPECT_NEAR(m.plan().predicted_landing[0], 1.0, 1e-3);
  // ...then at the first tick at or after it.
  m.Compute(rig.At(t));
  t += kDt;
  EXPECT_EQ(m.events().replans[0].outcome, ReplanOutcome::kAdopted);
  EXPECT_EQ(m.events().replans_adopted, 1);
  EXPECT_EQ(m.plan_origin(), t_e);
  EXPECT_NEAR(m.plan().predicted_landing[0], 1.05, 1e-3);
  EXPECT_TRUE(m.CanReplan());
  // The jump starts at the same time as planned first.
  rig.Run(t, t_j + 0.5 * kDt);
  EXPECT_EQ(m.phase(), EpisodePhase::kJump);
  EXPECT_NEAR(m.events().jump_time, t_j, kDt);
  EXPECT_GE(m.events().jump_time, t_j - 1e-9);
}

TEST(Replan, AFailedReplanKeepsTheLastGoodPlan) {
  Rig<PlanFeedforwardJump> rig;
  PhaseMachine& m = rig.machine;
  double t = rig.ToReady();
  const Plan first = m.plan();
  JumpRequest r = Later(Showcase(), t - kRelease);
  r.t_jump = kRelease + first.t_jump - t;
  r.target_x = 9.0;  // out of reach: the planner refuses it
  ASSERT_EQ(m.Replan(t, t, r, rig.Crouch()), PhaseMachine::ReplanResult::kRan);
  const ReplanRecord& rec = m.events().replans[0];
  EXPECT_NE(rec.status, PlanStatus::kSolved);
  EXPECT_EQ(rec.outcome, ReplanOutcome::kFailed);
  EXPECT_FALSE(rec.message.empty());
  EXPECT_TRUE(m.CanReplan());  // nothing pending
  t = rig.Run(t, t + 3 * kReplanBudget);
  EXPECT_EQ(m.plan_origin(), kRelease);
  EXPECT_EQ(m.plan().solution, first.solution);
  rig.Run(t, kRelease + first.t_jump + 0.01);
  EXPECT_EQ(m.phase(), EpisodePhase::kJump);
  EXPECT_EQ(m.events().replans_adopted, 0);
}

TEST(Replan, ALateReplanIsRefusedAndOnlyRunsInReadyOrJump) {
  Rig<PlanFeedforwardJump> rig;
  PhaseMachine& m = rig.machine;
  // Before the first plan: nothing to re-plan.
  EXPECT_EQ(m.Replan(0.0, 0.0, Showcase(), rig.Crouch()), PhaseMachine::ReplanResult::kNotNow);
  rig.ToReady();
  const Plan first = m.plan();
  const double t_j = kRelease + first.t_jump;
  // Run until the jump start is closer than the re-plan's latency.
  const double t =
      rig.Run(kRelease + m.events().plan_ready_after + 0.002, t_j - 0.5 * kReplanBudget);
  ASSERT_EQ(m.phase(), EpisodePhase::kReady);
  JumpRequest r = Later(Showcase(), t - kRelease);
  r.t_jump = t_j - t;
  ASSERT_EQ(m.Replan(t, t, r, rig.Crouch()), PhaseMachine::ReplanResult::kRan);
  const ReplanRecord& rec = m.events().replans[0];
  EXPECT_EQ(rec.status, PlanStatus::kSolved) << rec.message;
  EXPECT_EQ(rec.outcome, ReplanOutcome::kLate);
  EXPECT_NE(rec.message.find("late"), std::string::npos);
  EXPECT_TRUE(m.CanReplan());
  rig.Run(t, t_j + 0.002);
  EXPECT_EQ(m.plan().solution, first.solution);
  EXPECT_EQ(m.phase(), EpisodePhase::kJump);
}

// A re-plan: the same models with replan.budget as the floor; a re-plan over the budget acts
// after its modelled work, whatever its CPU time on this machine.
TEST(Replan, ReplanLatencyModels) {
  ControlParams c;
  c.replan.budget = 0.003;
  c.phases.cost_per_fast_solve_ms = 0.05;
  c.phases.cost_per_fast_iteration_ms = 0.1;
  Plan plan;
  plan.cpu_ms = 7.0;
  plan.work = {1, 0, 10, 0};  // 1.05 ms
  EXPECT_DOUBLE_EQ(ReplanLatency(c, plan), 0.003);
  plan.work = {2, 0, 45, 0};  // 4.6 ms
  EXPECT_NEAR(ReplanLatency(c, plan), 0.0046, 1e-12);
  plan.cpu_ms = 70.0;  // a slower or busier machine: the same
  EXPECT_NEAR(ReplanLatency(c, plan), 0.0046, 1e-12);
  c.phases.planning_latency = "measured";
  EXPECT_DOUBLE_EQ(ReplanLatency(c, plan), 0.07);
  c.phases.planning_latency = "fixed";
  EXPECT_DOUBLE_EQ(ReplanLatency(c, plan), 0.003);
}

// Mid-stance: the states follow the plan (the trunk placed so that the measured CoM is the
// plan's), the re-plan starts from the measured state with the same ball; at the switch the
// MPC's torque changes no more than it does from tick to tick.
TEST(Replan, MidStanceSwitchKeepsTheTorqueContinuous) {
  const ControlParams c = Params();
  PlannerSetup setup = testing::UnlimitedPlannerSetup();
  setup.planner.t_jump = kJumpStart;
  JumpPlanner planner{setup};
  PlanStart start = CrouchedStartOf(setup);  // the plans' start (the re-plan's: below)
  MpcJump jump(c.jump_mpc, testing::Aliengo(), WorldParams{});
  PhaseMachine m(
      c, testing::Aliengo(), WorldParams{}, jump,
      [&](const JumpRequest& r, const PlanStart& st) { return planner.Solve(r, st); },
      [&](const JumpRequest& r, const PlanStart& st, const Plan& prev, double shift) {
        return planner.SolveWarm(r, st, prev, shift);
      });
  // In the stance, the state on the current plan at t: the trunk origin at the plan's CoM
  // state (a hand-made state has no centroidal estimate: MeasuredPlanarState is the trunk
  // origin's), legs and contacts as crouched.
  auto at = [&](double t) {
    RobotState s = PoseState(t, c.stand.CrouchHeight(testing::Aliengo()));
    if (m.phase() != EpisodePhase::kJump) return s;
    const Plan& p = m.plan();
    const double tp = std::clamp(t - m.plan_origin(), p.t.front(), p.t.back());
    const double k = (tp - p.t.front()) / (p.t[1] - p.t[0]);
    const int i = std::min(static_cast<int>(k), static_cast<int>(p.t.size()) - 2);
    const double f = k - i;
    const Vector6d x = (1 - f) * p.states[i] + f * p.states[i + 1];
    s.p_WB = Eigen::Vector3d(x[0], 0.0, x[1]);
    s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(x[2], Eigen::Vector3d::UnitY()));
    s.v_WB = Eigen::Vector3d(x[3], 0.0, x[4]);
    s.w_B = Eigen::Vector3d(0.0, x[5], 0.0);
    return s;
  };
  double t = 0.0;
  for (; t < kRelease - 1e-12; t += kDt) m.Compute(at(t));
  m.ReleaseBall(kRelease, Showcase(), start);
  ASSERT_TRUE(m.events().jump_allowed) << m.events().no_jump_reason;
  const Plan first = m.plan();
  const double t_switch = kRelease + first.t_jump + 0.4 * (first.t_takeoff - first.t_jump);
  for (; t < t_switch - 1e-12; t += kDt) m.Compute(at(t));
  ASSERT_EQ(m.phase(), EpisodePhase::kJump);
  // The re-plan: the same ball seen now, from the measured state, the stance left.
  const RobotState now = at(t);
  start.state = MeasuredPlanarState(now);
  start.foot_front_x = first.foot_front.x();
  start.foot_rear_x = first.foot_rear.x();
  JumpRequest r = Later(Showcase(), t - kRelease);
  r.ball_x += 0.005;  // m: the estimate moved a little
  r.t_jump = 0.0;
  r.stance_done = t - m.events().jump_time;
  ASSERT_EQ(m.Replan(t, t, r, start), PhaseMachine::ReplanResult::kRan);
  ASSERT_EQ(m.events().replans[0].status, PlanStatus::kSolved) << m.events().replans[0].message;
  EXPECT_TRUE(m.events().replans[0].in_stance);
  for (; m.phase() == EpisodePhase::kJump && t < 3.0; t += kDt) m.Compute(at(t));
  const ReplanRecord& rec = m.events().replans[0];
  ASSERT_EQ(rec.outcome, ReplanOutcome::kAdopted) << rec.message;
  EXPECT_EQ(m.plan_origin(), rec.t_origin);
  ASSERT_TRUE(std::isfinite(rec.switch_torque_step));
  EXPECT_GT(m.events().max_stance_torque_step, 0.0);
  EXPECT_LE(rec.switch_torque_step, m.events().max_stance_torque_step)
      << "switch " << rec.switch_torque_step << " N·m, largest tick-to-tick "
      << m.events().max_stance_torque_step << " N·m";
  EXPECT_NEAR(m.plan().predicted_landing[0], Showcase().target_x, 1e-3);
}

}  // namespace
}  // namespace bbq
