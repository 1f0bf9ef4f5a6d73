#include "bbq/sim/ball_sensor.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "bbq/sim/randomize.h"

namespace bbq {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kModelWidthPx = 640.0;  // px, the width pixel_sigma is stated at

// A standard normal number: Box-Muller on the draws 2i and 2i + 1 of the stream.
double Normal(uint64_t seed, std::string_view stream, uint64_t i) {
  const double u1 = 1.0 - EpisodeUniform(seed, stream, 2 * i);  // (0, 1]
  const double u2 = EpisodeUniform(seed, stream, 2 * i + 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

Eigen::Matrix3d CameraRotationB(const CameraParams& p) {
  Eigen::Matrix3d R_up;  // columns: C's x, y, z in B (x_C = −y_B, y_C = +x_B, z_C = +z_B)
  R_up << 0, 1, 0, -1, 0, 0, 0, 0, 1;
  return Eigen::AngleAxisd(p.pitch, Eigen::Vector3d::UnitY()).toRotationMatrix() * R_up;
}

Eigen::Isometry3d CameraPoseW(const CameraParams& p, const Eigen::Vector3d& p_WB,
                              const Eigen::Quaterniond& q_WB) {
  const Eigen::Matrix3d R_WB = q_WB.normalized().toRotationMatrix();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = R_WB * CameraRotationB(p);
  T.translation() = p_WB + R_WB * Eigen::Vector3d(p.pos_B[0], p.pos_B[1], p.pos_B[2]);
  return T;
}

double CameraFocalPx(const CameraParams& p) {
  return 0.5 * kModelWidthPx / std::tan(0.5 * p.hfov_deg * kDeg);
}

Eigen::Vector3d CameraSigmas(const CameraParams& p, double Z) {
  const double lateral = p.pixel_sigma * Z / CameraFocalPx(p);
  return Eigen::Vector3d(lateral, lateral, p.depth_sigma_1m * Z * Z);
}

Eigen::Matrix3d CameraCovarianceW(const CameraParams& p, const Eigen::Isometry3d& T_WC,
                                  const Eigen::Vector3d& p_W) {
  const double Z = std::max((T_WC.inverse() * p_W).z(), p.min_range);
  const Eigen::Vector3d s = CameraSigmas(p, Z);
  const Eigen::Matrix3d R = T_WC.linear();
  return R * s.cwiseProduct(s).asDiagonal() * R.transpose();
}

bool CameraSees(const CameraParams& p, const Eigen::Vector3d& c) {
  if (!(c.z() > 0.0)) return false;
  return std::abs(std::atan2(c.x(), c.z())) <= 0.5 * p.hfov_deg * kDeg &&
         std::abs(std::atan2(c.y(), c.z())) <= 0.5 * p.vfov_deg * kDeg;
}

BallSensorModel::BallSensorModel(const SimSetup& setup, const std::string& kind)
    : camera_(kind != "mocap"),
      cam_(setup.sensors.camera),
      mocap_(setup.sensors.mocap),
      seed_(static_cast<uint64_t>(setup.sim.seed)) {
  if (kind != "mocap" && kind != "camera" && kind != "camera_render")
    throw std::invalid_argument("BallSensorModel: no sensor model '" + kind + "'");
  rate_hz_ = camera_ ? cam_.rate_hz : mocap_.rate_hz;
  latency_s_ = 1e-3 * (camera_ ? cam_.latency_ms : mocap_.latency_ms);
}

void BallSensorModel::Reset() {
  dropout_left_ = 0;
  last_frame_ = -1;
}

std::optional<BallMeasurement> BallSensorModel::Measure(const SensorCapture& c, NoDetection* why,
                                                        bool* outlier) {
  bool is_outlier = false;
  if (why) *why = NoDetection::kNone;
  if (outlier) *outlier = false;
  auto none = [&](NoDetection w) -> std::optional<BallMeasurement> {
    if (why) *why = w;
    return std::nullopt;
  };
  const uint64_t k = static_cast<uint64_t>(c.frame);
  BallMeasurement m;
  m.t_capture = c.t_capture;
  m.t_arrival = c.t_capture + latency_s_;
  if (!camera_) {
    if (c.frame <= last_frame_)
      throw std::logic_error("BallSensorModel: mocap frames must be given in order");
    // The dropout chain runs over every frame (seen or not): frame f starts a run with its own
    // draws, so the runs do not depend on what was visible.
    bool lost = false;
    for (long f = last_frame_ + 1; f <= c.frame; ++f) {
      lost = dropout_left_ > 0;
      if (lost) {
        --dropout_left_;
        continue;
      }
      const uint64_t uf = static_cast<uint64_t>(f);
      if (EpisodeUniform(seed_, "mocap.dropout", uf) >= mocap_.dropout) continue;
      // Geometric length on {1, 2, ...} with mean dropout_run: P(L > n) = (1 − 1/run)^n.
      long len = 1;
      if (mocap_.dropout_run > 1.0) {
        const double u = 1.0 - EpisodeUniform(seed_, "mocap.dropout_run", uf);  // (0, 1]
        len +=
            static_cast<long>(std::floor(std::log(u) / std::log(1.0 - 1.0 / mocap_.dropout_run)));
      }
      dropout_left_ = len - 1;  // this frame is the run's first
      lost = true;
    }
    last_frame_ = c.frame;
    if (lost) return none(NoDetection::kDropout);
    if (!c.visible) return none(NoDetection::kHidden);
    for (int a = 0; a < 3; ++a)
      m.p_W[a] = c.ball_W[a] + mocap_.sigma * Normal(seed_, "mocap.noise", 3 * k + a);
    m.cov_W = Eigen::Matrix3d::Identity() * mocap_.sigma * mocap_.sigma;
    return m;
  }
  if (!c.visible) return none(NoDetection::kHidden);
  const Eigen::Vector3d p_C = c.T_WC.inverse() * c.ball_W;
  if (!CameraSees(cam_, p_C)) return none(NoDetection::kOutsideView);
  if (p_C.z() < cam_.min_range) return none(NoDetection::kTooNear);
  if (c.occluded) return none(NoDetection::kOccluded);
  if (EpisodeUniform(seed_, "camera.miss", k) < cam_.miss_rate) return none(NoDetection::kMissed);
  if (EpisodeUniform(seed_, "camera.outlier", k) < cam_.outlier_rate) {
    Eigen::Vector3d dir(Normal(seed_, "camera.outlier_dir", 3 * k),
                        Normal(seed_, "camera.outlier_dir", 3 * k + 1),
                        Normal(seed_, "camera.outlier_dir", 3 * k + 2));
    if (dir.norm() < 1e-12) dir = Eigen::Vector3d::UnitX();
    const double r = cam_.outlier_range * std::cbrt(EpisodeUniform(seed_, "camera.outlier_r", k));
    m.p_W = c.ball_W + r * dir.normalized();
    is_outlier = true;
  } else {
    const Eigen::Vector3d s = CameraSigmas(cam_, p_C.z());
    Eigen::Vector3d q = p_C;
    for (int a = 0; a < 3; ++a) q[a] += s[a] * Normal(seed_, "camera.noise", 3 * k + a);
    m.p_W = c.T_WC * q;
  }
  m.cov_W = CameraCovarianceW(cam_, c.T_WC, m.p_W);
  if (outlier) *outlier = is_outlier;
  return m;
}

}  // namespace bbq
