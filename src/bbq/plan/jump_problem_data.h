// What the jump NLP (plan/jump_problem.h) is built from: the robot, the ball, the planner's
// parameters and the robot's start. Plain data; MakeProblemData (plan/planner.h) fills it from
// the robot's description.
#pragma once

#include <limits>

#include "bbq/model/ball.h"
#include "bbq/model/lateral_motion.h"
#include "bbq/model/planar.h"
#include "bbq/plan/params.h"

namespace bbq {

struct JumpProblemData {
  PlanarModel robot;  // mass, pitch inertia, gravity, foot positions (W)
  BallModel ball;     // radius, e, k_t, contact height
  PlannerParams params;
  double friction = 0.6;  // μ of the ground
  // Hip joints (thigh axes) in the body frame relative to the planar point (the CoM): front
  // (hip_front_x, hip_z), rear (hip_rear_x, hip_z), m.
  // The robot's numbers below are NaN until MakeProblemData (plan/planner.h) sets them from
  // the robot's description.
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double hip_front_x = kUnset, hip_rear_x = kUnset, hip_z = kUnset;
  double foot_center_z = kUnset;   // m, foot centre height in stance (reach is to it)
  double descend_speed_min = 0.1;  // m/s, ball must be falling at least this fast at landing
  double thigh_length = kUnset, calf_length = kUnset;  // m, l₁, l₂
  double leg_length_min = kUnset,
         leg_length_max = kUnset;    // m, hip to foot (planner.leg_extension_*)
  double hit_l_max = kUnset;         // m, |l_h| (planner.hit_l_fraction of the trunk's half-length)
  double calf_speed_limit = kUnset;  // rad/s, ω
  double initial_state[6] = {0, kUnset, 0, 0, 0, 0};
  double trunk_half_width = kUnset;  // m, half the trunk top's width (the lateral rule)
  // The robot's sideways start (SetStart; not in the planar NLP): where the lateral motion
  // (model/lateral_motion.h, Plan::lateral) starts from.
  LateralStart lateral_start;
  // For the clearance rows: the trunk box's ends ahead of and behind the CoM (x, m) and the
  // trunk top's height in the landing's rest pose (m).
  double trunk_front = kUnset, trunk_rear = kUnset, rest_top = kUnset;
};

}  // namespace bbq
