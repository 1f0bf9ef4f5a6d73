// The phase machine on synthetic RobotState sequences (1 kHz ticks, no simulator) with real
// plans from JumpPlanner: the whole episode, take-off by time, contact chatter at take-off,
// infeasible, failed and late plans, a release before the crouch, and the MPC adapter.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "bbq/control/base_state.h"
#include "bbq/control/mpc_jump.h"
#include "bbq/control/phase_machine.h"
#include "bbq/control/plan_feedforward.h"
#include "bbq/plan/planner.h"
#include "../test_setup.h"
#include "states.h"

namespace bbq {
namespace {

using testing::PoseState;

constexpr double kDt = 0.001;  // s, control tick

// The planner's jump start for these tests (s after release): later than the default 0.08 s
// so that the planning budget below leaves a wide margin for the measured solve time even on a
// loaded machine or under a sanitizer (a plan measured later than t_jump would be "late").
constexpr double kTestJumpStart = 0.25;

PlannerSetup TestPlanner() {
  PlannerSetup s = testing::UnlimitedPlannerSetup();
  s.planner.t_jump = kTestJumpStart;
  return s;
}

ControlParams FastParams() {
  ControlParams c;
  c.stand.rise_time = 0.2;
  c.stand.hold_time = 0.05;
  c.stand.lower_time = 0.2;  // crouched at 0.45 s
  // A fixed planning latency: the episode is the same however long the solve takes (a Debug +
  // sanitizer build, a loaded machine). Below the planner's t_jump, so "ready" exists.
  c.phases.planning_latency = "fixed";
  c.phases.planning_latency_fixed = 0.2;
  return c;
}

using testing::Showcase;  // tests/test_setup.h

// Owns the real planner, the jump controller and the machine.
struct Rig {
  explicit Rig(const ControlParams& c = FastParams())
      : params(c),
        planner(TestPlanner()),
        jump(testing::Aliengo()),
        machine(params, testing::Aliengo(), WorldParams{}, jump,
                [this](const JumpRequest& r, const PlanStart& s) { return planner.Solve(r, s); }) {}
  // The crouch the plans start from.
  PlanStart Crouch() const { return CrouchedStartOf(planner.setup()); }

  // The state at tick time t: crouched, at rest, all feet down unless `contact` says otherwise.
  RobotState At(double t, std::array<bool, kNumLegs> contact = {true, true, true, true}) const {
    RobotState s = PoseState(t, params.stand.CrouchHeight(testing::Aliengo()));
    s.contact = contact;
    return s;
  }
  // Runs ticks from t0 while t < t1; returns the time of the next tick.
  double Run(double t0, double t1, std::array<bool, kNumLegs> contact = {true, true, true, true}) {
    double t = t0;
    for (; t < t1 - 1e-12; t += kDt) machine.Compute(At(t, contact));
    return t;
  }

