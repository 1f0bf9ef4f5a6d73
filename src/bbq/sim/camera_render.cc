#include "bbq/sim/camera_render.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <opencv2/core.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>
#include <string>

#include "bbq/sim/ball_sensor.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/offscreen_gl.h"
#include "bbq/sim/randomize.h"

namespace bbq {

struct CameraRender::Impl {
  CameraParams camera;
  CameraRenderOptions options;
  double ball_radius = 0.0;
  int w = 0, h = 0;
  double f = 0.0, cx = 0.0, cy = 0.0;  // px
  std::unique_ptr<OffscreenGl> gl;
  mjvScene scn;
  mjvCamera cam;
  mjvOption opt;
  bool made = false;
  // Frame buffers, sized once.
  std::vector<uint8_t> raw_rgb, rgb;
  std::vector<float> raw_depth, depth;
  cv::Mat hsv, mask, labels, stats, centroids;
  std::vector<double> d_samples;
};

CameraRender::CameraRender(const Simulation& sim, const CameraParams& camera, double ball_radius,
                           const CameraRenderOptions& options)
    : CameraRender(sim.handles(), camera, ball_radius, options) {}

CameraRender::CameraRender(const Simulation::Handles& state, const CameraParams& camera,
                           double ball_radius, const CameraRenderOptions& options)
    : impl_(std::make_unique<Impl>()) {
  Impl& I = *impl_;
  const mjModel* m = state.m;
  if (camera.width > m->vis.global.offwidth || camera.height > m->vis.global.offheight)
    throw std::runtime_error("camera image " + std::to_string(camera.width) + "x" +
                             std::to_string(camera.height) +
                             " exceeds the scene's offscreen buffer");
  I.camera = camera;
  I.options = options;
  I.ball_radius = ball_radius;
  I.w = camera.width;
  I.h = camera.height;
  I.f = 0.5 * I.w / std::tan(0.5 * camera.hfov_deg * M_PI / 180.0);
  I.cx = 0.5 * (I.w - 1);
  I.cy = 0.5 * (I.h - 1);
  I.gl = std::make_unique<OffscreenGl>(m);
  mjv_defaultScene(&I.scn);
  mjv_defaultCamera(&I.cam);
  mjv_defaultOption(&I.opt);
  mjv_makeScene(m, &I.scn, 2000);
  I.made = true;
  // Software GL: shadows and reflections cost most of a frame and do not move the ball's hue.
  I.scn.flags[mjRND_SHADOW] = 0;
  I.scn.flags[mjRND_REFLECTION] = 0;
  const size_t n = static_cast<size_t>(I.w) * I.h;
  I.raw_rgb.resize(3 * n);
  I.rgb.resize(3 * n);
  I.raw_depth.resize(n);
  I.depth.resize(n);
}

CameraRender::~CameraRender() {
  Impl& I = *impl_;
  if (I.made) mjv_freeScene(&I.scn);
}

Eigen::Isometry3d CameraRender::CameraPose(const Simulation& sim) const {
  const mjData* d = sim.handles().d;  // the trunk's free joint first (as the Simulation's)
  const Eigen::Vector3d p_WB(d->qpos[0], d->qpos[1], d->qpos[2]);
  const Eigen::Quaterniond q_WB(d->qpos[3], d->qpos[4], d->qpos[5], d->qpos[6]);
  return CameraPoseW(impl_->camera, p_WB, q_WB);
}

std::optional<CameraDetection> CameraRender::Detect(const Simulation& sim, double depth_noise) {
  return Detect(sim.handles(), CameraPose(sim), depth_noise);
}

std::optional<CameraDetection> CameraRender::Detect(const Simulation::Handles& hd,
                                                    const Eigen::Isometry3d& T_WC,
                                                    double depth_noise) {
  Impl& I = *impl_;

  // Render: MuJoCo fills the scene (with any camera), then both GL eyes are put at C.
  mjv_updateScene(hd.m, hd.d, &I.opt, nullptr, &I.cam, mjCAT_ALL, &I.scn);
  const Eigen::Vector3d pos = T_WC.translation();
  const Eigen::Vector3d fwd = T_WC.linear().col(2), up = -T_WC.linear().col(1);
  const double n = hd.m->vis.map.znear * hd.m->stat.extent;
  const double far = hd.m->vis.map.zfar * hd.m->stat.extent;
  for (mjvGLCamera& g : I.scn.camera) {
    for (int k = 0; k < 3; ++k) {
      g.pos[k] = static_cast<float>(pos[k]);
      g.forward[k] = static_cast<float>(fwd[k]);
      g.up[k] = static_cast<float>(up[k]);
    }
    // Half-height of the near plane for f px at height / 2 px; MuJoCo sets the half-width
    // from the viewport's aspect, i.e. n (width / 2) / f = n tan(hfov / 2).
    g.frustum_center = 0.0f;
    g.frustum_top = static_cast<float>(n * 0.5 * I.h / I.f);
    g.frustum_bottom = -g.frustum_top;
    g.frustum_near = static_cast<float>(n);
    g.frustum_far = static_cast<float>(far);
  }
  I.gl->MakeCurrent();
  const mjrRect rect{0, 0, I.w, I.h};
  mjr_render(rect, &I.scn, I.gl->context());
  mjr_readPixels(I.raw_rgb.data(), I.raw_depth.data(), rect, I.gl->context());

  // GL rows run bottom to top; the image's top to bottom. Depth made metric (+ noise).
  const double sigma_1m = I.camera.depth_sigma_1m * depth_noise;
  const size_t row = static_cast<size_t>(I.w);
  for (int y = 0; y < I.h; ++y) {
    const size_t src = (I.h - 1 - y) * row, dst = y * row;
    std::memcpy(I.rgb.data() + 3 * dst, I.raw_rgb.data() + 3 * src, 3 * row);
    for (int x = 0; x < I.w; ++x) {
      const double db = I.raw_depth[src + x];
      const double z = n * far / (far - db * (far - n));
      I.depth[dst + x] = static_cast<float>(z + sigma_1m * z * z);
    }
  }

  // 1. colour threshold.
  const cv::Mat rgb(I.h, I.w, CV_8UC3, I.rgb.data());
  cv::cvtColor(rgb, I.hsv, cv::COLOR_RGB2HSV);
  const CameraRenderOptions& o = I.options;
  cv::inRange(I.hsv, cv::Scalar(o.hue_min, o.sat_min, o.val_min), cv::Scalar(o.hue_max, 255, 255),
              I.mask);
  // 2. the largest blob.
  const int count = cv::connectedComponentsWithStats(I.mask, I.labels, I.stats, I.centroids, 8);
  int best = 0, best_area = 0;
  for (int k = 1; k < count; ++k) {
    const int area = I.stats.at<int>(k, cv::CC_STAT_AREA);
    if (area > best_area) best = k, best_area = area;
  }
  if (best == 0 || best_area < o.min_pixels) return std::nullopt;
  const int bx = I.stats.at<int>(best, cv::CC_STAT_LEFT),
            by = I.stats.at<int>(best, cv::CC_STAT_TOP);
  const int bw = I.stats.at<int>(best, cv::CC_STAT_WIDTH);
  const int bh = I.stats.at<int>(best, cv::CC_STAT_HEIGHT);
  if (bx == 0 || by == 0 || bx + bw == I.w || by + bh == I.h) return std::nullopt;
  // 3. centre and radius.
  CameraDetection det;
  det.pixels = best_area;
  det.pixel = Eigen::Vector2d(I.centroids.at<double>(best, 0), I.centroids.at<double>(best, 1));
  const cv::Rect box(bx, by, bw, bh);
  const cv::Mat blob = I.labels(box) == best;
  std::vector<std::vector<cv::Point>> contours;
  cv::findContours(blob, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
  if (contours.empty()) return std::nullopt;
  size_t biggest = 0;
  for (size_t k = 1; k < contours.size(); ++k)
    if (contours[k].size() > contours[biggest].size()) biggest = k;
  cv::Point2f circle_centre;
  float circle_radius = 0.0f;
  cv::minEnclosingCircle(contours[biggest], circle_centre, circle_radius);
  det.radius_px = circle_radius + 0.5;
  // 4. range of the centre along its ray, from the inner pixels' depths.
  const Eigen::Vector3d ray_c =
      Eigen::Vector3d((det.pixel.x() - I.cx) / I.f, (det.pixel.y() - I.cy) / I.f, 1.0).normalized();
  const double R = I.ball_radius;
  const double r_in = o.inner_fraction * det.radius_px;
  auto sample = [&](double limit) {
    I.d_samples.clear();
    for (int y = by; y < by + bh; ++y)
      for (int x = bx; x < bx + bw; ++x) {
        if (I.labels.at<int>(y, x) != best) continue;
        if (std::hypot(x - det.pixel.x(), y - det.pixel.y()) > limit) continue;
        const Eigen::Vector3d ray((x - I.cx) / I.f, (y - I.cy) / I.f, 1.0);
        const double t = I.depth[static_cast<size_t>(y) * I.w + x] * ray.norm();
        const double c = std::clamp(ray.normalized().dot(ray_c), -1.0, 1.0);
        const double s2 = 1.0 - c * c;
        const double disc = R * R - t * t * s2;
        if (disc < 0.0) continue;  // the pixel's ray misses a sphere of radius R about the ray
        I.d_samples.push_back(t * c + std::sqrt(disc));
      }
  };
  sample(r_in);
  if (I.d_samples.empty()) sample(det.radius_px + 1.0);
  if (I.d_samples.empty()) return std::nullopt;
  auto mid = I.d_samples.begin() + I.d_samples.size() / 2;
  std::nth_element(I.d_samples.begin(), mid, I.d_samples.end());
  double D = *mid;
  if (I.d_samples.size() % 2 == 0) {
    const double below = *std::max_element(I.d_samples.begin(), mid);
    D = 0.5 * (D + below);
  }
  // 5. the centre, gated by the stated field of view and range.
  det.p_C = D * ray_c;
  if (det.p_C.z() < I.camera.min_range || !CameraSees(I.camera, det.p_C)) return std::nullopt;
  det.p_W = T_WC * det.p_C;
  return det;
}

Simulation::CameraDetector RenderedCameraDetector(const SimSetup& setup) {
  struct State {
    CameraParams camera;
    double ball_radius = 0.0;
    uint64_t seed = 0;
    std::unique_ptr<CameraRender> render;  // made at the first frame
  };
  auto st = std::make_shared<State>();
  st->camera = setup.sensors.camera;
  st->ball_radius = setup.ball.radius;
  st->seed = static_cast<uint64_t>(setup.sim.seed);
  return [st](const Simulation::CameraFrame& f) -> std::optional<BallMeasurement> {
    if (!f.visible) return std::nullopt;
    if (!st->render)
      st->render = std::make_unique<CameraRender>(*f.state, st->camera, st->ball_radius);
    const uint64_t k = static_cast<uint64_t>(f.frame);
    const double u1 = 1.0 - EpisodeUniform(st->seed, "camera_render.depth", 2 * k);  // (0, 1]
    const double u2 = EpisodeUniform(st->seed, "camera_render.depth", 2 * k + 1);
    const double eps = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
    const std::optional<CameraDetection> det = st->render->Detect(*f.state, f.T_WC, eps);
    if (!det) return std::nullopt;
    BallMeasurement m;
    m.t_capture = f.t_capture;
    m.p_W = det->p_W;
    m.cov_W = CameraCovarianceW(st->camera, f.T_WC, det->p_W);
    return m;
  };
}

int CameraRender::width() const {
  return impl_->w;
}
int CameraRender::height() const {
  return impl_->h;
}
double CameraRender::focal_px() const {
  return impl_->f;
}
const std::vector<uint8_t>& CameraRender::rgb() const {
  return impl_->rgb;
}
const std::vector<float>& CameraRender::depth() const {
  return impl_->depth;
}

}  // namespace bbq
