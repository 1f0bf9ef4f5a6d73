// Figs. 6–7 from an episode log: the PNGs are produced (gnuplot reads the log's named columns).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "bbq/io/episode_plots.h"
#include "bbq/plan/planner.h"
#include "../test_setup.h"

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

}  // namespace
}  // namespace bbq