  ControlParams params;
  JumpPlanner planner;
  PlanFeedforwardJump jump;
  PhaseMachine machine;
};

std::vector<EpisodePhase> Sequence(const EpisodeEvents& e) {
  std::vector<EpisodePhase> seq;
  for (int i = 0; i < e.num_transitions; ++i) seq.push_back(e.transitions[i].to);
  return seq;
}

double TransitionTime(const EpisodeEvents& e, EpisodePhase to) {
  for (int i = 0; i < e.num_transitions; ++i)
    if (e.transitions[i].to == to) return e.transitions[i].t;
  return std::nan("");
}

constexpr std::array<bool, kNumLegs> kAllDown = {true, true, true, true};
constexpr std::array<bool, kNumLegs> kAllUp = {false, false, false, false};

TEST(PhaseMachine, WholeEpisodeStandCrouchPlanReadyJumpFlightLandRest) {
  Rig rig;
  PhaseMachine& m = rig.machine;
  const ControlParams& c = rig.params;
  const double t_crouch = c.stand.rise_time + c.stand.hold_time + c.stand.lower_time;
  const double t_release = 0.6;

  double t = 0.0;
  m.Compute(rig.At(t));
  EXPECT_EQ(m.phase(), EpisodePhase::kStand);
  EXPECT_EQ(m.Phase(), "stand");
  t = rig.Run(t + kDt, t_crouch + 0.05);
  EXPECT_EQ(m.phase(), EpisodePhase::kCrouch);
  EXPECT_NEAR(TransitionTime(m.events(), EpisodePhase::kCrouch), t_crouch - c.stand.lower_time,
              kDt + 1e-9);
  EXPECT_FALSE(m.events().released);
  t = rig.Run(t, t_release);

  m.ReleaseBall(t_release, Showcase(), rig.Crouch());
  const EpisodeEvents& e = m.events();
  const Plan& plan = m.plan();
  ASSERT_EQ(plan.status, PlanStatus::kSolved) << plan.message;
  ASSERT_TRUE(e.jump_allowed) << e.no_jump_reason;
  EXPECT_TRUE(e.crouched_at_release);
  EXPECT_EQ(e.plan_status, PlanStatus::kSolved);
  EXPECT_EQ(e.plan_cpu_ms, plan.cpu_ms);
  EXPECT_EQ(e.plan_solve_ms, plan.solve_ms);
  EXPECT_DOUBLE_EQ(e.plan_ready_after, c.phases.planning_latency_fixed);

  // Planning: crouch held until the plan is ready, then ready until t_j.
  const double t_ready = t_release + e.plan_ready_after;
  const double t_jump = t_release + plan.t_jump;
  for (; t < t_jump - 1e-12; t += kDt) {
    const JointCommand cmd = m.Compute(rig.At(t));
    EXPECT_EQ(m.phase(), t < t_ready - 1e-12 ? EpisodePhase::kPlan : EpisodePhase::kReady)
        << "t = " << t;
    EXPECT_EQ(cmd.grf_W[0].z(), testing::Aliengo().mass * WorldParams{}.gravity / 4);  // stand law
  }
  // The jump starts at the first tick at or after t_j and delegates to the jump controller.
  PlanFeedforwardJump reference_jump{testing::Aliengo()};
  const RobotState s_jump = rig.At(t);
  const JointCommand cmd_jump = m.Compute(s_jump);
  EXPECT_EQ(m.phase(), EpisodePhase::kJump);
  EXPECT_TRUE(e.jumped);
  EXPECT_EQ(e.jump_time, t);
  EXPECT_GE(e.jump_time - t_release, plan.t_jump - 1e-12);
  EXPECT_LT(e.jump_time - t_release, plan.t_jump + kDt);
  EXPECT_EQ(cmd_jump.tau, reference_jump.Compute(s_jump, plan, t - t_release).tau);
  t += kDt;

  // Stance until the feet leave 10 ms before the planned take-off.
  const double t_liftoff = t_release + plan.t_takeoff - 0.01;
  t = rig.Run(t, t_liftoff);
  EXPECT_EQ(m.phase(), EpisodePhase::kJump);
  RobotState s_off = rig.At(t, kAllUp);
  s_off.p_WB = Eigen::Vector3d(0.05, 0.01, 0.42);
  s_off.v_WB = Eigen::Vector3d(0.8, 0.0, 1.6);
  s_off.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(-0.05, Eigen::Vector3d::UnitY()));
  s_off.w_B = Eigen::Vector3d(0.0, 0.4, 0.0);
  m.Compute(s_off);
  EXPECT_EQ(m.phase(), EpisodePhase::kFlight);
  EXPECT_TRUE(e.took_off);
  EXPECT_EQ(e.takeoff_time, t);
  EXPECT_EQ(e.takeoff_trigger, TakeoffTrigger::kFeetOff);
  EXPECT_TRUE(e.airborne);
  EXPECT_EQ(m.flight().frozen_joints(), s_off.q);
  EXPECT_DOUBLE_EQ(m.flight().t_impedance(), t_release + plan.t_hit + c.flight.impedance_delay);
  // The achieved take-off state is the one at the plan's take-off time, for the comparison.
  EXPECT_FALSE(e.takeoff_state_recorded);
  for (t += kDt; t < t_release + plan.t_takeoff - 1e-12; t += kDt) m.Compute(rig.At(t, kAllUp));
  const RobotState s_to = rig.At(t, kAllUp);
  m.Compute(s_to);
  EXPECT_TRUE(e.takeoff_state_recorded);
  EXPECT_EQ(e.takeoff_state, PlanarState(s_to, Eigen::Vector3d::Zero()));
  t += kDt;

