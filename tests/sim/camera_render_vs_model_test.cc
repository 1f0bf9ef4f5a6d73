// ball.sensor = camera_render against the `camera` model (sim/ball_sensor.h) on the same throws:
// balls dropped from rest over the standing robot from the paper's box (x 0–0.5 m, z 1.5–2.0 m;
// y ±0.1 m), frame by frame. The Simulation runs camera_render; a detector wrapped around the
// one it installs (RenderedCameraDetector) also hands each frame (the same capture: time, true
// ball, camera pose) to the camera model, so both see the same frames of the same throws.
// Errors in the camera frame C, binned by the true depth Z; the model's outliers (it flags
// them) are left out of its statistics; the render adds none (its gross errors would count).
//
// Frames while the ball is still held are left out (the same still image frame after frame
// would count one deterministic render error many times).
//
// Measured (10 throws, seeds 1..10, Release build, 2026-12-16, camera at its default pose
// 0.1 m, 0.15 rad): 284 frames in view after the release; the render found 280, the model 270
// (1 outlier). Per-axis σ in C, render | model:
//   Z 0.2–0.8 m (n 73 | 72):   x 0.58 | 0.89, y 0.86 | 0.68, z 1.59 | 1.56 mm
//   Z 0.8–1.1 m (n 72 | 68):   x 1.17 | 1.25, y 1.17 | 1.27, z 3.65 | 4.04 mm
//   Z 1.1–2.0 m (n 133 | 126): x 1.70 | 2.02, y 1.63 | 1.84, z 7.65 | 7.76 mm
// i.e. ratios 0.65–0.94 in x (the render's pixel quantisation at 160 px, below the model's
// 0.5 px at 640 px), 0.89–1.26 in y (the render's depth error moves its point along the line of
// sight, part of it shows in y off the axis; the model's axes are independent), 0.90–1.02 in z.
// Means: the model's within 3 standard errors of 0; the render's too but for y at 1.1–2.0 m,
// −0.45 mm (3.2 SE; 0.03 px: its deterministic sub-pixel error, which the + 0.3 mm allows).
// Checks: per bin and axis, σ_render / σ_model within [1/2, 2]; every mean within 3 standard
// errors of 0 (render: + 0.3 mm, its deterministic sub-pixel error); the render finds ≥ 97 %
// of the frames whose ball is in the field of view (its misses are its own: the image's
// border, a blob too small), the model its 1 − miss_rate.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <vector>

