// Figs. 6–7 and the ball estimate's plot from an episode log: the PNGs are produced (gnuplot
// reads the log's named columns).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>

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

// A log with a ball sensor (system/episode.h): a ball falling from 1.8 m from t = 1 s, its
// estimate from t = 1.1 s 3 mm off in x with σ = 2 mm, a detection every 5th row captured
// 2.5 ms before it and 1 mm off in z, the robot touched at t = 1.4 s (the hit). A log without
// a sensor has no estimate plot; one whose estimator never had an estimate gets a plot that
// says so.
void WriteEstimateLog(const std::filesystem::path& path, bool sensor, bool any_estimate) {
  std::ofstream log(path);
  log << "t,phase,com_x,com_z,base_pitch,vcom_x,vcom_z,L_y,Ic_yy";
  for (const char* leg : {"FR", "FL", "RR", "RL"})
    for (const char* ax : {"x", "y", "z"}) log << ",grf_" << leg << "_" << ax;
  log << ",ball_x,ball_y,ball_z,ball_vz,ball_robot_contact";
  if (sensor)
    log << ",meas_count,meas_t_capture,meas_x,meas_y,meas_z,est_valid,est_trusted,est_x,est_y,"
           "est_z,est_vx,est_vy,est_vz,est_sx,est_sy,est_sz,est_svx,est_svy,est_svz";
  log << "\n";
  log.precision(10);
  auto z_at = [](double t) { return t < 1.0 ? 1.8 : 1.8 - 0.5 * 9.81 * (t - 1.0) * (t - 1.0); };
  auto vz_at = [](double t) { return t < 1.0 ? 0.0 : -9.81 * (t - 1.0); };
  for (int k = 0; k < 1600; ++k) {
    const double t = k * 1e-3;
    log << t << ",stand,0,0.3,0,0,0,0,1";
    for (int c = 0; c < 12; ++c) log << ",0";
    const bool hit = k == 1400;
    log << ",0.2,0," << z_at(t) << "," << (hit ? 1.0 : vz_at(t)) << "," << (hit ? 1 : 0);
    if (sensor) {
      if (k % 5 == 0) {
        const double tc = t - 2.5e-3;
        log << ",1," << tc << ",0.2,0," << z_at(tc) + 1e-3;
      } else {
        log << ",0,,,,";
      }
      if (any_estimate && k >= 1100)
        log << ",1," << (k >= 1200 ? 1 : 0) << "," << 0.2 + 3e-3 << ",0," << z_at(t) << ",0,0,"
            << vz_at(t) << ",0.002,0.002,0.002,0.01,0.01,0.01";
      else
        log << ",0,,,,,,,,,,,,,";
    }
    log << "\n";
  }
}

std::vector<std::vector<double>> ReadDat(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // the header
  std::vector<std::vector<double>> rows;
  while (std::getline(in, line)) {
    std::vector<double> row;
    std::stringstream s(line);
    std::string c;
    while (std::getline(s, c, ',')) row.push_back(std::stod(c));
    rows.push_back(row);
  }
  return rows;
}

TEST(EpisodePlots, EstimatePlotFromTheFirstEstimateToTheHit) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / "bbq_test_episode_plots_estimate";
  fs::remove_all(dir);
  fs::create_directories(dir);
  WriteEstimateLog(dir / "log.csv", true, true);
  RenderEpisodePlots(dir.string(), nullptr, 1.0);
  EXPECT_TRUE(IsPng(dir / "estimate.png"));
  const auto est = ReadDat(dir / "estimate_log.dat");  // t, error x y z, 2σ x y z (mm)
  ASSERT_EQ(est.size(), 300u);                         // t = 1.1 s to the row before the hit
  EXPECT_NEAR(est.front()[0], 1.1, 1e-9);
  EXPECT_NEAR(est.back()[0], 1.399, 1e-9);
  for (const auto& r : est) {
    ASSERT_EQ(r.size(), 7u);
    EXPECT_NEAR(r[1], 3.0, 1e-6);
    EXPECT_NEAR(r[3], 0.0, 1e-6);
    EXPECT_NEAR(r[4], 4.0, 1e-9);
  }
  // The detections' errors against the truth at their capture times (between two rows).
  const auto meas = ReadDat(dir / "estimate_meas.dat");
  ASSERT_EQ(meas.size(), 59u);  // from the first capture at or after the first estimate
  EXPECT_NEAR(meas.front()[0], 1.1025, 1e-9);
  for (const auto& r : meas) {
    EXPECT_NEAR(r[1], 0.0, 1e-6);
    EXPECT_NEAR(r[3], 1.0, 0.01);  // mm; linear interpolation of the fall: < 1.3 µm off
  }
  const std::string gp = [&] {
    std::ifstream in(dir / "estimate.gp");
    return std::string(std::istreambuf_iterator<char>(in), {});
  }();
  EXPECT_NE(gp.find("set arrow from 1.2000"), std::string::npos) << gp;  // trusted
  EXPECT_NE(gp.find("to the hit"), std::string::npos);

  // No estimate at all: a plot that says so. No sensor: no estimate plot.
  fs::remove(dir / "estimate.png");
  WriteEstimateLog(dir / "log.csv", true, false);
  RenderEpisodePlots(dir.string(), nullptr, 1.0);
  EXPECT_TRUE(IsPng(dir / "estimate.png"));
  fs::remove(dir / "estimate.png");
  WriteEstimateLog(dir / "log.csv", false, false);
  RenderEpisodePlots(dir.string(), nullptr, 1.0);
  EXPECT_TRUE(IsPng(dir / "trajectory.png"));
  EXPECT_FALSE(fs::exists(dir / "estimate.png"));
}

}  // namespace
}  // namespace bbq
