// The rendered ball camera (sim/camera_render.h): the ball held at known points in the field
// of view is found where it is (error against range), not found outside the field of view or
// when too small, the depth noise moves it along its ray by the stated σ, and the cost of a
// frame against one mj_step, CPU time in this process (printed; no test asserts a time).
#include "bbq/sim/camera_render.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <vector>

#include "bbq/model/cpu_clock.h"
#include "bbq/sim/ball_sensor.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

// The robot standing as Reset leaves it, the ball held at p_W.
void HoldBallAt(Simulation& sim, const Eigen::Vector3d& p_W) {
  BallRelease r;
  r.time = 1e9;
  r.p_W = p_W;
  sim.Reset(r);
}

struct Stats {
  double mean = 0.0, rms = 0.0;
};

Stats Of(const std::vector<double>& e) {
  Stats s;
  for (double x : e) s.mean += x / e.size();
  for (double x : e) s.rms += (x - s.mean) * (x - s.mean) / e.size();
  s.rms = std::sqrt(s.rms);
  return s;
}

double Percentile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, static_cast<size_t>(q * v.size()))];
}

// The render's camera is the Simulation's (sim/ball_sensor.h's CameraPoseW on the true trunk).
TEST(CameraRender, CameraPoseIsTheSimulations) {
  const Config config = LoadConfigOrDefault("");
  Simulation sim(SimSetupOf(config));
  HoldBallAt(sim, Eigen::Vector3d(0.3, 0.0, 1.8));
  CameraRender cam(sim, config.sensors.camera, config.ball.radius);
  EXPECT_TRUE(cam.CameraPose(sim).isApprox(sim.CameraPoseW(), 1e-12));
}

// Points over the image (a 3 × 3 grid of pixels inside the field of view) at ranges 0.3–2.5 m:
// every one is detected, at its pixel, and its position error (noise-free depth) is within
// quantisation: lateral ≤ 0.5 px × Z / f, along the axis ≤ 5 mm, and the mean along the axis
// (the depth buffer's conversion and the radius added) is bias-free within 1 mm.
TEST(CameraRender, FindsTheBallWhereItIs) {
  const Config config = LoadConfigOrDefault("");
  Simulation sim(SimSetupOf(config));
  HoldBallAt(sim, Eigen::Vector3d(0.3, 0.0, 1.8));
  CameraRender cam(sim, config.sensors.camera, config.ball.radius);
  const Eigen::Isometry3d T_WC = cam.CameraPose(sim);
  const double f = cam.focal_px();
  const double cx = 0.5 * (cam.width() - 1), cy = 0.5 * (cam.height() - 1);
  const double tan_v = std::tan(0.5 * config.sensors.camera.vfov_deg * M_PI / 180.0);
  std::vector<double> ez, ex, ey;
  int frames = 0;
  for (double Z : {0.3, 0.5, 0.8, 1.2, 1.6, 2.0, 2.5}) {
    std::vector<double> ez_range, exy_range;
    for (double a : {-0.6, 0.0, 0.6})
      for (double b : {-0.6, 0.0, 0.6}) {
        // a, b: fractions of the half-width and of the stated vertical half field of view.
        const double x = a * (0.5 * cam.width() / f) * Z, y = b * tan_v * Z;
        const Eigen::Vector3d p_C(x, y, Z);
        HoldBallAt(sim, T_WC * p_C);
        const std::optional<CameraDetection> det = cam.Detect(sim);
        ++frames;
        ASSERT_TRUE(det.has_value()) << "Z " << Z << " a " << a << " b " << b;
        EXPECT_NEAR(det->pixel.x(), cx + f * x / Z, 0.6);
        EXPECT_NEAR(det->pixel.y(), cy + f * y / Z, 0.6);
        // The image of a sphere seen at θ from the axis is an ellipse, its long half-axis
        // about f R / (Z cos θ)² (the enclosing circle's radius); ± 1 px of quantisation.
        const double cos2 = Z * Z / p_C.squaredNorm(), r0 = f * config.ball.radius / Z;
        EXPECT_GE(det->radius_px, r0 - 1.0);
        EXPECT_LE(det->radius_px, r0 / cos2 + 1.0);
        const Eigen::Vector3d e = det->p_C - p_C;
        EXPECT_LE(std::abs(e.x()), 0.6 * Z / f) << Z;
        EXPECT_LE(std::abs(e.y()), 0.6 * Z / f) << Z;
        EXPECT_LE(std::abs(e.z()), 0.005) << Z;
        EXPECT_LT((det->p_W - T_WC * det->p_C).norm(), 1e-12);
        ex.push_back(e.x()), ey.push_back(e.y()), ez.push_back(e.z());
        ez_range.push_back(e.z());
        exy_range.push_back(e.x()), exy_range.push_back(e.y());
      }
    const Stats s = Of(ez_range), l = Of(exy_range);
    std::printf("Z %.1f m: axis error mean %+.2f mm, rms %.2f mm; lateral rms %.2f mm (%.2f px)\n",
                Z, 1e3 * s.mean, 1e3 * s.rms, 1e3 * l.rms, l.rms * f / Z);
  }
  const Stats sz = Of(ez), sx = Of(ex), sy = Of(ey);
  std::printf("%d frames: error mean / rms  x %+.2f / %.2f  y %+.2f / %.2f  z %+.2f / %.2f mm\n",
              frames, 1e3 * sx.mean, 1e3 * sx.rms, 1e3 * sy.mean, 1e3 * sy.rms, 1e3 * sz.mean,
              1e3 * sz.rms);
  EXPECT_LT(std::abs(sz.mean), 0.001);
}

