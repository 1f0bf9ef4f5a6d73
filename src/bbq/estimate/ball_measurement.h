// What a ball sensor gives the robot: one detection of the ball's centre, stamped with the time
// the image (or motion-capture frame) was taken and the time it reached the controller. The
// controllers and the estimator see only these, never the ball's true state (issue #11).
//
// Frames: W (DESIGN.md §2: x forward, y left, z up). Times: the RobotState clock, s.
#pragma once

#include <Eigen/Core>

namespace bbq {

struct BallMeasurement {
  double t_capture = 0.0;  // s, when the ball was where p_W says (the frame's exposure)
  double t_arrival = 0.0;  // s, when the controller receives it (t_capture + the sensor latency)
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  // m, measured ball centre
  // m², the sensor model's own covariance of p_W for this detection (e.g. the camera's depth
  // variance grows with range): what the estimator uses as its measurement noise R. An outlier
  // carries the covariance of a good detection: the estimator must gate it.
  Eigen::Matrix3d cov_W = Eigen::Matrix3d::Identity() * 1e-6;
};

}  // namespace bbq
