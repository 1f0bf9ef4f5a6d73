// Lateral offsets in closed loop (the lateral rule, plan/prechecks.h): the ball released beside
// the robot's sagittal plane or a target beside it, perfect sensing, the releaser. The plan is
// planar; the jump MPC rolls the trunk to the plan's hit roll so the ball lands at target_y.
// The landing must be within the 5 cm of the target in x and y together, the robot
// upright, and the landing moved by target_y from the planar episode's; and a ball beyond the
// trunk top is refused before the jump, with the reason.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <sstream>
#include <string>

#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

struct LateralCase {
  double ball_y, target_y, latency_ms;
};

// The episode of the showcase ball (0, 1.56) m to the target (1, 0) m with the lateral part.
nlohmann::json Episode(double ball_y, double target_y, double latency_ms, Plan* plan,
                       bool roll_servo = true, bool sideways = true) {
  Config config = testing::EpisodeTestConfig();
  if (!roll_servo) config.control.flight.attitude_servo_gain[0] = 0.0;
  if (!sideways) config.planner.lateral_speed_max = 0.0;
  config.sim.latency_ms = latency_ms;
  Simulation sim(SimSetupOf(config));
  EpisodeSpec spec;
  spec.ball_xz = {0.0, 1.56};
  spec.target_xz = {1.0, 0.0};
  spec.ball_y = ball_y;
  spec.target_y = target_y;
  return RunClosedLoopEpisode(config, sim, spec, nullptr, {}, plan);
}

class LateralEpisode : public ::testing::TestWithParam<LateralCase> {};

TEST_P(LateralEpisode, LandsWithinFiveCentimetresInXAndY) {
  const LateralCase c = GetParam();
  Plan plan;
  const nlohmann::json s = Episode(c.ball_y, c.target_y, c.latency_ms, &plan);
  ASSERT_EQ(s["plan_status"], "solved") << s["plan_message"];
  EXPECT_TRUE(s["jumped"].get<bool>()) << s["no_jump_reason"];
  EXPECT_TRUE(s["hit"].get<bool>());
  EXPECT_FALSE(s["second_contact"].get<bool>());
  EXPECT_TRUE(s["upright_at_end"].get<bool>());
  // The release is where the spec says (3D).
  EXPECT_DOUBLE_EQ(s["release_state"]["position"][1].get<double>(), c.ball_y);
  EXPECT_DOUBLE_EQ(s["target_y"].get<double>(), c.target_y);
  // The roll wanted: a shift target_y − ball_y (no lateral speed) through the plan's gain.
  EXPECT_NEAR(plan.lateral_shift, c.target_y - c.ball_y, 1e-12);
  EXPECT_NEAR(plan.hit_roll * plan.lateral_landing_gain, plan.lateral_shift, 1e-12);
  ASSERT_TRUE(s["landing"].is_array());
  const double dx = s["landing"][0].get<double>() - 1.0;
  const double dy = s["landing_y"].get<double>() - c.target_y;
  EXPECT_NEAR(s["landing_error_m"].get<double>(), std::hypot(dx, dy), 1e-12);
  // The same ball and target in the sagittal plane: the planar episode's own lateral error
  // (PlanarEpisodeLandsInItsPlane: below 1 cm) is not this part's; what the roll
  // compensation must do is move the landing by target_y from there, whatever ball_y is
  // (without it the landing moves by ball_y: 3 cm, or stays: 5 cm short of target_y).
  const nlohmann::json planar = Episode(0.0, 0.0, c.latency_ms, nullptr);
  ASSERT_TRUE(planar["landing_y"].is_number());
  const double moved = s["landing_y"].get<double>() - planar["landing_y"].get<double>();
  std::printf(
      "[ lateral  ] ball_y %+.3f m, target_y %+.3f m, %.0f ms: hit roll %+.4f rad, "
      "landing error x %+.4f m, y %+.4f m; moved %+.4f m from the planar episode's "
      "(y %+.4f m)\n",
      c.ball_y, c.target_y, c.latency_ms, plan.hit_roll, dx, dy, moved,
      planar["landing_y"].get<double>());
  EXPECT_NEAR(moved, c.target_y, 0.012) << "the lateral shift made";
  // x and y together within the 5 cm.
  EXPECT_LE(std::hypot(dx, dy), 0.05);
  EXPECT_TRUE(s["success"].get<bool>()) << s["failure_cause"];
}

