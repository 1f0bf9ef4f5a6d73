// The re-planning loop in MuJoCo (system/closed_loop.h, BallLoopOptions): the loop runs on the
// true ball (ball.sensor = perfect, what a perfect sensor reports) with a first request that is
// off by 2 cm and 0.05 m/s, as a first trusted estimate may be. Re-planning (warm, at every new
// state the planner is free for, before the jump and mid-stance) corrects it: the ball lands
// closer to the target than with the one plan of the first request. The switches of the MPC's
// reference in the stance keep the torque continuous.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>
#include <vector>

#include "bbq/sim/simulation.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/episode.h"
#include "bbq/system/setups.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

nlohmann::json Episode(bool replan, const Eigen::Vector4d& error,
                       Config config = testing::EpisodeTestConfig()) {
  config.control.replan.enabled = replan;
  Simulation sim(SimSetupOf(config));
  EpisodeSpec spec;
  spec.ball_xz = {0.2, 1.7};
  spec.target_xz = {1.0, 0.0};
  BallLoopOptions options;
  options.loop_on_perfect_ball = true;
  options.first_request_error = error;
  return RunClosedLoopEpisode(config, sim, spec, nullptr, {}, nullptr, nullptr, options);
}

TEST(ReplanLoop, ReplanningCorrectsAnOffFirstEstimate) {
  const Eigen::Vector4d error(0.02, 0.0, 0.0, -0.05);  // m, m/s: x and ż of the first request
  const nlohmann::json once = Episode(false, error), again = Episode(true, error);
  for (const nlohmann::json* r : {&once, &again}) {
    ASSERT_EQ((*r)["plan_status"], "solved") << (*r)["plan_message"];
    ASSERT_TRUE((*r)["jumped"].get<bool>()) << (*r)["no_jump_reason"];
    ASSERT_TRUE((*r)["hit"].get<bool>());
    EXPECT_TRUE((*r)["upright_at_end"].get<bool>());
  }
  EXPECT_EQ(once["replan_count"], 0);
  const nlohmann::json& replans = again["replans"];
  ASSERT_GE(again["replans_adopted"].get<int>(), 2);
  int stance_switches = 0;
  const double tick_step = again["max_stance_torque_step"].get<double>();
  for (const auto& r : replans) {
    EXPECT_GE(r["ready"].get<double>(), r["t"].get<double>());
    if (r["outcome"] == "adopted" && r["in_stance"].get<bool>()) {
      ++stance_switches;
      EXPECT_LE(r["switch_torque_step"].get<double>(), tick_step) << r.dump();
    }
  }
  EXPECT_GE(stance_switches, 1);
  const double e_once = once["landing_error_m"].get<double>();
  const double e_again = again["landing_error_m"].get<double>();
  std::printf("landing error: one plan %.4f m, re-planned %.4f m (%zu re-plans, %d adopted)\n",
              e_once, e_again, replans.size(), again["replans_adopted"].get<int>());
  // The re-plan cost in the loop (thread CPU time; reported, not asserted: wall clock and load).
  std::vector<double> cpu;
  for (const auto& r : replans) cpu.push_back(r["cpu_ms"].get<double>());
  std::sort(cpu.begin(), cpu.end());
  ASSERT_FALSE(cpu.empty());
  std::printf(
      "re-plan CPU: median %.3f ms, p99 %.3f ms, max %.3f ms over %zu; switch step <= %.2f N m\n",
      cpu[cpu.size() / 2], cpu[std::min(cpu.size() - 1, size_t(0.99 * cpu.size()))], cpu.back(),
      cpu.size(), tick_step);
  EXPECT_LT(e_again, e_once);
  EXPECT_LE(e_again, 0.05);
}

// control.replan.max_iterations reaches every re-plan of the loop: with a budget of 2 no
// re-plan makes more than 2 iterations (its modelled time with a cost of 1 ms per iteration
// and none per run: its iteration count; the test config's latency is fixed, so the costs do
// not change the episode), and those that need more fail with the iteration limit.
TEST(ReplanLoop, TheIterationBudgetBoundsEveryReplan) {
  Config config = testing::EpisodeTestConfig();
  ASSERT_EQ(config.control.phases.planning_latency, "fixed");
  config.control.replan.max_iterations = 2;
  config.control.phases.cost_per_fast_solve_ms = 0.0;
  config.control.phases.cost_per_fast_iteration_ms = 1.0;
  const nlohmann::json e = Episode(true, Eigen::Vector4d(0.02, 0.0, 0.0, -0.05), config);
  ASSERT_EQ(e["plan_status"], "solved") << e["plan_message"];
  ASSERT_GT(e["replans"].size(), 0u);
  int limited = 0;
  for (const auto& r : e["replans"]) {
    EXPECT_LE(r["modelled_ms"].get<double>(), 2.0) << r.dump();
    if (r["message"].get<std::string>().find("iteration limit") != std::string::npos) {
      ++limited;
      EXPECT_NE(r["outcome"], "adopted");
    }
  }
  EXPECT_GT(limited, 0);
}

}  // namespace
}  // namespace bbq
