// The whole episode end to end in MuJoCo, on Table I cases of the paper (ball at rest at
// z = 1.56 m) at 0 and 8 ms loop latency: plan, jump MPC, flight, landing. The landing point
// is read back from the log, independently of the summary, and must be within the issue's
// 5 cm of the target. This guards the closed loop in CI. On the estimated ball the log's
// estimate is checked against the true ball.
#include "bbq/system/closed_loop.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "bbq/io/episode_plots.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

// Column values of a CSV log by header name.
struct Log {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  int Col(const std::string& name) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == name) return static_cast<int>(i);
    return -1;
  }
};

Log ParseLog(const std::string& text) {
  Log log;
  std::istringstream in(text);
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) cells.push_back(c);
    if (first)
      log.header = cells;
    else
      log.rows.push_back(cells);
    first = false;
  }
  return log;
}

struct EpisodeCase {
  double ball_x, target_x, latency_ms;
  const char* robot = "aliengo";
};

class ClosedLoop : public ::testing::TestWithParam<EpisodeCase> {};

TEST_P(ClosedLoop, EpisodeJumpsHitsAndLandsWithinFiveCentimetres) {
  Config config = testing::EpisodeTestConfig(GetParam().robot);
  config.sim.latency_ms = GetParam().latency_ms;
  Simulation sim(SimSetupOf(config));
  EpisodeSpec spec;
  spec.ball_xz = {GetParam().ball_x, 1.56};
  spec.target_xz = {GetParam().target_x, 0.0};
  std::ostringstream log_text;
  Plan plan;
  const nlohmann::json s = RunClosedLoopEpisode(config, sim, spec, &log_text, {}, &plan);

  ASSERT_EQ(s["plan_status"], "solved") << s["plan_message"];
  EXPECT_TRUE(s["jumped"].get<bool>()) << s["no_jump_reason"];
  EXPECT_TRUE(s["took_off"].get<bool>());
  EXPECT_TRUE(s["hit"].get<bool>());
  EXPECT_TRUE(s["upright_at_end"].get<bool>());
  EXPECT_EQ(s["mujoco_warnings"], "");
  EXPECT_TRUE(s["joints_within_limits"].get<bool>()) << s["joint_limit_excess_rad"];
  EXPECT_LE(s["peak_torque_ratio_max"].get<double>(), 1.0 + 1e-9);  // clamped to the limits
  // Take-off tracking: the goals (position <= 2 cm, velocity <= 0.1 m/s).
  ASSERT_TRUE(s["takeoff_error"].is_object());
  EXPECT_LE(s["takeoff_error"]["position_m"].get<double>(), 0.02);
  EXPECT_LE(s["takeoff_error"]["velocity_mps"].get<double>(), 0.1);
  EXPECT_LE(std::abs(s["takeoff_error"]["time_s"].get<double>()), 0.005);

  // The landing from the log: the descending ball centre crossing target_z + r after the hit.
  const Log log = ParseLog(log_text.str());
  const int ct = log.Col("t"), cx = log.Col("ball_x"), cy = log.Col("ball_y"),
            cz = log.Col("ball_z"), cvz = log.Col("ball_vz"), chit = log.Col("ball_trunk_contact");
  ASSERT_GE(std::min({ct, cx, cy, cz, cvz, chit}), 0);
  const double z_land = spec.target_xz.y() + config.ball.radius;
  bool hit = false;
  double x_land = std::nan(""), y_land = std::nan("");
  for (size_t i = 1; i < log.rows.size(); ++i) {
    const auto& a = log.rows[i - 1];
    const auto& b = log.rows[i];
    hit |= b[chit] == "1";
    const double za = std::stod(a[cz]), zb = std::stod(b[cz]);
    if (hit && std::stod(b[cvz]) < 0 && za > z_land && zb <= z_land) {
      const double f = (za - z_land) / (za - zb);
      x_land = std::stod(a[cx]) + f * (std::stod(b[cx]) - std::stod(a[cx]));
      y_land = std::stod(a[cy]) + f * (std::stod(b[cy]) - std::stod(a[cy]));
      break;
    }
  }
  ASSERT_TRUE(std::isfinite(x_land)) << "the ball never came down through the target height";
  ASSERT_TRUE(s["landing"].is_array());
  EXPECT_NEAR(x_land, s["landing"][0].get<double>(), 1e-3) << "summary and log disagree";
  // Where it lands: within the 5 cm of the target (measured 1.7-3.9 cm on these).
  const double error = std::hypot(x_land - spec.target_xz.x(), y_land);
  EXPECT_LE(error, 0.05) << "landed at (" << x_land << ", " << y_land << ")";
  EXPECT_NEAR(error, s["landing_error_m"].get<double>(), 1e-3);
  EXPECT_TRUE(s["success"].get<bool>());
}

