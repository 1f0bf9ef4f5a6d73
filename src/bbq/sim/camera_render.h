// The robot's ball camera rendered (ball.sensor: camera_render): MuJoCo draws the scene from
// the camera on the trunk (sim/sensor_params.h's CameraParams: pose, field of view, image size)
// into an offscreen buffer (OSMesa, sim/offscreen_gl.h), RGB and depth, and OpenCV finds the
// ball in it. What the camera model (`camera`) states as statistics, this measures from an
// image: its misses are its own (outside the image, hidden by a robot body, too few pixels).
//
// Camera. Frame C as in sensor_params.h (OpenCV's: z optical axis, x right, y down), pose
// T_WC = T_WB(now) · (pos_B, R_BC = Ry(pitch) · R_up) (sim/ball_sensor.h's CameraPoseW). A
// pinhole with square pixels:
//   f = (width / 2) / tan(hfov / 2) px, principal point c = ((width − 1) / 2, (height − 1) / 2)
//   (pixel centres at integers), pixel (u, v) = c + f (x / z, y / z);
// the image is width × height pixels (its vertical field of view is 2 atan(height / 2 / f),
// which may differ from vfov_deg), and a detection counts only inside both stated fields of
// view (CameraSees: |x / z| ≤ tan(hfov / 2), |y / z| ≤ tan(vfov / 2)) and at z ≥ min_range, as
// the model's.
// MuJoCo's GL camera (looking along its −z, y up) is placed at the same pose each frame:
// forward = C's z, up = C's −y; near and far planes are the model's (vis.map.znear, zfar times
// stat.extent).
//
// Detection, per frame:
//   1. colour: HSV threshold on the ball's colour (models/aliengo/scene.xml: a tennis-ball
//      yellow-green, rgba 0.85 0.95 0.2: hue 68°); shading leaves the hue, the grey floor and
//      trunk, the black legs and the blue-white sky are outside it;
//   2. the largest 8-connected blob of those pixels; none, or fewer than min_pixels, or
//      touching the image border (cut off: its centre would be biased): no detection;
//   3. its centre: the blob's pixel centroid (moments); its radius: minEnclosingCircle of the
//      blob's contour + 0.5 px (contour points are pixel centres);
//   4. range: MuJoCo's depth buffer d ∈ [0, 1] made metric, z = n f / (f − d (f − n)) (the
//      perspective depth of GL with near n, far f), plus the depth noise of the stereo model
//      (below); for every blob pixel within inner_fraction of the radius, the ray distance t
//      to the sphere's surface gives the distance D of the centre along the centre's ray,
//      exactly for a sphere of the ball's radius R seen along a ray at angle θ from the centre
//      ray: D = t cos θ + sqrt(R² − t² sin² θ); D is the median over those pixels;
//   5. p_C = D · (unit ray through the centroid), p_W = T_WC p_C.
// Depth noise (a stereo camera's, the model's σ_Z = depth_sigma_1m · Z²): the caller passes a
// standard normal draw ε per frame and every depth pixel gets z → z + ε · depth_sigma_1m · z².
// One draw per frame, common to the ball's pixels: a stereo matcher's error is correlated over
// its matching window (7 × 7 px at 640 px wide, i.e. ~2 px here), which covers most of the
// ball's 3–10 px image at 1–2 m, so the fitted ball's depth carries the window's error
// (the model's σ is that of the fitted ball). The lateral error is what the image gives:
// quantisation of a few-pixel disc at the configured resolution, no added pixel noise.
//
// Cost: one render of width × height (software GL), a pixel read-back and the detection; the
// context, scene and buffers are made once (the constructor) and reused every frame.
#pragma once

#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "bbq/sim/sensor_params.h"
#include "bbq/sim/simulation.h"

namespace bbq {

struct CameraDetection {
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();    // m, ball centre in W
  Eigen::Vector3d p_C = Eigen::Vector3d::Zero();    // m, ball centre in C
  Eigen::Vector2d pixel = Eigen::Vector2d::Zero();  // px, centre (u right, v down)
  double radius_px = 0.0;                           // px
  int pixels = 0;                                   // -, pixels of the ball's blob
};

// The detector's own settings (not in the config: they describe the image processing, which
// the camera's config does not).
struct CameraRenderOptions {
  int hue_min = 25, hue_max = 45;  // OpenCV hue (0–180, degrees / 2): the ball's 68° ± 18°
  int sat_min = 110;               // 0–255: the ball's 200 (shaded alike), the sky's < 90
  int val_min = 50;                // 0–255
  int min_pixels = 4;              // -, a smaller blob is no detection
  double inner_fraction = 0.7;     // -, depth read within this fraction of the radius
};

// ball.sensor = camera_render: the Simulation's camera detector (Simulation::SetCameraDetector;
// a Simulation with that sensor installs one itself). Each frame (Simulation::CameraFrame) of a
// visible ball (not before ReleaseMotion::visible_from: a ball still in the tosser's hand is not
// seen) is rendered at the frame's camera pose and state by a CameraRender made at the first
// frame (so nothing loads GL before; std::runtime_error then if OSMesa cannot be loaded) for
// the frame's model and config.sensors.camera, the ball radius config.ball.radius (nominal);
// the frame's depth noise ε is a standard normal from EpisodeUniform(config.sim.seed,
// "camera_render.depth", 2k and 2k + 1) for frame k (Box-Muller), a pure function of (seed,
// frame). A detection is p_W with the camera model's covariance at its detected position
// (CameraCovarianceW, sim/ball_sensor.h); no random misses or outliers are added: its misses
// are the image's (outside it, hidden, too few pixels), and the model's rate and latency stay
// (the Simulation times and stamps the frames).
Simulation::CameraDetector RenderedCameraDetector(const SimSetup& setup);

class CameraRender {
 public:
  // Makes the GL context, scene and buffers for `sim`'s model (throws std::runtime_error if
  // OSMesa cannot be loaded, or the image is larger than the scene's offscreen buffer).
  // ball_radius: m, the radius the detector assumes (the config's, nominal).
  CameraRender(const Simulation& sim, const CameraParams& camera, double ball_radius,
               const CameraRenderOptions& options = {});
  // The same for a model (state.m; state.d is not read).
  CameraRender(const Simulation::Handles& state, const CameraParams& camera, double ball_radius,
               const CameraRenderOptions& options = {});
  ~CameraRender();
  CameraRender(const CameraRender&) = delete;
  CameraRender& operator=(const CameraRender&) = delete;

  // C's pose in W now (the trunk's pose in sim's mjData: qpos, as Simulation::CameraPoseW).
  Eigen::Isometry3d CameraPose(const Simulation& sim) const;
  // Renders a state (a model and an mjData with its kinematics computed, e.g. the
  // Simulation's CameraFrame) from the camera at T_WC and detects the ball. depth_noise: the
  // frame's standard normal draw ε (0: noise-free depth).
  std::optional<CameraDetection> Detect(const Simulation::Handles& state,
                                        const Eigen::Isometry3d& T_WC, double depth_noise = 0.0);
  // The same for sim's current state, the camera at CameraPose(sim).
  std::optional<CameraDetection> Detect(const Simulation& sim, double depth_noise = 0.0);

  // The last frame (rows top to bottom): RGB, 3 bytes a pixel, and metric depth along the
  // optical axis (m, with the frame's noise), for tests and pictures.
  int width() const;
  int height() const;
  double focal_px() const;
  const std::vector<uint8_t>& rgb() const;
  const std::vector<float>& depth() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace bbq
