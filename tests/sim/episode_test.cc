// bbq sim episodes (DESIGN.md §7): the landing point, the summary's fields, the log's columns.
#include "bbq/system/episode.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>

#include "bbq/control/stand.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

// The ball falls past the waiting robot: released at rest it lands straight below, where its
// centre crosses z = target_z + r; nothing is hit and the robot stays upright.
TEST(Episode, BallFallingPastLandsBelowItsRelease) {
  Config c = LoadConfigOrDefault("");
  c.sim.duration = 3.6;
  Simulation sim(SimSetupOf(c));
  StandController stand(c.control.stand, c.robot, c.world);
  ControllerRef<StandController> ctl(stand);
  EpisodeSpec spec;
  spec.ball_xz = Eigen::Vector2d(0.7, 1.5);
  spec.target_xz = Eigen::Vector2d(1.2, 0.2);
  std::ostringstream log;
  const nlohmann::json j = RunEpisode(c, sim, ctl, spec, &log);
  EXPECT_DOUBLE_EQ(j["release_time"].get<double>(), c.sim.release_time);
  EXPECT_FALSE(j["hit"].get<bool>());
  EXPECT_TRUE(j["t_hit"].is_null());
  ASSERT_FALSE(j["landing"].is_null());
  EXPECT_NEAR(j["landing"][0].get<double>(), 0.7, 1e-6);
  EXPECT_NEAR(j["landing"][1].get<double>(), 0.2 + c.ball.radius, 1e-12);
  EXPECT_NEAR(j["landing_error_m"].get<double>(), 0.5, 1e-6);
  // Free fall from 1.5 m to 0.2335 m: t = sqrt(2 h / g).
  EXPECT_NEAR(j["t_landing"].get<double>(),
              std::sqrt(2 * (1.5 - 0.2 - c.ball.radius) / c.world.gravity), 2e-3);
  EXPECT_TRUE(j["upright_at_end"].get<bool>());
  EXPECT_FALSE(j["success"].get<bool>());
  EXPECT_EQ(j["mujoco_warnings"].get<std::string>(), "");
  for (const char* joint : {"FR_hip", "FL_thigh", "RR_calf", "RL_calf"}) {
    const auto& p = j["peak_torque"][joint];
    EXPECT_GT(p["peak"].get<double>(), 0.0);
    EXPECT_LE(p["peak"].get<double>(), p["limit"].get<double>() + 1e-9);
  }
  // Log: header with the contract's columns, one row per tick, phases of the stand.
  std::istringstream in(log.str());
  std::string header, line, last;
  std::getline(in, header);
  for (const char* col :
       {"t,phase,base_x,base_y,base_z,base_roll,base_pitch,base_yaw", "base_vx", "ball_x",
        "ball_vz", "q_FR_hip", "dq_RL_calf", "tau_FL_thigh", "grf_RR_z", "contact_RL"})
    EXPECT_NE(header.find(col), std::string::npos) << col;
  int rows = 0;
  bool saw_wait = false;
  while (std::getline(in, line)) {
    ++rows;
    saw_wait |= line.find(",wait,") != std::string::npos;
    last = line;
  }
  EXPECT_NEAR(rows, j["sim_time"].get<double>() / c.sim.control_dt, 1.0);
  EXPECT_TRUE(saw_wait);
  const size_t n_header = std::count(header.begin(), header.end(), ',');
  EXPECT_EQ(std::count(last.begin(), last.end(), ','), static_cast<long>(n_header));
}

// Dropped onto the crouched trunk, the ball is hit (by the stand: it bounces off).
TEST(Episode, BallDroppedOnTrunkIsAHit) {
  Config c = LoadConfigOrDefault("");
  c.sim.duration = 3.2;
  Simulation sim(SimSetupOf(c));
  StandController stand(c.control.stand, c.robot, c.world);
  ControllerRef<StandController> ctl(stand);
  EpisodeSpec spec;
  spec.ball_xz = Eigen::Vector2d(0.05, 1.3);
  const nlohmann::json j = RunEpisode(c, sim, ctl, spec, nullptr);
  ASSERT_TRUE(j["hit"].get<bool>());
  // Free fall from 1.3 m to the trunk top (~0.33 m) plus the ball radius.
  EXPECT_NEAR(j["t_hit"].get<double>(), 0.43, 0.03);
  EXPECT_TRUE(j["upright_at_end"].get<bool>());
  EXPECT_EQ(j["mujoco_warnings"].get<std::string>(), "");
}

}  // namespace
}  // namespace bbq
