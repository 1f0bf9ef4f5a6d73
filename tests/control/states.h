// Synthetic robot states for the controller tests (no simulator).
#pragma once

#include <Eigen/Geometry>

#include "../test_setup.h"
#include "bbq/control/robot_state.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"

namespace bbq::testing {

// All legs at StandJoints(hip_to_foot), trunk level at the height that puts the feet on the
// ground, at rest, every foot in contact.
inline RobotState PoseState(double t, double hip_to_foot,
                            const RobotParams& robot = testing::Aliengo()) {
  const LegKinematics kin(robot);
  RobotState s;
  s.t = t;
  const Eigen::Vector3d q_leg = kin.StandJoints(hip_to_foot);
  for (int i = 0; i < kNumLegs; ++i) s.q.segment<3>(3 * i) = q_leg;
  s.p_WB = Eigen::Vector3d(0.0, 0.0, hip_to_foot + robot.foot_radius);
  s.contact = {true, true, true, true};
  return s;
}

// R(τ) = R0 exp([ω_B]× τ): the orientation after turning at the body rate ω_B for τ seconds.
inline Eigen::Quaterniond Turn(const Eigen::Quaterniond& q0, const Eigen::Vector3d& w_B,
                               double tau) {
  const double angle = w_B.norm() * tau;
  if (angle == 0.0) return q0;
  return q0 * Eigen::Quaterniond(Eigen::AngleAxisd(angle, w_B.normalized()));
}

}  // namespace bbq::testing