INSTANTIATE_TEST_SUITE_P(TableI, ClosedLoop,
                         ::testing::Values(EpisodeCase{0.0, 1.0, 0.0}, EpisodeCase{0.0, 1.0, 8.0},
                                           EpisodeCase{0.4, 2.0, 0.0}, EpisodeCase{0.4, 2.0, 8.0},
                                           EpisodeCase{0.0, 1.0, 8.0, "go2"},
                                           EpisodeCase{0.4, 2.0, 8.0, "go2"}),
                         [](const ::testing::TestParamInfo<EpisodeCase>& c) {
                           char name[64];
                           std::snprintf(name, sizeof(name),
                                         "%s_x%03.0f_target%03.0f_latency%.0fms", c.param.robot,
                                         100 * c.param.ball_x, 100 * c.param.target_x,
                                         c.param.latency_ms);
                           return std::string(name);
                         });

// A raised target (random_grid100.csv r011: ball at rest at (0.192, 1.515) m, target (1.226,
// 0.484) m, 8 ms): the ball falls through the target height on its way down to the hit, so the
// first descent through it after the release comes before the hit and ~1 m short of the target
// (which the summary reported as the landing before issue #12). The landing is the descent
// after the hit contact, within 5 cm of the target.
TEST(ClosedLoopRaisedTarget, LandingIsJudgedAfterTheHit) {
  Config config = testing::EpisodeTestConfig();
  config.sim.latency_ms = 8.0;
  config.sim.seed = 12;
  Simulation sim(SimSetupOf(config));
  EpisodeSpec spec;
  spec.ball_xz = {0.192, 1.515};
  spec.target_xz = {1.226, 0.484};
  std::ostringstream log_text;
  const nlohmann::json s = RunClosedLoopEpisode(config, sim, spec, &log_text, {});
  ASSERT_TRUE(s["hit"].get<bool>());
  const double t_hit = s["t_hit"].get<double>() + s["release_time"].get<double>();

  // From the log: the first descending crossing of the target height after the release is
  // before the hit and far from the target.
  const Log log = ParseLog(log_text.str());
  const int ct = log.Col("t"), cx = log.Col("ball_x"), cz = log.Col("ball_z"),
            crobot = log.Col("ball_robot_contact");
  ASSERT_GE(std::min({ct, cx, cz, crobot}), 0);
  const double z_land = spec.target_xz.y() + config.ball.radius;
  double t_first = std::nan(""), x_first = std::nan("");
  for (size_t i = 1; i < log.rows.size(); ++i) {
    const double za = std::stod(log.rows[i - 1][cz]), zb = std::stod(log.rows[i][cz]);
    const double t = std::stod(log.rows[i][ct]);
    if (t > s["release_time"].get<double>() && za > z_land && zb <= z_land) {
      t_first = t, x_first = std::stod(log.rows[i][cx]);
      break;
    }
  }
  ASSERT_TRUE(std::isfinite(t_first));
  EXPECT_LT(t_first, t_hit);
  EXPECT_GT(std::abs(x_first - spec.target_xz.x()), 0.5);

  // The summary's landing: after the hit contact, at the target.
  ASSERT_TRUE(s["landing"].is_array());
  EXPECT_GT(s["t_landing"].get<double>(), s["t_hit_last_contact"].get<double>());
  EXPECT_LE(s["landing_error_m"].get<double>(), 0.05);
  EXPECT_FALSE(s["second_contact"].get<bool>());
  EXPECT_EQ(s["failure_cause"], "none");
  EXPECT_TRUE(s["success"].get<bool>());
}

// Issue #12: a ball sent almost straight up (grid case ball (1/3, 1.556) m, target (0.611,
// 0.222) m, 8 ms) comes down where the robot stands after its landing. The paper's plan lets it
// fall back onto the trunk (second contact, a failure); with the keep-clear rule the planner
// keeps the landed robot behind the ball's descent and the episode succeeds.
TEST(ClosedLoopKeepClear, BallSentStraightUpMissesTheLandedRobot) {
  for (const bool keep_clear : {false, true}) {
    SCOPED_TRACE(keep_clear ? "keep_clear on" : "keep_clear off");
    Config config = testing::EpisodeTestConfig();
    config.sim.latency_ms = 8.0;
    config.planner.keep_clear = keep_clear;
    Simulation sim(SimSetupOf(config));
    EpisodeSpec spec;
    spec.ball_xz = {1.0 / 3.0, 1.5 + 0.5 / 9.0};
    spec.target_xz = {0.5 + 1.0 / 9.0, 0.5 * 4.0 / 9.0};
    const nlohmann::json s = RunClosedLoopEpisode(config, sim, spec, nullptr, {});
    ASSERT_TRUE(s["hit"].get<bool>());
    ASSERT_TRUE(s["plan"].is_object());
    EXPECT_EQ(s["plan"]["clearance"]["side"], keep_clear ? "behind" : "none");
    EXPECT_EQ(s["second_contact"].get<bool>(), !keep_clear);
    EXPECT_EQ(s["success"].get<bool>(), keep_clear) << s["failure_cause"];
    if (keep_clear) {
      EXPECT_LE(s["landing_error_m"].get<double>(), 0.1);
    }
  }
}

