// The speed tools of issue #12: the bare-stepping yardstick (sim/speed.h), the tick profile, and
// saved pre-release starts (sim.start: saved), which must give the full episode's results.
#include "bbq/sim/speed.h"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "bbq/sim/simulation.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/setups.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

TEST(BareStepping, StepsTheConfiguredSceneForTheGivenSimulatedTime) {
  Config c = LoadConfigOrDefault("");
  const SteppingCost cost = MeasureBareStepping(SimSetupOf(c), 0.5);
  EXPECT_EQ(cost.steps, 1000);  // 0.5 s of 0.5 ms steps
  EXPECT_NEAR(cost.sim_time_s, 0.5, 1e-9);
  EXPECT_GT(cost.cpu_s, 0.0);
  EXPECT_NEAR(cost.CpuPerSimSecond(), cost.cpu_s / 0.5, 1e-12);
  // The robot falls onto the floor: contacts and their constraint rows appear.
  EXPECT_GT(cost.mean_contacts, 0.5);
  EXPECT_GT(cost.mean_constraints, cost.mean_contacts);
  c.sim.timestep = 0.001;
  c.sim.control_dt = 0.001;
  EXPECT_EQ(MeasureBareStepping(SimSetupOf(c), 0.5).steps, 500);
  EXPECT_THROW(MeasureBareStepping(SimSetupOf(c), 0.0), std::invalid_argument);
  EXPECT_THROW(MeasureBareStepping(SimSetupOf(c), -1.0), std::invalid_argument);
}

EpisodeSpec TableICase() {
  EpisodeSpec spec;  // Table I: ball 0.25, 1.56 m at rest -> target 1.0 m
  spec.ball_xz = {0.25, 1.56};
  spec.target_xz = {1.0, 0.0};
  return spec;
}

TEST(SavedStart, GivesTheFullEpisodesResultsAndSkipsTheStandUp) {
  Config full = testing::EpisodeTestConfig();
  full.sim.latency_ms = 8.0;
  Config saved = full;
  saved.sim.start = "saved";
  const EpisodeSpec spec = TableICase();
  Simulation sim_full(SimSetupOf(full));
  sim_full.EnableProfile(true);
  const nlohmann::json a = RunClosedLoopEpisode(full, sim_full, spec, nullptr, {});
  ASSERT_TRUE(a["landing"].is_array());
  const long full_steps = sim_full.Profile().steps;

  SavedStarts starts;
  // A different ball position for the saving run: the held ball does not matter.
  EpisodeSpec other = spec;
  other.ball_xz = {0.0, 1.56};
  other.target_xz = {0.75, 0.0};
  Simulation sim_save(SimSetupOf(saved));
  RunClosedLoopEpisode(saved, sim_save, other, nullptr, {}, nullptr, &starts);
  EXPECT_EQ(starts.misses(), 1);
  EXPECT_EQ(starts.size(), 1u);

  Simulation sim_saved(SimSetupOf(saved));
  sim_saved.EnableProfile(true);
  const nlohmann::json b =
      RunClosedLoopEpisode(saved, sim_saved, spec, nullptr, {}, nullptr, &starts);
  EXPECT_EQ(starts.hits(), 1);
  // The stand-up (release at 2.5 s of a ~4.1 s episode) was not simulated.
  EXPECT_LT(sim_saved.Profile().steps, full_steps / 2);
  EXPECT_EQ(b["sim_time"].get<double>(), a["sim_time"].get<double>());
  // Same results: landing (within 1 mm; in fact identical), success, torques, joint ranges.
  ASSERT_TRUE(b["landing"].is_array());
  EXPECT_NEAR(b["landing"][0].get<double>(), a["landing"][0].get<double>(), 1e-3);
  EXPECT_NEAR(b["landing_y"].get<double>(), a["landing_y"].get<double>(), 1e-3);
  EXPECT_EQ(b["landing"], a["landing"]);
  EXPECT_EQ(b["success"], a["success"]);
  EXPECT_EQ(b["t_hit"], a["t_hit"]);
  EXPECT_EQ(b["peak_torque"], a["peak_torque"]);
  EXPECT_EQ(b["joint_range"], a["joint_range"]);
  EXPECT_EQ(b["phases"], a["phases"]);
  EXPECT_EQ(b["achieved_takeoff_state"], a["achieved_takeoff_state"]);
}

TEST(SavedStart, KeyHoldsTheConfigAndTheModel) {
  Config c = testing::EpisodeTestConfig();
  Simulation a(SimSetupOf(c));
  EXPECT_EQ(SavedStartKey(a), SavedStartKey(Simulation(SimSetupOf(c))));
  a.SetTargetMarker({1.5, 0.0, 0.2});  // visual only: same start
  EXPECT_EQ(SavedStartKey(a), SavedStartKey(Simulation(SimSetupOf(c))));
  Config seed = c;
  seed.sim.seed = 2;
  EXPECT_NE(SavedStartKey(a), SavedStartKey(Simulation(SimSetupOf(seed))));
  Config latency = c;
  latency.sim.latency_ms = 4.0;
  EXPECT_NE(SavedStartKey(a), SavedStartKey(Simulation(SimSetupOf(latency))));
  Config mass = c;
  mass.ball.mass = 0.058;
  EXPECT_NE(a.ModelDigest(), Simulation(SimSetupOf(mass)).ModelDigest());
}

TEST(SavedStart, SnapshotsOnlyBeforeTheRelease) {
  Config c = LoadConfigOrDefault("");
  c.sim.release_time = 0.002;
  Simulation sim(SimSetupOf(c));
  BallRelease r;
  r.time = 0.002;
  sim.Reset(r);
  const auto snap = sim.Save();
  FunctionController zero([](const RobotState&) { return JointCommand{}; }, "zero");
  for (int i = 0; i < 3; ++i) sim.Tick(zero);
  ASSERT_TRUE(sim.BallReleased());
  EXPECT_THROW(sim.Save(), std::logic_error);
  // Restored: back before the release, at the snapshot's time.
  sim.Restore(*snap, r);
  EXPECT_FALSE(sim.BallReleased());
  EXPECT_EQ(sim.time(), 0.0);
  BallRelease late = r;
  late.time = 0.5;
  EXPECT_THROW(sim.Restore(*snap, late), std::logic_error);
}

}  // namespace
}  // namespace bbq
