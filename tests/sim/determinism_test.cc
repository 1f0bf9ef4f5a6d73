// An episode's outcome does not depend on how busy the machine is (issue #9 §9): the same seed
// and configuration give the same log.csv byte for byte, on a quiet machine and beside CPU
// hogs, with a fixed planning latency and with the production model (the planner's work at
// modelled costs, floored at the planning budget), in every build.
//
// And the simulation cannot run away (§4): a diverging state or a non-finite torque ends the
// episode at once with an error; the loop is bounded by a tick count.
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "bbq/control/stand.h"
#include "bbq/io/errors.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/episode.h"
#include "bbq/system/setups.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

// Busy threads for as long as the object lives (at least one per core of this 2-core kind).
class CpuHogs {
 public:
  explicit CpuHogs(int n) {
    for (int i = 0; i < n; ++i)
      threads_.emplace_back([this] {
        volatile double x = 1.0;
        while (!stop_.load(std::memory_order_relaxed)) x = x * 1.0000001 + 1e-9;
      });
  }
  ~CpuHogs() {
    stop_ = true;
    for (auto& t : threads_) t.join();
  }

 private:
  std::atomic<bool> stop_{false};
  std::vector<std::thread> threads_;
};

struct EpisodeRun {
  std::string log;
  nlohmann::json summary;
};

EpisodeRun ShowcaseEpisode(const Config& config) {
  Simulation sim(SimSetupOf(config));
  EpisodeSpec spec;
  spec.ball_xz = {0.0, 1.56};
  spec.target_xz = {1.0, 0.0};
  std::ostringstream log;
  EpisodeRun r;
  r.summary = RunClosedLoopEpisode(config, sim, spec, &log, {});
  r.log = log.str();
  return r;
}

// The two runs of `config`'s showcase episode, on a quiet machine and beside CPU hogs.
void ExpectSameEpisodeUnderLoad(const Config& config, EpisodeRun* quiet_out) {
  const EpisodeRun quiet = ShowcaseEpisode(config);
  EpisodeRun loaded;
  {
    CpuHogs hogs(2 * std::max(1u, std::thread::hardware_concurrency()));
    loaded = ShowcaseEpisode(config);
  }
  ASSERT_EQ(quiet.summary["plan_status"], "solved") << quiet.summary["plan_message"];
  ASSERT_GT(quiet.log.size(), 1000u);
  EXPECT_TRUE(quiet.log == loaded.log) << "the log differs under load (sizes " << quiet.log.size()
                                       << " and " << loaded.log.size() << ")";
  EXPECT_EQ(quiet.summary["plan_ready_after"], loaded.summary["plan_ready_after"]);
  EXPECT_EQ(quiet.summary["landing"], loaded.summary["landing"]);
  EXPECT_EQ(quiet.summary["jumped"], loaded.summary["jumped"]);
  *quiet_out = quiet;
}

// A fixed planning latency: the same log in every build, however long the solve takes.
TEST(Determinism, FixedPlanningLatencySameLogOnAQuietAndOnALoadedMachine) {
  Config config = testing::EpisodeTestConfig();
  config.sim.latency_ms = 8.0;
  EpisodeRun quiet;
  ExpectSameEpisodeUnderLoad(config, &quiet);
  EXPECT_TRUE(quiet.summary["jumped"].get<bool>()) << quiet.summary["no_jump_reason"];
  // A different seed is a different episode (the comparison above can tell logs apart).
  config.sim.seed += 1;
  const EpisodeRun other = ShowcaseEpisode(config);
  EXPECT_FALSE(other.log == quiet.log);
}

// The production model (the plan acts after its modelled computing time, floored at the
// planning budget): the same log however busy the machine, and in every build, sanitised or
// not, since the model charges the planner's work, not its CPU time.
TEST(Determinism, ModelledPlanningLatencySameLogOnAQuietAndOnALoadedMachine) {
  Config config = LoadConfigOrDefault("");
  ASSERT_EQ(config.control.phases.planning_latency, "modelled");
  config.sim.latency_ms = 8.0;
  EpisodeRun quiet;
  ExpectSameEpisodeUnderLoad(config, &quiet);
  EXPECT_DOUBLE_EQ(quiet.summary["plan_ready_after"].get<double>(),
                   config.control.phases.planning_budget);
  EXPECT_GT(quiet.summary["plan_modelled_ms"].get<double>(), 0.0);
  EXPECT_TRUE(quiet.summary["jumped"].get<bool>()) << quiet.summary["no_jump_reason"];
}

// Where the modelled cost exceeds the floor, the plan acts after it: later by exactly the
// modelled time, the same in every run and every build.
TEST(Determinism, AModelledPlanOverItsFloorActsAfterItsModelledTime) {
  Config config = LoadConfigOrDefault("");
  config.sim.latency_ms = 8.0;
  config.control.phases.planning_budget = 0.0;  // no floor: the modelled time itself
  config.control.phases.cost_per_fast_solve_ms = 1.0;  // every run and iteration 1 ms
  config.control.phases.cost_per_ipopt_solve_ms = 1.0;
  config.control.phases.cost_per_fast_iteration_ms = 1.0;
  config.control.phases.cost_per_ipopt_iteration_ms = 1.0;
  const EpisodeRun a = ShowcaseEpisode(config), b = ShowcaseEpisode(config);
  ASSERT_EQ(a.summary["plan_status"], "solved") << a.summary["plan_message"];
  const nlohmann::json& work = a.summary["plan"]["work"];
  const int units = work["solves"].get<int>() + work["fast_iterations"].get<int>() +
                    work["ipopt_iterations"].get<int>();
  ASSERT_GT(units, 10);
  EXPECT_DOUBLE_EQ(a.summary["plan_ready_after"].get<double>(), 1e-3 * units);
  EXPECT_TRUE(a.log == b.log);
}

