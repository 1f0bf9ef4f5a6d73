#include "bbq/system/ball_judge.h"

namespace bbq {

std::optional<Crossing> DescendingCrossing(double t0, const Eigen::Vector3d& p0, double t1,
                                           const Eigen::Vector3d& p1, double level) {
  if (!(p0.z() > level && p1.z() <= level)) return std::nullopt;
  const double a = (p0.z() - level) / (p0.z() - p1.z());
  Crossing c;
  c.t = t0 + a * (t1 - t0);
  c.p = p0 + a * (p1 - p0);
  c.p.z() = level;  // exactly, whatever the rounding of the interpolation
  return c;
}

void BallJudge::Update(double t, const Eigen::Vector3d& p, bool released, bool robot_contact) {
  if (!released) {
    have_prev_ = false;
    return;
  }
  if (robot_contact) {
    if (!t_hit_) {
      t_hit_ = t;
      t_hit_last_ = t;
    } else if (!t_second_ && t - *t_hit_last_ < kMinSeparation) {
      t_hit_last_ = t;  // the same hit contact; a landing found before it was too early
      land_after_hit_.reset();
    } else if (!t_second_ && !land_after_hit_) {
      t_second_ = t;  // falling back onto the robot before the landing
    }
  }
  if (have_prev_) {
    if (const auto c = DescendingCrossing(t_prev_, p_prev_, t, p, z_land_)) {
      if (!t_hit_) {
        if (!land_no_hit_) land_no_hit_ = c;
      } else if (!land_after_hit_ && t_prev_ > *t_hit_last_) {
        land_after_hit_ = c;
      }
    }
  }
  have_prev_ = true;
  t_prev_ = t;
  p_prev_ = p;
}

}  // namespace bbq
