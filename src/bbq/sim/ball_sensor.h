// The ball sensors of the simulation (ball.sensor = mocap, camera, camera_render): the models of
// sim/sensor_params.h's header comment, applied to the true ball state. No MuJoCo here: the
// Simulation finds the occlusion (mj_ray) and hands it in.
//
// Frames. The k-th frame (k = 0, 1, ...) is due at k / rate_hz on the simulation clock; the
// Simulation captures it at the first physics step boundary at or after that time (t_capture:
// the exact time of the true state it is taken from; 200 Hz falls on the 0.5 ms step grid, 60 Hz
// is 16.5 or 17 ms apart) and delivers it t_capture + latency later: in RobotState::ball of the
// first tick whose measurement time t has t_arrival in (t − control_dt, t].
//
// Randomness: every draw of frame k is EpisodeUniform(sim.seed, "<sensor>.<name>", index from
// k) (sim/randomize.h): a pure function of (seed, frame), the same whether or not the frame is
// seen, independent of the robot's noise (std::mt19937_64 of the Simulation) and of the release.
//
// Camera (CameraParams): pose on the trunk from the TRUE trunk pose at capture time (the
// robot's own state estimate is not in the model); outside the field of view (the ball
// centre's direction beyond hfov / 2 across or vfov / 2 along the image), nearer than min_range
// (depth Z along the optical axis), or behind a robot body (the Simulation's mj_ray from the
// optical centre to the ball centre, the ball itself excluded): no detection; else missed with
// probability miss_rate; else an outlier with probability outlier_rate (uniform in the ball of
// radius outlier_range around the true centre); else the true centre plus N(0, σ²) per axis of C,
// σ_x = σ_y = pixel_sigma Z / f, σ_z = depth_sigma_1m Z², f = 320 / tan(hfov / 2) (640 px).
// Every detection carries cov_W = R_WC diag(σ²) R_WCᵀ with σ at its measured depth (an outlier
// the covariance a good detection there would have).
//
// Mocap (MocapParams): every frame, the true centre plus N(0, sigma²) per axis of W (cov_W =
// sigma² I); a frame not already lost starts a dropout with probability `dropout`, a run of
// geometric length with mean dropout_run frames (the frame itself the first): a fraction
// dropout·run / (1 − dropout + dropout·run) of the frames is lost.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <optional>

#include "bbq/estimate/ball_measurement.h"
#include "bbq/sim/sim_setup.h"

namespace bbq {

// R_BC of the camera (sensor_params.h: Ry(pitch) · R_up).
Eigen::Matrix3d CameraRotationB(const CameraParams& p);
// The camera's pose in W (T_WC: x_W = T_WC x_C) on a trunk at (p_WB, q_WB).
Eigen::Isometry3d CameraPoseW(const CameraParams& p, const Eigen::Vector3d& p_WB,
                              const Eigen::Quaterniond& q_WB);
// Focal length of the model, px at 640 px width.
double CameraFocalPx(const CameraParams& p);
// σ (m) per axis of C (x, y lateral, z depth) at depth Z (m).
Eigen::Vector3d CameraSigmas(const CameraParams& p, double Z);
// The detection covariance in W of a ball centre at p_W seen from T_WC (m²).
Eigen::Matrix3d CameraCovarianceW(const CameraParams& p, const Eigen::Isometry3d& T_WC,
                                  const Eigen::Vector3d& p_W);
// The ball centre at p_C (camera frame) is inside the field of view and beyond min_range.
bool CameraSees(const CameraParams& p, const Eigen::Vector3d& p_C);

// What the Simulation knows at a frame's capture.
struct SensorCapture {
  long frame = 0;                                          // k
  double t_capture = 0.0;                                  // s
  Eigen::Vector3d ball_W = Eigen::Vector3d::Zero();        // m, true ball centre
  Eigen::Isometry3d T_WC = Eigen::Isometry3d::Identity();  // camera pose (true trunk), camera
  bool occluded = false;  // camera: a robot body on the line of sight (mj_ray)
  bool visible = true;    // false before ReleaseMotion::visible_from (a toss in the hand)
};

// Why a frame gave no detection (for tests and statistics).
enum class NoDetection { kNone, kHidden, kOutsideView, kTooNear, kOccluded, kMissed, kDropout };

// One sensor's model: frame times and the seeded detection of each frame. Stateful only for the
// mocap dropout runs (frames must be given in order; Reset starts again).
class BallSensorModel {
 public:
  // kind: "mocap" or "camera" (camera_render uses the camera's frame times and pose).
  BallSensorModel(const SimSetup& setup, const std::string& kind);
  double rate_hz() const { return rate_hz_; }
  double latency() const { return latency_s_; }  // s
  // When frame k is due (s).
  double FrameTime(long k) const { return static_cast<double>(k) / rate_hz_; }
  void Reset();
  // The model's detection of the frame (t_capture and t_arrival stamped), or none; `why` (may
  // be null) says why not (kNone when detected). `outlier` (may be null): it is one.
  std::optional<BallMeasurement> Measure(const SensorCapture& c, NoDetection* why = nullptr,
                                         bool* outlier = nullptr);

 private:
  bool camera_ = false;
  CameraParams cam_;
  MocapParams mocap_;
  uint64_t seed_ = 0;
  double rate_hz_ = 1.0, latency_s_ = 0.0;
  long dropout_left_ = 0;  // mocap: frames still lost in the current run
  long last_frame_ = -1;
};

}  // namespace bbq
