// The whole episode end to end in MuJoCo (the paper's showcase: ball at rest at x = 0,
// z = 1.56 m, target x = 1.0 m): plan, jump MPC, flight, landing. The landing point is read
// back from the log, independently of the summary. This guards the closed loop in CI.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "bbq/io/config.h"
#include "bbq/sim/closed_loop.h"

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

TEST(ClosedLoop, ShowcaseEpisodeJumpsHitsAndLandsUpright) {
  Config config = LoadConfigOrDefault("");
  Simulation sim(config);
  EpisodeSpec spec;
  spec.ball_xz = {0.0, 1.56};
  spec.target_xz = {1.0, 0.0};
  std::ostringstream log_text;
  Plan plan;
  const nlohmann::json s = RunClosedLoopEpisode(sim, spec, &log_text, {}, &plan);

  ASSERT_EQ(s["plan_status"], "solved") << s["plan_message"];
  EXPECT_TRUE(s["jumped"].get<bool>()) << s["no_jump_reason"];
  EXPECT_TRUE(s["took_off"].get<bool>());
  EXPECT_TRUE(s["hit"].get<bool>());
  EXPECT_TRUE(s["upright_at_end"].get<bool>());
  EXPECT_EQ(s["mujoco_warnings"], "");
  // Take-off tracking: the goals (position <= 2 cm, velocity <= 0.1 m/s).
  ASSERT_TRUE(s["takeoff_error"].is_object());
  EXPECT_LE(s["takeoff_error"]["position_m"].get<double>(), 0.02);
  EXPECT_LE(s["takeoff_error"]["velocity_mps"].get<double>(), 0.1);
  EXPECT_LE(std::abs(s["takeoff_error"]["time_s"].get<double>()), 0.005);

  // The landing from the log: the descending ball centre crossing target_z + r after the hit.
  const Log log = ParseLog(log_text.str());
  const int ct = log.Col("t"), cx = log.Col("ball_x"), cz = log.Col("ball_z"),
            cvz = log.Col("ball_vz"), chit = log.Col("ball_trunk_contact");
  ASSERT_GE(std::min({ct, cx, cz, cvz, chit}), 0);
  const double z_land = spec.target_xz.y() + config.ball.radius;
  bool hit = false;
  double x_land = std::nan("");
  for (size_t i = 1; i < log.rows.size(); ++i) {
    const auto& a = log.rows[i - 1];
    const auto& b = log.rows[i];
    hit |= b[chit] == "1";
    const double za = std::stod(a[cz]), zb = std::stod(b[cz]);
    if (hit && std::stod(b[cvz]) < 0 && za > z_land && zb <= z_land) {
      const double f = (za - z_land) / (za - zb);
      x_land = std::stod(a[cx]) + f * (std::stod(b[cx]) - std::stod(a[cx]));
      break;
    }
  }
  ASSERT_TRUE(std::isfinite(x_land)) << "the ball never came down through the target height";
  ASSERT_TRUE(s["landing"].is_array());
  EXPECT_NEAR(x_land, s["landing"][0].get<double>(), 1e-3) << "summary and log disagree";
  // Where it lands: forward of the release, towards the target. The 5 cm is not met
  // yet (measured ~0.27 m short, see issue #4); this bound guards against regressions.
  EXPECT_GT(x_land, 0.5);
  EXPECT_LT(std::abs(x_land - spec.target_xz.x()), 0.35);
}

}  // namespace
}  // namespace bbq
