// The episode's judge of the ball (DESIGN.md §7; issue #12 "judge each episode right"): fed
// the ball's centre and whether it touches the robot, tick by tick, it finds the hit, the end
// of the hit contact, a second contact and the landing. Pure: no MuJoCo (system/episode.cc feeds
// it from the Simulation; tests feed it synthetic trajectories).
//
// Conventions (times on the caller's clock, s; positions in W, m):
//   hit            the first tick on which the ball touches any robot body (trunk, hip, thigh,
//                  calf, foot) after the release.
//   hit contact    the hit and every later contact tick less than kMinSeparation after the
//                  previous contact tick (a contact that flickers or slides from the trunk
//                  onto a hip is one hit). It has ended once no contact has followed its last
//                  contact tick for kMinSeparation.
//   second contact a contact tick kMinSeparation or more after the hit contact's last tick
//                  (the ball falling back onto the robot), before the landing. Contacts after
//                  the landing (the ball rolling into a foot on the floor) are not judged.
//   landing        with a hit: the first descending crossing of z = z_land (target_z + r)
//                  between two ticks both after the hit contact's last contact tick — only
//                  what the ball did after the hit, never a descent before it (a raised
//                  target's height is passed on the way down to the hit). Linearly
//                  interpolated between the two ticks. A contact extending the hit contact
//                  after such a crossing discards it.
//                  Without a hit: the first descending crossing after the release (where the
//                  unhit ball passed the target height; the episode failed: missed hit). A
//                  later hit discards it.
#pragma once

#include <Eigen/Core>
#include <optional>

namespace bbq {

struct Crossing {
  double t = 0.0;                               // s
  Eigen::Vector3d p = Eigen::Vector3d::Zero();  // m, ball centre at the crossing
};

// The descending crossing of z = level between samples (t0, p0) and (t1, p1): p0.z > level >=
// p1.z, linearly interpolated; nullopt otherwise.
std::optional<Crossing> DescendingCrossing(double t0, const Eigen::Vector3d& p0, double t1,
                                           const Eigen::Vector3d& p1, double level);

class BallJudge {
 public:
  static constexpr double kMinSeparation = 0.02;  // s, see the header comment

  explicit BallJudge(double z_land) : z_land_(z_land) {}

  // One tick: time t, ball centre p, whether the ball is free (released) and whether it
  // touched the robot during the tick. Ticks before the release are ignored.
  void Update(double t, const Eigen::Vector3d& p, bool released, bool robot_contact);

  bool hit() const { return t_hit_.has_value(); }
  std::optional<double> t_hit() const { return t_hit_; }
  // Last contact tick of the hit contact (so far).
  std::optional<double> t_hit_last_contact() const { return t_hit_last_; }
  bool second_contact() const { return t_second_.has_value(); }
  std::optional<double> t_second_contact() const { return t_second_; }
  // The landing of the header comment: after the hit with a hit, after the release without.
  std::optional<Crossing> landing() const { return t_hit_ ? land_after_hit_ : land_no_hit_; }

 private:
  double z_land_;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  Eigen::Vector3d p_prev_ = Eigen::Vector3d::Zero();
  std::optional<double> t_hit_, t_hit_last_, t_second_;
  std::optional<Crossing> land_after_hit_, land_no_hit_;
};

}  // namespace bbq
