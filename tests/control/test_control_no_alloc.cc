// The controllers' Compute does not touch the heap: a whole episode through the phase machine
// (stand, crouch, plan, ready, jump, flight, land, squat, rest), with the open-loop jump and
// with the MPC adapter. ReleaseBall (the planner) is not counted.
//
// The allocations are counted by tests/alloc_counter.h (malloc & co. replaced; under
// AddressSanitizer only operator new / new[]).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>
#include <string>

#include "bbq/control/base_state.h"
#include "bbq/control/mpc_jump.h"
#include "bbq/control/phase_machine.h"
#include "bbq/control/plan_feedforward.h"
#include "bbq/plan/planner.h"
#include "../test_setup.h"
#include "states.h"

#include "../alloc_counter.h"  // the counter (defined once per test executable)

namespace {
using alloc_counter::g_allocations;
using alloc_counter::g_counting;
using alloc_counter::g_sink;
}  // namespace

namespace bbq {
namespace {

TEST(ControlNoAlloc, CounterSeesAllocations) {
  g_allocations = 0;
  g_counting = true;
  Eigen::VectorXd v(100);  // Eigen: malloc (not seen under AddressSanitizer)
  g_sink = new int(7);     // operator new
  g_counting = false;
  delete g_sink;
#if defined(__SANITIZE_ADDRESS__)
  EXPECT_GE(g_allocations.load(), 1);
#else
  EXPECT_GE(g_allocations.load(), 2);
#endif
  EXPECT_EQ(v.size(), 100);
}

// The centroidal estimate (control/robot_state.h FillCentroidal, model/centroidal.h), once per
// tick before Compute, allocates nothing either.
TEST(ControlNoAlloc, CentroidalEstimate) {
  const CentroidalModel model(testing::Aliengo().bodies);
  RobotState s = testing::PoseState(0.0, 0.4);
  double sum = 0.0;
  g_allocations = 0;
  g_counting = true;
  for (int k = 0; k < 1000; ++k) {
    s.dq.setConstant(0.1 * k);
    FillCentroidal(model, &s);
    sum += s.L_W.norm();
  }
  g_counting = false;
  EXPECT_EQ(g_allocations.load(), 0);
  EXPECT_TRUE(s.has_centroidal);
  EXPECT_GT(sum, 0.0);
}

// Runs an episode of synthetic states; returns the allocations counted in Compute, the number
// of distinct phases reached and the sum of the torque norms (the controllers did act).
// With `replan`, a re-plan in ready and one mid-stance (Replan outside Compute; their switch
// inside it, counted); *adopted receives how many were adopted.
long Episode(JumpController& jump, int* phases_seen, double* torque_sum, std::string* why,
             bool replan = false, int* adopted = nullptr) {
  ControlParams c;
  c.stand.rise_time = 0.2;
  c.stand.hold_time = 0.05;
  c.stand.lower_time = 0.2;
  // The solve time is not what this test is about: a fixed planning latency, below the late
  // jump start (0.6 s after the release, the ball released high enough for it), and no CPU
  // budget, so a Debug + sanitizer solve is neither cut short nor "late".
  c.phases.planning_latency = "fixed";
  c.phases.planning_latency_fixed = 0.55;  // s
  PlannerSetup setup = testing::UnlimitedPlannerSetup();
  setup.planner.t_jump = 0.6;
  JumpPlanner planner{setup};
  PlanStart start = CrouchedStartOf(setup);  // the plans' start (a mid-stance one: below)
  c.replan.budget = 0.005;  // s, the fixed re-plan latency
  PhaseMachine m(
      c, testing::Aliengo(), WorldParams{}, jump,
      [&](const JumpRequest& r, const PlanStart& st) { return planner.Solve(r, st); },
      [&](const JumpRequest& r, const PlanStart& st, const Plan& previous, double shift) {
        return planner.SolveWarm(r, st, previous, shift);
      });
  const double t_release = 0.6;
  JumpRequest request;  // the showcase's target, the ball released from higher up
  request.ball_z = 6.0;
  request.target_x = 1.0;
  long allocations = 0;
  *torque_sum = 0.0;
  unsigned seen = 0;
  RobotState s = testing::PoseState(0.0, c.stand.CrouchHeight(testing::Aliengo()));
  for (int k = 0; k < 3200; ++k) {
    const double t = 1e-3 * k;
    if (k == 600) m.ReleaseBall(t_release, request, start);
    s.t = t;
    if (replan && (k == 1170 || k == 1300) && m.CanReplan()) {
      // The same ball seen at t (request's clock from t), the jump start kept / mid-stance.
      const double dt = t - t_release, g = WorldParams{}.gravity;
      JumpRequest r = request;
      r.ball_z -= 0.5 * g * dt * dt;
      r.ball_vz = -g * dt;
      r.target_x = 1.02;
      if (m.phase() == EpisodePhase::kJump) {
        r.t_jump = 0.0;
        r.stance_done = t - m.events().jump_time;
        start.state = MeasuredPlanarState(s);
        start.foot_front_x = m.plan().foot_front.x();
        start.foot_rear_x = m.plan().foot_rear.x();
      } else {
        r.t_jump = t_release + m.plan().t_jump - t;
      }
      m.Replan(t, t, r, start);
    }
    const double t_rel = t - t_release;
    const bool airborne =
        m.events().jumped && t_rel > m.plan().t_takeoff - 0.005 && t_rel < m.plan().t_hit + 0.2;
    s.contact.fill(!airborne);
    s.dq.setConstant(0.1 * std::sin(t));
    g_allocations = 0;
    g_counting = true;
    const JointCommand cmd = m.Compute(s);
    g_counting = false;
    allocations += g_allocations.load();
    seen |= 1u << static_cast<int>(m.phase());
    *torque_sum += cmd.tau.norm();
  }
  *phases_seen = __builtin_popcount(seen);
  *why = m.events().no_jump_reason;
  if (adopted) *adopted = m.events().replans_adopted;
  return allocations;
}

TEST(ControlNoAlloc, WholeEpisodeWithTheOpenLoopJump) {
  PlanFeedforwardJump jump{testing::Aliengo()};
  int phases = 0;
  double torque = 0.0;
  std::string why;
  EXPECT_EQ(Episode(jump, &phases, &torque, &why), 0);
  EXPECT_GT(torque, 0.0);
  EXPECT_EQ(phases, 9) << why;  // every phase but "hold" ran
}

TEST(ControlNoAlloc, WholeEpisodeWithTheMpc) {
  MpcJump jump(JumpMpcParams{}, testing::Aliengo(), WorldParams{});
  int phases = 0;
  double torque = 0.0;
  std::string why;
  EXPECT_EQ(Episode(jump, &phases, &torque, &why), 0);
  EXPECT_GT(torque, 0.0);
  EXPECT_EQ(phases, 9) << why;
}

TEST(ControlNoAlloc, WholeEpisodeWithTheMpcAndReplans) {
  MpcJump jump(JumpMpcParams{}, testing::Aliengo(), WorldParams{});
  int phases = 0, adopted = 0;
  double torque = 0.0;
  std::string why;
  EXPECT_EQ(Episode(jump, &phases, &torque, &why, true, &adopted), 0);
  EXPECT_GE(adopted, 1);  // the switch ran inside Compute
  EXPECT_EQ(phases, 9) << why;
}

}  // namespace
}  // namespace bbq