INSTANTIATE_TEST_SUITE_P(
    Offsets, LateralEpisode,
    ::testing::Values(LateralCase{0.03, 0.0, 8.0}, LateralCase{-0.03, 0.0, 8.0},
                      LateralCase{0.0, 0.05, 8.0}, LateralCase{0.0, -0.05, 8.0},
                      LateralCase{0.03, 0.0, 0.0}, LateralCase{0.0, -0.05, 0.0}),
    [](const ::testing::TestParamInfo<LateralCase>& c) {
      char name[64];
      std::snprintf(name, sizeof(name), "ball_y%s%.0fcm_target_y%s%.0fcm_%.0fms",
                    c.param.ball_y < 0 ? "m" : "p", 100 * std::abs(c.param.ball_y),
                    c.param.target_y < 0 ? "m" : "p", 100 * std::abs(c.param.target_y),
                    c.param.latency_ms);
      return std::string(name);
    });

// The planar episode lands in its plane: the flight's attitude servo (control/flight.h) brings
// the trunk to the plan's roll (0) by the hit. Without it the trunk met the ball at -2.9 mrad and the
// ball landed 2.3 cm to the side at 8 ms (0.9 cm at 0 ms); with it 0.9 and 0.2 cm (measured).
TEST(LateralEpisode, PlanarEpisodeLandsInItsPlane) {
  for (const double latency_ms : {0.0, 8.0}) {
    const nlohmann::json s = Episode(0.0, 0.0, latency_ms, nullptr);
    ASSERT_TRUE(s["landing_y"].is_number()) << latency_ms << " ms";
    EXPECT_LE(std::abs(s["landing_y"].get<double>()), 0.012) << latency_ms << " ms";
    EXPECT_TRUE(s["success"].get<bool>()) << s["failure_cause"];
  }
  const nlohmann::json off = Episode(0.0, 0.0, 8.0, nullptr, /*roll_servo=*/false);
  EXPECT_GE(off["landing_y"].get<double>(), 0.018) << "the servo off: the trunk's roll remains";
}

TEST(LateralEpisode, ABallFarBesideTheRobotIsRefusedBeforeTheJump) {
  const nlohmann::json s = Episode(0.4, 0.0, 8.0, nullptr);
  EXPECT_EQ(s["plan_status"], "infeasible");
  EXPECT_FALSE(s["jumped"].get<bool>());
  EXPECT_NE(s["no_jump_reason"].get<std::string>().find("cm to the side; the trunk top reaches"),
            std::string::npos)
      << s["no_jump_reason"];
  EXPECT_NE(s["no_jump_reason"].get<std::string>().find("planner.lateral_shift_max"),
            std::string::npos);
  EXPECT_EQ(s["failure_cause"], "plan_infeasible");
  EXPECT_TRUE(s["upright_at_end"].get<bool>());
}

// A ball 9 cm beside the robot (4 cm beyond the trunk top): the trunk moves sideways in the
// stance (model/lateral_motion.h) and meets it; the robot lands upright and the ball within the
// issue's 5 cm. Without the motion it is refused.
TEST(LateralEpisode, ABallBeyondTheTrunkTopIsMetBySidewaysMotion) {
  for (const double latency_ms : {0.0, 8.0}) {
    Plan plan;
    const nlohmann::json s = Episode(-0.09, 0.0, latency_ms, &plan);
    ASSERT_EQ(s["plan_status"], "solved") << s["plan_message"];
    ASSERT_TRUE(plan.lateral_moves);
    EXPECT_LT(plan.lateral.takeoff_vy, -0.05) << "it moved";
    EXPECT_TRUE(s["hit"].get<bool>()) << latency_ms << " ms";
    EXPECT_FALSE(s["second_contact"].get<bool>());
    EXPECT_TRUE(s["upright_at_end"].get<bool>()) << latency_ms << " ms";
    EXPECT_LE(s["landing_error_m"].get<double>(), 0.05) << latency_ms << " ms";
    std::printf(
        "[ lateral  ] ball_y -0.09 m, %.0f ms: take-off y %+.3f m, vy %+.3f m/s, landing "
        "error %.4f m\n",
        latency_ms, plan.lateral.takeoff_y, plan.lateral.takeoff_vy,
        s["landing_error_m"].get<double>());
  }
  const nlohmann::json still = Episode(-0.09, 0.0, 8.0, nullptr, true, /*sideways=*/false);
  EXPECT_EQ(still["plan_status"], "infeasible") << "the trunk top alone does not reach it";
}

}  // namespace
}  // namespace bbq