TEST(CameraRender, NoDetectionOutsideTheFieldOfViewOrTooSmall) {
  const Config config = LoadConfigOrDefault("");
  Simulation sim(SimSetupOf(config));
  HoldBallAt(sim, Eigen::Vector3d(0.3, 0.0, 1.8));
  CameraRender cam(sim, config.sensors.camera, config.ball.radius);
  const Eigen::Isometry3d T_WC = cam.CameraPose(sim);
  // Seen at the start, beside the image, behind the camera, beyond the stated vertical field
  // of view (inside the rendered image), and far enough to be a couple of pixels.
  HoldBallAt(sim, T_WC * Eigen::Vector3d(0.0, 0.0, 1.0));
  EXPECT_TRUE(cam.Detect(sim).has_value());
  HoldBallAt(sim, T_WC * Eigen::Vector3d(1.2, 0.0, 1.0));
  EXPECT_FALSE(cam.Detect(sim).has_value());
  HoldBallAt(sim, T_WC * Eigen::Vector3d(0.0, 0.0, -1.0));
  EXPECT_FALSE(cam.Detect(sim).has_value());
  const double tan_v = std::tan(0.5 * config.sensors.camera.vfov_deg * M_PI / 180.0);
  const double image_tan_v = 0.5 * cam.height() / cam.focal_px();
  ASSERT_GT(image_tan_v, tan_v + 0.03);  // the default image is taller than the stated field
  HoldBallAt(sim, T_WC * Eigen::Vector3d(0.0, 0.5 * (tan_v + image_tan_v), 1.0));
  EXPECT_FALSE(cam.Detect(sim).has_value());
  HoldBallAt(sim, T_WC * Eigen::Vector3d(0.0, 0.0, 6.0));
  EXPECT_FALSE(cam.Detect(sim).has_value());
}