TEST(Runaway, DivergingBallEndsTheEpisodeAtOnceWithAnError) {
  Config c = LoadConfigOrDefault("");
  c.sim.duration = 4.0;
  c.sim.release_time = 0.01;
  Simulation sim(SimSetupOf(c));
  StandController stand(c.control.stand, c.robot, c.world);
  ControllerRef<StandController> ctl(stand);
  EpisodeSpec spec;
  spec.ball_xz = {0.0, 20.0};      // high enough not to land first (it falls for 2 s)
  spec.ball_v_xz = {9000.0, 0.0};  // passes kMaxStateMagnitude within ~1.1 s
  std::ostringstream log;
  const nlohmann::json j = RunEpisode(c, sim, ctl, spec, &log);
  ASSERT_TRUE(j["error"].is_string()) << j.dump();
  EXPECT_NE(j["error"].get<std::string>().find("diverged"), std::string::npos) << j["error"];
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_LT(j["sim_time"].get<double>(), 1.2);
  EXPECT_FALSE(sim.Fault().empty());
  EXPECT_THROW(sim.Tick(ctl), std::logic_error);  // stopped for good until Reset
}

TEST(Runaway, NonFiniteTorqueIsNeverSentAndEndsTheEpisode) {
  Config c = LoadConfigOrDefault("");
  c.sim.duration = 2.0;
  Simulation sim(SimSetupOf(c));
  StandController stand(c.control.stand, c.robot, c.world);
  int ticks = 0;
  auto f = [&](const RobotState& s) {
    JointCommand cmd = stand.Compute(s);
    if (++ticks == 300) cmd.tau[4] = std::numeric_limits<double>::quiet_NaN();
    return cmd;
  };
  FunctionController<decltype(f)> ctl(f, "nan");
  EpisodeSpec spec;
  std::ostringstream log;
  const nlohmann::json j = RunEpisode(c, sim, ctl, spec, &log);
  ASSERT_TRUE(j["error"].is_string());
  EXPECT_NE(j["error"].get<std::string>().find("non-finite torque"), std::string::npos)
      << j["error"];
  EXPECT_NE(j["error"].get<std::string>().find("FL_thigh"), std::string::npos) << j["error"];
  EXPECT_EQ(ticks, 300);
  EXPECT_NEAR(j["sim_time"].get<double>(), 299 * c.sim.control_dt, 1e-9);
  EXPECT_FALSE(j["success"].get<bool>());
}

TEST(Runaway, ReleaseStateBeyondAnyBoundIsRefused) {
  Config c = LoadConfigOrDefault("");
  Simulation sim(SimSetupOf(c));
  BallRelease release;
  release.p_W = {1e200, 0.0, 1.56};
  EXPECT_THROW(sim.Reset(release), std::invalid_argument);
  release.p_W = {0.0, 0.0, std::nan("")};
  EXPECT_THROW(sim.Reset(release), std::invalid_argument);
  // Through the closed loop: refused before anything runs, as `bbq plan` refuses it.
  EpisodeSpec spec;
  spec.ball_xz = {1e200, 1.56};
  EXPECT_THROW(RunClosedLoopEpisode(c, sim, spec, nullptr, {}), UsageError);
}

// An episode runs only on the simulation of its own configuration (CheckSimulationOf): a
// configuration that differs in any key (here the seed) is refused before a tick runs.
TEST(Runaway, AnEpisodeOnAnotherConfigsSimulationIsRefused) {
  const Config c = LoadConfigOrDefault("");
  Simulation sim(SimSetupOf(c));
  Config other = c;
  other.sim.seed += 1;
  EXPECT_THROW(CheckSimulationOf(other, sim), std::logic_error);
  EXPECT_NO_THROW(CheckSimulationOf(c, sim));
  EXPECT_THROW(RunClosedLoopEpisode(other, sim, EpisodeSpec{}, nullptr, {}), std::logic_error);
}

TEST(Runaway, EpisodeLoopIsBoundedByItsTickCount) {
  Config c = LoadConfigOrDefault("");
  c.sim.duration = 0.25;
  Simulation sim(SimSetupOf(c));
  int ticks = 0;
  StandController stand(c.control.stand, c.robot, c.world);
  auto f = [&](const RobotState& s) {
    ++ticks;
    return stand.Compute(s);
  };
  FunctionController<decltype(f)> ctl(f, "count");
  const nlohmann::json j = RunEpisode(c, sim, ctl, EpisodeSpec{}, nullptr);
  EXPECT_EQ(ticks, 250);
  EXPECT_TRUE(j["error"].is_null());
}

}  // namespace
}  // namespace bbq
