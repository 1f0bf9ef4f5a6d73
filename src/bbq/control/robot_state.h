// The interface between controllers and whatever runs them (the MuJoCo harness in sim/, or
// real hardware). Controllers read a RobotState and write a JointCommand; nothing else.
//
// Conventions (DESIGN.md §2): world W has x forward, y left, z up, ground at z = 0. The base
// frame B is the trunk frame of the URDF (origin at the trunk link origin, x forward).
// Legs are ordered FR, FL, RR, RL (Unitree order); each leg's joints hip (abduction, about
// body x), thigh (about y), calf (about y). Index of joint j of leg i: 3 * i + j.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "bbq/estimate/ball_measurement.h"
#include "bbq/model/centroidal.h"

namespace bbq {

inline constexpr int kNumLegs = 4;
inline constexpr int kNumJoints = 12;
enum LegIndex : int { kFR = 0, kFL = 1, kRR = 2, kRL = 3 };
inline constexpr std::array<const char*, kNumLegs> kLegNames = {"FR", "FL", "RR", "RL"};
inline constexpr std::array<const char*, 3> kJointNames = {"hip", "thigh", "calf"};

using Vector12d = Eigen::Matrix<double, 12, 1>;

struct RobotState {
  double t = 0.0;                                   // s, time of the measurement
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();   // m, base position in W
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  // base orientation (B to W)
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();   // m/s, base linear velocity in W
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();    // rad/s, base angular velocity in B
  Vector12d q = Vector12d::Zero();                  // rad, joint positions
  Vector12d dq = Vector12d::Zero();                 // rad/s, joint velocities
  std::array<bool, kNumLegs> contact = {false, false, false, false};  // foot touches ground

  // Whole-body (centroidal) state, all in W: the robot's CoM, its velocity, the angular
  // momentum about the CoM and the locked (composite) inertia about the CoM. A function of the
  // fields above through the robot's rigid-body model, i.e. the state estimator's job, once per
  // tick: FillCentroidal below (model/centroidal.h), which sim/ calls on the measured base and
  // joint state and a hardware driver would call on the encoder and IMU readings. In flight
  // c̈ = g and L̇ = 0; with the legs still relative to the trunk, ω = Ic⁻¹ L.
  bool has_centroidal = false;                      // the four fields below are filled
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();  // m
  Eigen::Vector3d vcom_W = Eigen::Vector3d::Zero(); // m/s
  Eigen::Vector3d L_W = Eigen::Vector3d::Zero();    // kg m^2/s
  Eigen::Matrix3d Ic_W = Eigen::Matrix3d::Identity();  // kg m^2

  // Ball detections that reached the controller since the previous tick (t_arrival in
  // (t − control_dt, t]), in order of arrival; empty with ball.sensor = perfect (the releaser
  // hands the ball's state over instead). At most kMaxBallMeasurements per tick (a 1 kHz loop
  // and sensors of at most 1 kHz give 1; more are dropped, oldest first kept).
  static constexpr int kMaxBallMeasurements = 4;
  std::array<BallMeasurement, kMaxBallMeasurements> ball{};
  int num_ball = 0;
};

// Fills the centroidal fields of `s` (has_centroidal true) from its base and joint state
// through `model` (model/centroidal.h). Allocates nothing.
inline void FillCentroidal(const CentroidalModel& model, RobotState* s) {
  BaseJointState x;
  x.p_WB = s->p_WB;
  x.q_WB = s->q_WB;
  x.v_WB = s->v_WB;
  x.w_B = s->w_B;
  x.q = s->q;
  x.dq = s->dq;
  const CentroidalState c = model.Compute(x);
  s->com_W = c.com_W;
  s->vcom_W = c.vcom_W;
  s->L_W = c.L_W;
  s->Ic_W = c.Ic_W;
  s->has_centroidal = true;
}

// What a controller outputs for one control tick: joint torques (N m), applied as is.
// The commanded ground reaction forces (N, in W, ground on robot) are reported for logging;
// zero when the active controller does not use them.
struct JointCommand {
  Vector12d tau = Vector12d::Zero();
  std::array<Eigen::Vector3d, kNumLegs> grf_W = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(),
                                                 Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
};

}  // namespace bbq
