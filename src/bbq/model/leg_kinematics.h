// Leg kinematics of the robot in the base (trunk) frame B, from its description (RobotParams).
//
// Conventions (DESIGN.md §2, control/robot_state.h): legs FR, FL, RR, RL; joints of a leg
// q = [q_hip, q_thigh, q_calf] (rad). B is the URDF trunk frame (x forward, y left, z up).
//
// Chain of one leg (URDF joints <leg>_hip_joint, _thigh_joint, _calf_joint, _foot_fixed):
//   p_B = p_hip + R_x(q_hip) [ (0, s_y d, 0) + R_y(q_thigh) ((0, 0, -l1) + R_y(q_calf) (0, 0, -l2))
//   ]
// with p_hip = (s_x hip_x, s_y hip_y, 0), d = thigh_offset_y, l1 = thigh_length,
// l2 = calf_length, and the side signs (s_x, s_y): FR (+, -), FL (+, +), RR (-, -), RL (-, +).
// Written out, in the hip-rotated frame H (= R_x(q_hip)^T applied to B vectors):
//   x_H = -l1 sin(q_thigh) - l2 sin(q_thigh + q_calf)
//   y_H = s_y d
//   z_H = -l1 cos(q_thigh) - l2 cos(q_thigh + q_calf)
// so q = 0 is the leg straight down, a positive thigh angle swings the foot backward (rotation
// about +y), and the calf angle is negative (knee points backward, foot folds forward under it).
// p_B is the centre of the foot sphere (radius RobotParams::foot_radius).
#pragma once

#include <Eigen/Core>

#include "bbq/model/params.h"

namespace bbq {

// Joint limits (rad) of a leg. Hip and calf are the robot's (URDF) ranges. The thigh range is
// the 2π-window in which the inverse kinematics reports its thigh angle: the window [-1.0, 3.5]
// rad (the leg swung forward ~57°, or folded back for a deep crouch or a rear-swung leg),
// narrower than 2π so the reported angle is unique, cut to the URDF's front and rear thigh
// ranges where they are narrower (a continuous thigh joint, as on Aliengo, leaves the window).
struct LegJointLimits {
  LegJointLimits() = default;
  explicit LegJointLimits(const RobotParams& robot);

  Eigen::Vector3d lower = Eigen::Vector3d::Constant(RobotParams::kUnset);
  Eigen::Vector3d upper = Eigen::Vector3d::Constant(RobotParams::kUnset);

  bool Contains(const Eigen::Vector3d& q) const {
    return (q.array() >= lower.array()).all() && (q.array() <= upper.array()).all();
  }
};

class LegKinematics {
 public:
  explicit LegKinematics(const RobotParams& robot);

  // Foot centre of `leg` (0..3, FR FL RR RL) in B, m. Throws std::out_of_range for a bad leg.
  Eigen::Vector3d FootPosition(int leg, const Eigen::Vector3d& q) const;

  // J = d p_B / d q (3x3, m/rad); columns hip, thigh, calf.
  Eigen::Matrix3d FootJacobian(int leg, const Eigen::Vector3d& q) const;

  // Analytic inverse kinematics for the foot centre p_B. Branch: foot below the thigh joint in
  // the hip-rotated frame (z_H < 0), knee backward (q_calf < 0). The thigh angle is wrapped
  // into [limits().lower(1), limits().lower(1) + 2π). Returns false, leaving *q untouched, if
  // p_B is out of reach or the solution violates limits(); true otherwise.
  bool InverseKinematics(int leg, const Eigen::Vector3d& p_B, Eigen::Vector3d* q) const;

  // Joints that put the foot straight below the thigh joint (q_hip = 0, x_H = 0) at
  // `hip_to_foot_height` (m, > 0) below it; knee backward. Throws std::invalid_argument if the
  // height is not reachable within the calf limits.
  Eigen::Vector3d StandJoints(double hip_to_foot_height) const;

  // A point fixed on the thigh (link 1) or the calf (link 2) of `leg`, given in that link's
  // frame (URDF: origin at the link's joint, axes as B at q = 0; thigh frame = R_x(q_hip)
  // R_y(q_thigh) at the thigh joint, calf frame = thigh frame R_y(q_calf) at (0, 0, −l1)):
  // its position in B and J = d p_B / d q (3x3). Throws std::out_of_range for a bad leg/link.
  Eigen::Vector3d LinkPoint(int leg, int link, const Eigen::Vector3d& q,
                            const Eigen::Vector3d& offset, Eigen::Matrix3d* J) const;

  // Hip (abduction) joint position of `leg` in B, m.
  Eigen::Vector3d HipPosition(int leg) const;

  // Side signs of `leg`: +1 or -1 for x (front/rear) and y (left/right).
  static double SignX(int leg);
  static double SignY(int leg);

  const LegJointLimits& limits() const { return limits_; }
  const RobotParams& robot() const { return robot_; }

 private:
  // The chain before the hip rotation: the foot at (x_H, y_H, z_H) in the hip frame, and the
  // sines and cosines FootPosition and FootJacobian share.
  struct LegChain {
    double x_H, y_H, z_H, s0, c0, s12, c12;
  };
  LegChain Chain(int leg, const Eigen::Vector3d& q) const;

  RobotParams robot_;
  LegJointLimits limits_;
};

}  // namespace bbq