  // Flight: freeze, then impedance after the hit.
  const double t_touchdown = t_release + plan.t_hit + 0.25;
  for (; t < t_touchdown - 1e-12; t += kDt) {
    m.Compute(rig.At(t, kAllUp));
    ASSERT_EQ(m.phase(), EpisodePhase::kFlight) << "t = " << t;
    EXPECT_EQ(m.flight().Phase(), t < m.flight().t_impedance() ? "freeze" : "impedance");
  }
  // Touchdown on the front feet.
  const RobotState s_td = rig.At(t, {true, true, false, false});
  m.Compute(s_td);
  EXPECT_EQ(m.phase(), EpisodePhase::kLand);
  EXPECT_TRUE(e.landed);
  EXPECT_EQ(e.touchdown_time, t);
  EXPECT_EQ(e.touchdown_contact, s_td.contact);
  EXPECT_EQ(m.land().touchdown_joints(), s_td.q);
  t += kDt;

  const double t_rest = e.touchdown_time + c.land.damp_time + c.land.squat_time;
  t = rig.Run(t, t_rest + 0.2);
  EXPECT_EQ(m.phase(), EpisodePhase::kRest);
  EXPECT_TRUE(e.rested);
  EXPECT_NEAR(e.rest_time, t_rest, kDt + 1e-9);
  EXPECT_NEAR(TransitionTime(e, EpisodePhase::kSquat), e.touchdown_time + c.land.damp_time,
              kDt + 1e-9);

