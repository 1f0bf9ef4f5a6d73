// The planner's request, in model/ so that what passes it on (the case files of io/, the apps)
// needs no NLP header (issue #10 §3); the planner: plan/planner.h.
#pragma once

#include <limits>

namespace bbq {

// One planning request: the ball's state at the request's time origin (t = 0: the release, or
// the time of the estimate a re-plan starts from) and the desired landing point. Every time of
// the plan (t_j, t_t, t_h, the knots) is on this request's clock.
// The lateral part (y: across the robot, W) is not in the planar NLP, which stays in the
// robot's sagittal plane y = 0: the planner only checks it (plan/prechecks.h, the lateral
// rule) and turns it into the trunk roll at the hit (Plan::hit_roll) that the jump MPC makes.
struct JumpRequest {
  double ball_x = 0.0, ball_z = 1.56;    // m
  double ball_vx = 0.0, ball_vz = 0.0;   // m/s
  double target_x = 1.0, target_z = 0.0; // m (the ball centre lands at target_z + r)
  double ball_y = 0.0, ball_vy = 0.0;    // m, m/s: across the robot at release
  double target_y = 0.0;                 // m
  // Re-planning. t_jump: the jump start t_j (s after the origin); NaN: planner.t_jump (the
  // configured planning budget after the release). stance_done: the part of the stance (s,
  // >= 0) already pushed before t_j, when a re-plan starts mid-stance from the measured state:
  // the stance bounds hold for the whole stance, t_t − t_j ∈ [max(stance_min − stance_done,
  // kStanceLeftMin), stance_max − stance_done].
  double t_jump = std::numeric_limits<double>::quiet_NaN();
  double stance_done = 0.0;
};

}  // namespace bbq