// The estimated ball (ball.sensor = mocap, the releaser, drag: mocap_releaser_air.yaml) on a
// Table I case at 8 ms: the log carries the controller's estimate (system/episode.h's est_
// columns), consistent with the true ball from the first trusted tick to the hit, and the
// episode's plots include estimate.png.
TEST(ClosedLoopEstimatedBall, LogsAnEstimateWithinItsSigmaAndPlotsIt) {
  Config config = testing::EpisodeTestConfig();
  config.ball.sensor = "mocap";
  config.air.enabled = true;
  config.sim.latency_ms = 8.0;
  Simulation sim(SimSetupOf(config));
  EpisodeSpec spec;
  spec.ball_xz = {0.0, 1.56};
  spec.target_xz = {1.0, 0.0};
  std::ostringstream log_text;
  Plan plan;
  const nlohmann::json s = RunClosedLoopEpisode(config, sim, spec, &log_text, {}, &plan);
  ASSERT_TRUE(s["hit"].get<bool>()) << s["no_jump_reason"];
  ASSERT_TRUE(s["estimate"]["t_first_trusted"].is_number());

  const Log log = ParseLog(log_text.str());
  const std::string header = log_text.str().substr(0, log_text.str().find('\n'));
  EXPECT_NE(header.find(",meas_z,est_valid,est_trusted,est_x,est_y,est_z,est_vx,est_vy,est_vz,"
                        "est_sx,est_sy,est_sz,est_svx,est_svy,est_svz"),
            std::string::npos)
      << header;
  const int ct = log.Col("t"), cvalid = log.Col("est_valid"), ctrusted = log.Col("est_trusted"),
            ccontact = log.Col("ball_robot_contact"), cx = log.Col("est_x"),
            csx = log.Col("est_sx"), cbx = log.Col("ball_x");
  ASSERT_GE(std::min({ct, cvalid, ctrusted, ccontact, cx, csx, cbx}), 0);
  const double t_release = s["release_truth"]["t"].get<double>();
  const double t_trust = t_release + s["estimate"]["t_first_trusted"].get<double>();
  int after_trust = 0, within[3] = {0, 0, 0};
  double worst = 0.0, sigma_trust = std::nan(""), sigma_hit = std::nan("");
  bool trusted = false;
  for (const auto& r : log.rows) {
    const double t = std::stod(r[ct]);
    if (r[ccontact] == "1" && t > t_release) break;  // the hit: the free flight ends
    if (t <= t_release) {
      EXPECT_EQ(r[cvalid], "0") << "an estimate before the release at " << t;
    }
    if (r[cvalid] != "1") continue;
    for (int k = 0; k < 6; ++k) EXPECT_GT(std::stod(r[csx + k]), 0.0) << t;
    // The row of the tick that first trusted it (the row's t is its tick's end).
    if (!trusted && r[ctrusted] == "1") {
      EXPECT_NEAR(t - config.sim.control_dt, t_trust, 1e-6);
      trusted = true;
      sigma_trust = std::stod(r[csx + 2]);
    }
    if (!trusted) continue;
    ++after_trust;
    double e2 = 0.0;
    for (int a = 0; a < 3; ++a) {
      const double e = std::stod(r[cx + a]) - std::stod(r[cbx + a]);
      within[a] += std::abs(e) <= 3.0 * std::stod(r[csx + a]) ? 1 : 0;
      e2 += e * e;
    }
    worst = std::max(worst, std::sqrt(e2));
    sigma_hit = std::stod(r[csx + 2]);
  }
  ASSERT_TRUE(trusted);
  ASSERT_GE(after_trust, 200);  // ~0.4 s of flight from the trust to the hit at 1 kHz
  std::printf(
      "estimate from the trust to the hit: %d ticks, within 3 sigma x %.1f %% y %.1f %% z "
      "%.1f %%, worst error %.2f mm; sigma_z %.2f mm at the trust, %.2f mm at the hit\n",
      after_trust, 100.0 * within[0] / after_trust, 100.0 * within[1] / after_trust,
      100.0 * within[2] / after_trust, 1e3 * worst, 1e3 * sigma_trust, 1e3 * sigma_hit);
  for (int a = 0; a < 3; ++a) EXPECT_GE(within[a], 0.95 * after_trust) << "axis " << a;
  EXPECT_LE(worst, 0.005);  // m (measured 1.7 mm)
  EXPECT_LT(sigma_hit, sigma_trust);

  // The plots of the episode's log, the estimate's among them.
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "bbq_test_closed_loop_estimate";
  fs::remove_all(dir);
  fs::create_directories(dir);
  std::ofstream(dir / "log.csv") << log_text.str();
  RenderEpisodePlots(dir.string(), &plan, config.sim.release_time);
  std::ifstream png(dir / "estimate.png", std::ios::binary);
  char magic[8] = {};
  png.read(magic, 8);
  EXPECT_EQ(std::string(magic, 8), std::string("\x89PNG\r\n\x1a\n", 8));
}

}  // namespace
}  // namespace bbq
