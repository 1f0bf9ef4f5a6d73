// The ball's release: the one type of a ball let go (or thrown, or seen) at a time with a state,
// used by the planner's landing model (model/landing.h), the simulation's releases
// (sim/ball_release.h) and the episode's case (system/episode.h CaseRelease).
//
// Frame W (x forward, y left, z up); the planar models read x and z (the sagittal plane y = 0).
#pragma once

#include <Eigen/Core>

#include "bbq/model/jump_request.h"

namespace bbq {

struct BallRelease {
  double time = 0.0;                               // s, on the clock of whoever holds it
  Eigen::Vector3d p_W = Eigen::Vector3d(0, 0, 2);  // m, ball centre at release
  Eigen::Vector3d v_W = Eigen::Vector3d::Zero();   // m/s, ball velocity at release
};

// A request's ball as a release at its time origin (t = 0).
inline BallRelease ReleaseOf(const JumpRequest& request) {
  BallRelease r;
  r.p_W = Eigen::Vector3d(request.ball_x, request.ball_y, request.ball_z);
  r.v_W = Eigen::Vector3d(request.ball_vx, request.ball_vy, request.ball_vz);
  return r;
}

}  // namespace bbq