  // Transitions from the initial "stand".
  const std::vector<EpisodePhase> expected = {
      EpisodePhase::kCrouch, EpisodePhase::kPlan, EpisodePhase::kReady, EpisodePhase::kJump,
      EpisodePhase::kFlight, EpisodePhase::kLand, EpisodePhase::kSquat, EpisodePhase::kRest};
  EXPECT_EQ(Sequence(e), expected);
  EXPECT_TRUE(e.no_jump_reason.empty());
}

TEST(PhaseMachine, TakeoffByTimeAndContactChatterIsNotALanding) {
  Rig rig;
  PhaseMachine& m = rig.machine;
  const ControlParams& c = rig.params;
  double t = rig.Run(0.0, 0.6);
  m.ReleaseBall(0.6, Showcase(), rig.Crouch());
  ASSERT_TRUE(m.events().jump_allowed) << m.events().no_jump_reason;
  const Plan& plan = m.plan();
  const EpisodeEvents& e = m.events();

  // Feet down through the planned take-off: the take-off is declared by time.
  t = rig.Run(t, 0.6 + plan.t_takeoff, kAllDown);
  EXPECT_EQ(m.phase(), EpisodePhase::kJump);
  m.Compute(rig.At(t, kAllDown));
  EXPECT_EQ(m.phase(), EpisodePhase::kFlight);
  EXPECT_EQ(e.takeoff_trigger, TakeoffTrigger::kTime);
  EXPECT_GE(e.takeoff_time - 0.6, plan.t_takeoff - 1e-12);
  EXPECT_FALSE(e.airborne);
  t += kDt;
  // Still touching for 5 ms: not a landing (never airborne, before t_hit).
  t = rig.Run(t, t + 0.005, kAllDown);
  EXPECT_EQ(m.phase(), EpisodePhase::kFlight);
  // Airborne, then a contact flicker within min_flight_time: ignored.
  const double t_air = t;
  t = rig.Run(t, t + 0.01, kAllUp);
  EXPECT_TRUE(e.airborne);
  EXPECT_EQ(e.airborne_time, t_air);
  t = rig.Run(t, t_air + 0.5 * c.phases.min_flight_time, {false, false, true, false});
  EXPECT_EQ(m.phase(), EpisodePhase::kFlight);
  t = rig.Run(t, t_air + c.phases.min_flight_time + 0.5 * kDt, kAllUp);
  // A contact after min_flight_time is the landing.
  m.Compute(rig.At(t, {false, false, true, false}));
  EXPECT_EQ(m.phase(), EpisodePhase::kLand);
  EXPECT_EQ(e.touchdown_time, t);
}

TEST(PhaseMachine, FeetOffEarlyInThePushIsNotATakeoff) {
  Rig rig;
  PhaseMachine& m = rig.machine;
  double t = rig.Run(0.0, 0.6);
  m.ReleaseBall(0.6, Showcase(), rig.Crouch());
  const Plan& plan = m.plan();
  ASSERT_TRUE(m.events().jump_allowed) << m.events().no_jump_reason;
  t = rig.Run(t, 0.6 + plan.t_jump + 0.01);
  ASSERT_EQ(m.phase(), EpisodePhase::kJump);
  // All flags drop for a tick well before t_takeoff − window: the stance goes on.
  ASSERT_LT(t - 0.6, plan.t_takeoff - rig.params.phases.takeoff_window);
  m.Compute(rig.At(t, kAllUp));
  EXPECT_EQ(m.phase(), EpisodePhase::kJump);
  EXPECT_FALSE(m.events().took_off);
}

TEST(PhaseMachine, InfeasiblePlanKeepsTheCrouchAndSaysWhy) {
  Rig rig;
  PhaseMachine& m = rig.machine;
  double t = rig.Run(0.0, 0.6);
  JumpRequest r = Showcase();
  r.target_x = 10.0;  // beyond any landing a hit can give (plan/prechecks.h); a ball released
                      // under the trunk is an invalid request (ValidateRequest), not infeasible
  m.ReleaseBall(0.6, r, rig.Crouch());
  const EpisodeEvents& e = m.events();
  EXPECT_EQ(e.plan_status, PlanStatus::kInfeasible);
  EXPECT_FALSE(e.jump_allowed);
  EXPECT_NE(e.no_jump_reason.find("infeasible"), std::string::npos) << e.no_jump_reason;
  EXPECT_NE(e.no_jump_reason.find(m.plan().message), std::string::npos);
  // The robot cannot know before the plan is out: "plan" until then, then "hold" for good.
  StandController stand(rig.params.stand, testing::Aliengo(), WorldParams{});
  stand.Begin(rig.At(0.0));
  for (; t < 2.0; t += kDt) {
    const RobotState s = rig.At(t);
    const JointCommand cmd = m.Compute(s);
    ASSERT_EQ(m.phase(),
              t - 0.6 < e.plan_ready_after - 1e-12 ? EpisodePhase::kPlan : EpisodePhase::kHold)
        << "t = " << t;
    ASSERT_EQ(cmd.tau, stand.Compute(s).tau) << "the crouch is held, t = " << t;
  }
  EXPECT_FALSE(e.jumped);
  EXPECT_EQ(m.Phase(), "hold");
}

TEST(PhaseMachine, FailedPlanKeepsTheCrouch) {
  Rig rig;
  PhaseMachine& m = rig.machine;
  double t = rig.Run(0.0, 0.6);
  JumpRequest r = Showcase();
  r.target_x = std::nan("");
  m.ReleaseBall(0.6, r, rig.Crouch());
  EXPECT_EQ(m.events().plan_status, PlanStatus::kFailed);
  EXPECT_NE(m.events().no_jump_reason.find("failed"), std::string::npos);
  rig.Run(t, 1.5);
  EXPECT_EQ(m.phase(), EpisodePhase::kHold);
  EXPECT_FALSE(m.events().jumped);
}

TEST(PhaseMachine, LatePlanDoesNotJump) {
  ControlParams c = FastParams();
  c.phases.planning_latency_fixed = kTestJumpStart + 0.02;  // ready 20 ms after t_j
  Rig rig(c);
  PhaseMachine& m = rig.machine;
  double t = rig.Run(0.0, 0.6);
  m.ReleaseBall(0.6, Showcase(), rig.Crouch());
  const EpisodeEvents& e = m.events();
  ASSERT_EQ(e.plan_status, PlanStatus::kSolved) << e.plan_message;
  EXPECT_GT(e.plan_ready_after, m.plan().t_jump);
  EXPECT_FALSE(e.jump_allowed);
  EXPECT_NE(e.no_jump_reason.find("late"), std::string::npos) << e.no_jump_reason;
  // Past t_j the robot is still planning (crouched), then holds.
  t = rig.Run(t, 0.6 + m.plan().t_jump + 0.005);
  EXPECT_EQ(m.phase(), EpisodePhase::kPlan);
  rig.Run(t, 1.5);
  EXPECT_EQ(m.phase(), EpisodePhase::kHold);
  EXPECT_FALSE(e.jumped);
}

TEST(PhaseMachine, BallReleasedBeforeTheCrouchDoesNotJump) {
  Rig rig;
  PhaseMachine& m = rig.machine;
  double t = rig.Run(0.0, 0.3);  // still lowering (crouch at 0.45 s)
  m.ReleaseBall(0.3, Showcase(), rig.Crouch());
  EXPECT_FALSE(m.events().crouched_at_release);
  EXPECT_FALSE(m.events().jump_allowed);
  EXPECT_NE(m.events().no_jump_reason.find("not crouched"), std::string::npos);
  rig.Run(t, 1.0);
  EXPECT_EQ(m.phase(), EpisodePhase::kHold);
  EXPECT_THROW(m.ReleaseBall(0.9, Showcase(), rig.Crouch()), std::logic_error);
}

TEST(PhaseMachine, PlanningLatencyModels) {
  PhaseParams p;
  ASSERT_EQ(p.planning_latency, "modelled");  // the default
  p.planning_budget = 0.08;
  p.planning_latency_fixed = 0.03;
  p.cost_per_fast_solve_ms = 0.5;
  p.cost_per_ipopt_solve_ms = 1.5;
  p.cost_per_fast_iteration_ms = 0.1;
  p.cost_per_ipopt_iteration_ms = 2.0;
  Plan plan;
  plan.solve_ms = 500.0;  // the wall clock never counts
  plan.cpu_ms = 300.0;    // nor, modelled, the CPU time
  plan.work = {3, 1, 40, 10};  // 2 fast runs, 1 IPOPT run
  EXPECT_DOUBLE_EQ(ModelledPlanningMs(p, plan.work), 2 * 0.5 + 1.5 + 40 * 0.1 + 10 * 2.0);
  EXPECT_DOUBLE_EQ(PlanningLatency(p, plan), 0.08);  // floored at the budget
  plan.work.ipopt_iterations = 100;                  // 206.5 ms of work
  EXPECT_NEAR(PlanningLatency(p, plan), 0.2065, 1e-12);
  p.planning_latency = "measured";
  plan.cpu_ms = 2.0;
  EXPECT_DOUBLE_EQ(PlanningLatency(p, plan), 0.08);  // floored at the budget
  plan.cpu_ms = 120.0;
  EXPECT_DOUBLE_EQ(PlanningLatency(p, plan), 0.12);  // a slow solve acts after it ends
  p.planning_latency = "fixed";
  EXPECT_DOUBLE_EQ(PlanningLatency(p, plan), 0.03);
}

TEST(PhaseMachine, RejectsAnUnknownPlanningLatencyModel) {
  ControlParams c = FastParams();
  c.phases.planning_latency = "sundial";
  PlanFeedforwardJump jump{testing::Aliengo()};
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  EXPECT_THROW(
      PhaseMachine(c, testing::Aliengo(), WorldParams{}, jump,
                   [&](const JumpRequest& r, const PlanStart& s) { return planner.Solve(r, s); }),
      std::invalid_argument);
}

TEST(PhaseMachine, MpcAdapterTracksThePlanOnTheReleaseClock) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  const Plan plan = planner.Solve(Showcase());
  ASSERT_EQ(plan.status, PlanStatus::kSolved) << plan.message;
  const double t_release = 0.6;
  const JumpMpcParams mp;
  MpcJump adapter(mp, testing::Aliengo(), WorldParams{});
  EXPECT_THROW(adapter.Compute(PoseState(0.7, 0.25), plan, 0.1), std::logic_error);
  adapter.Prepare(plan, t_release);
  JumpMpc direct(mp, testing::Aliengo(), WorldParams{});
  const JumpReference ref = JumpReferenceFromPlan(plan, t_release, WorldParams{}.gravity);
  const double t = plan.t_jump + 0.3 * (plan.t_takeoff - plan.t_jump);
  RobotState s = PoseState(t_release + t, 0.25);
  s.p_WB.z() = plan.states[0][1];  // where the plan starts
  const JointCommand a = adapter.Compute(s, plan, t);
  const JointCommand b = direct.Compute(s, ref, t_release + t);
  EXPECT_EQ(a.tau, b.tau);
  EXPECT_GT(a.tau.norm(), 1.0);  // it pushes
  EXPECT_EQ(adapter.reference().t.front(), t_release + plan.t.front());
}

}  // namespace
}  // namespace bbq