#include "bbq/control/stand.h"
#include "bbq/sim/ball_sensor.h"
#include "bbq/sim/camera_render.h"
#include "bbq/sim/randomize.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq {
namespace {

struct Sample {
  double Z;             // m, true depth
  Eigen::Vector3d e_C;  // m, detection − truth in C
};

struct AxisStats {
  int n = 0;
  Eigen::Vector3d mean = Eigen::Vector3d::Zero(), sigma = Eigen::Vector3d::Zero();
};

AxisStats Of(const std::vector<Sample>& s, double z0, double z1) {
  AxisStats a;
  for (const Sample& x : s)
    if (x.Z >= z0 && x.Z < z1) a.mean += x.e_C, ++a.n;
  if (a.n < 2) return a;
  a.mean /= a.n;
  for (const Sample& x : s)
    if (x.Z >= z0 && x.Z < z1) a.sigma += (x.e_C - a.mean).cwiseAbs2();
  a.sigma = (a.sigma / (a.n - 1)).cwiseSqrt();
  return a;
}

TEST(CameraRenderVsModel, SameThrowsSameErrorStatistics) {
  Config config = LoadConfigOrDefault("");
  config.ball.sensor = "camera_render";
  const CameraParams& cam = config.sensors.camera;
  std::vector<Sample> render, model;
  int in_view = 0, render_found = 0, model_found = 0, model_outliers = 0;
  constexpr int kThrows = 10;
  constexpr double kRelease = 0.05;  // s
  for (int i = 0; i < kThrows; ++i) {
    config.sim.seed = 1 + i;
    const SimSetup setup = SimSetupOf(config);
    Simulation sim(setup);
    BallSensorModel camera_model(setup, "camera");
    Simulation::CameraDetector rendered = RenderedCameraDetector(setup);
    sim.SetCameraDetector([&](const Simulation::CameraFrame& f) {
      const Eigen::Vector3d p_C = f.T_WC.inverse() * f.ball_W;
      const bool seen = f.visible && CameraSees(cam, p_C) && p_C.z() >= cam.min_range;
      std::optional<BallMeasurement> r = rendered(f);
      SensorCapture c;
      c.frame = f.frame;
      c.t_capture = f.t_capture;
      c.ball_W = f.ball_W;
      c.T_WC = f.T_WC;
      c.visible = f.visible;
      c.occluded = false;  // over the standing robot: no body on the line of sight
      bool outlier = false;
      const std::optional<BallMeasurement> m = camera_model.Measure(c, nullptr, &outlier);
      if (f.t_capture < kRelease) return r;  // held still: the same error frame after frame
      in_view += seen;
      EXPECT_TRUE(seen || !r) << "t " << f.t_capture;  // the render sees no more than the FOV
      if (r) {
        ++render_found;
        render.push_back({p_C.z(), f.T_WC.inverse() * r->p_W - p_C});
      }
      if (m) {
        ++model_found;
        model_outliers += outlier;
        if (!outlier) model.push_back({p_C.z(), f.T_WC.inverse() * m->p_W - p_C});
      }
      return r;
    });
    BallRelease release;
    release.time = kRelease;
    release.p_W = Eigen::Vector3d(0.5 * EpisodeUniform(config.sim.seed, "test.throw", 0),
                                  0.2 * EpisodeUniform(config.sim.seed, "test.throw", 1) - 0.1,
                                  1.5 + 0.5 * EpisodeUniform(config.sim.seed, "test.throw", 2));
    sim.Reset(release);
    StandController stand(config.control.stand, config.robot, config.world);
    ControllerRef<StandController> ctl(stand);
    // The fall to the trunk top (≤ 0.6 s from 2 m).
    while (sim.time() < kRelease + 0.65) {
      const TickInfo info = sim.Tick(ctl);
      if (info.ball_robot_contact) break;
    }
  }
  std::printf("%d frames in view: render found %d, model %d (%d outliers)\n", in_view, render_found,
              model_found, model_outliers);
  EXPECT_GE(render_found, 0.97 * in_view);
  EXPECT_NEAR(model_found, (1.0 - cam.miss_rate) * in_view, 4.0 * std::sqrt(in_view * 0.05) + 1);
  const double bins[] = {0.2, 0.8, 1.1, 2.0};
  for (int b = 0; b + 1 < 4; ++b) {
    const AxisStats r = Of(render, bins[b], bins[b + 1]), m = Of(model, bins[b], bins[b + 1]);
    std::printf(
        "Z %.1f-%.1f m: render n %3d mean %+5.2f %+5.2f %+5.2f sigma %5.2f %5.2f %5.2f mm | "
        "model n %3d mean %+5.2f %+5.2f %+5.2f sigma %5.2f %5.2f %5.2f mm\n",
        bins[b], bins[b + 1], r.n, 1e3 * r.mean.x(), 1e3 * r.mean.y(), 1e3 * r.mean.z(),
        1e3 * r.sigma.x(), 1e3 * r.sigma.y(), 1e3 * r.sigma.z(), m.n, 1e3 * m.mean.x(),
        1e3 * m.mean.y(), 1e3 * m.mean.z(), 1e3 * m.sigma.x(), 1e3 * m.sigma.y(),
        1e3 * m.sigma.z());
    if (r.n < 10 || m.n < 10) continue;
    for (int a = 0; a < 3; ++a) {
      const double ratio = r.sigma[a] / m.sigma[a];
      EXPECT_GE(ratio, 0.5) << "bin " << b << " axis " << a;
      EXPECT_LE(ratio, 2.0) << "bin " << b << " axis " << a;
      EXPECT_LE(std::abs(r.mean[a]), 3.0 * r.sigma[a] / std::sqrt(r.n) + 3e-4)
          << "bin " << b << " axis " << a;
      EXPECT_LE(std::abs(m.mean[a]), 3.0 * m.sigma[a] / std::sqrt(m.n))
          << "bin " << b << " axis " << a;
    }
  }
}

}  // namespace
}  // namespace bbq
