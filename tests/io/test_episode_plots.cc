// Figs. 6–7 from an episode log: the PNGs are produced (gnuplot reads the log's named columns).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "../test_setup.h"
#include "bbq/io/episode_plots.h"
#include "bbq/plan/planner.h"

namespace bbq {
namespace {

bool IsPng(const std::filesystem::path& p) {
  std::ifstream f(p, std::ios::binary);
  char sig[8] = {};
  f.read(sig, 8);
  return f && sig[1] == 'P' && sig[2] == 'N' && sig[3] == 'G' &&
         std::filesystem::file_size(p) > 5000;
}

TEST(EpisodePlots, RendersTrajectoryAndGrfFromALog) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "bbq_test_episode_plots";
  fs::remove_all(dir);
  fs::create_directories(dir);
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  JumpRequest r;
  const Plan plan = planner.Solve(r);
  ASSERT_EQ(plan.status, PlanStatus::kSolved);
  const double release = 1.0;
  {
    // A log with the columns the plots read: the plan's own stance, sampled at 1 kHz.
    std::ofstream log(dir / "log.csv");
    log << "t,phase,com_x,com_z,base_pitch,vcom_x,vcom_z,L_y,Ic_yy";
    for (const char* leg : {"FR", "FL", "RR", "RL"})
      for (const char* ax : {"x", "y", "z"}) log << ",grf_" << leg << "_" << ax;
    log << "\n";
    for (double t = 0.0; t < 2.0; t += 1e-3) {
      const double tr = t - release;
      size_t k = 0;
      while (k + 1 < plan.t.size() && plan.t[k + 1] <= tr) ++k;
      const Vector6d& x = plan.states[k];
      const Eigen::Vector4d u = k < plan.inputs.size() ? plan.inputs[k] : Eigen::Vector4d::Zero();
      log << t << ",jump," << x[0] << "," << x[1] << "," << x[2] << "," << x[3] << "," << x[4]
          << "," << x[5] << ",1";  // L_y = θ̇ with Ic_yy = 1
      for (int leg = 0; leg < 4; ++leg)
        log << "," << 0.5 * u[2 * (leg / 2)] << ",0," << 0.5 * u[2 * (leg / 2) + 1];
      log << "\n";
    }
  }
  RenderEpisodePlots(dir.string(), &plan, release);
  EXPECT_TRUE(IsPng(dir / "trajectory.png"));
  EXPECT_TRUE(IsPng(dir / "grf.png"));
  // Without a log it is a clear error, not a crash.
  EXPECT_THROW(RenderEpisodePlots((dir / "missing").string(), &plan, release), std::runtime_error);
}

TEST(EpisodePlots, FeedsGnuplotTheShownRowsOnlyKeepingEveryPhaseChange) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "bbq_test_episode_plots_decimate";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A 10-s log at 1 kHz without a plan (all of it is shown) with phase changes at odd ticks
  // and a one-tick ball contact.
  const std::vector<int> changes = {1234, 5677, 8001};
  {
    std::ofstream log(dir / "log.csv");
    log << "t,phase,com_x,com_z,base_pitch,vcom_x,vcom_z,L_y,Ic_yy,extra";
    for (const char* leg : {"FR", "FL", "RR", "RL"})
      for (const char* ax : {"x", "y", "z"}) log << ",grf_" << leg << "_" << ax;
    log << ",ball_trunk_contact\n";
    int phase = 0;
    for (int k = 0; k < 10000; ++k) {
      if (std::find(changes.begin(), changes.end(), k) != changes.end()) ++phase;
      log << k * 1e-3 << ",p" << phase << "," << std::sin(k * 1e-3) << ",0.3,0,0,0,0,1,7";
      for (int c = 0; c < 12; ++c) log << "," << c;
      log << "," << (k == 4321 ? 1 : 0) << "\n";
    }
  }
  RenderEpisodePlots(dir.string(), nullptr, 20.0);
  EXPECT_TRUE(IsPng(dir / "trajectory.png"));
  EXPECT_TRUE(IsPng(dir / "grf.png"));
  std::ifstream in(dir / "plot_log.dat");
  std::string line;
  ASSERT_TRUE(std::getline(in, line));
  EXPECT_EQ(line.rfind("t,com_x,com_z,base_pitch,vcom_x,vcom_z,L_y,Ic_yy,grf_FR_x", 0), 0u);
  EXPECT_EQ(line.find("extra"), std::string::npos);  // only the plotted columns
  std::vector<long> ticks;
  while (std::getline(in, line)) ticks.push_back(std::lround(1e3 * std::atof(line.c_str())));
  EXPECT_LE(ticks.size(), 3000u + 2 * (changes.size() + 2));
  EXPECT_GE(ticks.size(), 2500u);
  EXPECT_EQ(ticks.front(), 0);
  EXPECT_EQ(ticks.back(), 9999);
  for (int k : changes) {  // the last row of a phase and the first of the next
    EXPECT_NE(std::find(ticks.begin(), ticks.end(), k - 1), ticks.end()) << k;
    EXPECT_NE(std::find(ticks.begin(), ticks.end(), k), ticks.end()) << k;
  }
  EXPECT_NE(std::find(ticks.begin(), ticks.end(), 4321), ticks.end());  // the hit
}

}  // namespace
}  // namespace bbq