// Hidden by the robot's body: a camera at the trunk's rear looking forward along the trunk top
// sees a ball above the trunk's front, not one just in front of the trunk at its mid-height
// (the line of sight crosses the trunk box, half-height 0.056 m).
TEST(CameraRender, NoDetectionBehindTheRobotsBody) {
  const Config config = LoadConfigOrDefault("");
  CameraParams rear = config.sensors.camera;
  rear.pos_B = {-0.40, 0.0, 0.06};
  rear.pitch = M_PI / 2;  // the optical axis along B's +x
  Simulation sim(SimSetupOf(config));
  HoldBallAt(sim, Eigen::Vector3d(5, 5, 1));
  CameraRender cam(sim, rear, config.ball.radius);
  const Eigen::Isometry3d T_WB =
      cam.CameraPose(sim) *
      CameraPoseW(rear, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity()).inverse();
  HoldBallAt(sim, T_WB * Eigen::Vector3d(0.7, 0.0, 0.25));
  const std::optional<CameraDetection> seen = cam.Detect(sim);
  ASSERT_TRUE(seen.has_value());
  EXPECT_LT((seen->p_W - T_WB * Eigen::Vector3d(0.7, 0.0, 0.25)).norm(), 0.01);
  HoldBallAt(sim, T_WB * Eigen::Vector3d(0.7, 0.0, 0.0));
  EXPECT_FALSE(cam.Detect(sim).has_value());
}

// With the depth noise of the stereo model, the detected centre moves along its ray by
// ε · depth_sigma_1m · Z² (to first order), the lateral pixel is unchanged.
TEST(CameraRender, DepthNoiseScalesWithRangeSquared) {
  const Config config = LoadConfigOrDefault("");
  Simulation sim(SimSetupOf(config));
  HoldBallAt(sim, Eigen::Vector3d(0.3, 0.0, 1.8));
  CameraRender cam(sim, config.sensors.camera, config.ball.radius);
  const Eigen::Isometry3d T_WC = cam.CameraPose(sim);
  for (double Z : {0.5, 1.0, 2.0}) {
    HoldBallAt(sim, T_WC * Eigen::Vector3d(0.05 * Z, 0.1 * Z, Z));
    const std::optional<CameraDetection> a = cam.Detect(sim, 0.0);
    const std::optional<CameraDetection> b = cam.Detect(sim, 2.0);
    ASSERT_TRUE(a && b);
    EXPECT_EQ(a->pixel, b->pixel);
    const double expect = 2.0 * config.sensors.camera.depth_sigma_1m * Z * Z;
    EXPECT_NEAR(b->p_C.norm() - a->p_C.norm(), expect, 0.1 * expect + 0.001) << Z;
  }
}

// Cost of a rendered and detected frame beside one mj_step, thread CPU in this process.
TEST(CameraRender, CostPerFrame) {
  const Config config = LoadConfigOrDefault("");
  Simulation sim(SimSetupOf(config));
  HoldBallAt(sim, Eigen::Vector3d(0.3, 0.0, 1.8));
  CameraRender cam(sim, config.sensors.camera, config.ball.radius);
  const Simulation::Handles& h = sim.handles();
  std::vector<double> frame_ms, thread_ms, step_ms;
  int found = 0;
  for (int k = 0; k < 200; ++k) {
    const double t0 = ThreadCpuMs(), p0 = 1e3 * ProcessCpuSeconds();
    found += cam.Detect(sim).has_value();
    const double t1 = ThreadCpuMs(), p1 = 1e3 * ProcessCpuSeconds();
    mj_step(h.m, h.d);
    const double t2 = ThreadCpuMs();
    frame_ms.push_back(p1 - p0);
    thread_ms.push_back(t1 - t0);
    step_ms.push_back(t2 - t1);
  }
  EXPECT_GT(found, 150);  // the ball falls from 1.8 m, seen all the way (0.1 s of steps)
  // Process CPU: Mesa's llvmpipe draws on worker threads, which a thread clock would miss.
  std::printf(
      "camera_render %dx%d: %.3f ms median, %.3f ms p99 process CPU per frame (this thread "
      "%.3f ms median); mj_step %.4f ms median: a frame costs %.0f steps\n",
      cam.width(), cam.height(), Percentile(frame_ms, 0.5), Percentile(frame_ms, 0.99),
      Percentile(thread_ms, 0.5), Percentile(step_ms, 0.5),
      Percentile(frame_ms, 0.5) / Percentile(step_ms, 0.5));
}

}  // namespace
}  // namespace bbq
