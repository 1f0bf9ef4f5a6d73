// The ball judge (system/ball_judge.h) on synthetic trajectories: the landing is judged only from
// what the ball did after the hit contact, and a contact after it is a second contact.
#include "bbq/system/ball_judge.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace bbq {
namespace {

constexpr double kDt = 0.002;  // s, the control tick
constexpr double kG = 9.81;

// A ballistic ball sampled at ticks: z(t) = z0 + vz t − ½ g t², x(t) = x0 + vx t.
struct Ballistic {
  double t0, x0, z0, vx, vz;
  Eigen::Vector3d At(double t) const {
    const double s = t - t0;
    return {x0 + vx * s, 0.0, z0 + vz * s - 0.5 * kG * s * s};
  }
};

TEST(DescendingCrossing, InterpolatesOnlyDownwardCrossings) {
  const auto c = DescendingCrossing(1.0, {0.0, 0.0, 0.6}, 1.1, {1.0, 0.2, 0.2}, 0.5);
  ASSERT_TRUE(c.has_value());
  EXPECT_NEAR(c->t, 1.025, 1e-12);
  EXPECT_NEAR(c->p.x(), 0.25, 1e-12);
  EXPECT_NEAR(c->p.y(), 0.05, 1e-12);
  EXPECT_EQ(c->p.z(), 0.5);
  EXPECT_FALSE(DescendingCrossing(1.0, {0, 0, 0.2}, 1.1, {0, 0, 0.6}, 0.5));  // rising
  EXPECT_FALSE(DescendingCrossing(1.0, {0, 0, 0.7}, 1.1, {0, 0, 0.6}, 0.5));  // above
  EXPECT_FALSE(DescendingCrossing(1.0, {0, 0, 0.5}, 1.1, {0, 0, 0.4}, 0.5));  // from the level
  // Ending exactly on the level counts (p0 above, p1 on it).
  EXPECT_TRUE(DescendingCrossing(1.0, {0, 0, 0.6}, 1.1, {0, 0, 0.5}, 0.5));
}

// A raised target (z_land = 0.53 m): the ball falls from 1.8 m through 0.53 m, is hit at
// 0.45 m (below the target height) and flies up and over to land near x = 1.2 m. The first
// descent through the target height, before the hit, is not the landing.
TEST(BallJudge, RaisedTargetLandingIsAfterTheHitNotTheFirstDescent) {
  const double z_land = 0.53;
  BallJudge judge(z_land);
  const Ballistic fall{0.0, 0.3, 1.8, 0.0, 0.0};
  const double t_hit = std::sqrt(2 * (1.8 - 0.45) / kG);
  double t = 0.0;
  for (; t < t_hit; t += kDt) judge.Update(t, fall.At(t), true, false);
  // Before the hit the judge has the no-hit crossing (x = 0.3): what a missed hit reports.
  ASSERT_TRUE(judge.landing().has_value());
  EXPECT_NEAR(judge.landing()->p.x(), 0.3, 1e-9);
  EXPECT_FALSE(judge.hit());
  // The hit contact: 4 ticks, then the ball leaves upward.
  const Eigen::Vector3d p_hit = fall.At(t);
  for (int k = 0; k < 4; ++k, t += kDt) judge.Update(t, p_hit, true, true);
  EXPECT_TRUE(judge.hit());
  EXPECT_FALSE(judge.landing().has_value()) << "a hit discards the no-hit crossing";
  const double t_out = t - kDt;
  const Ballistic after{t_out, p_hit.x(), p_hit.z(), 1.2, 3.0};
  for (; t < t_out + 1.0; t += kDt) judge.Update(t, after.At(t), true, false);
  ASSERT_TRUE(judge.landing().has_value());
  // Analytic landing: z_hit + 3 s − ½ g s² = 0.53 on the way down (z_hit ≈ 0.45 m).
  const double s = (3.0 + std::sqrt(9.0 - 2 * kG * (z_land - p_hit.z()))) / kG;
  EXPECT_NEAR(judge.landing()->p.x(), 0.3 + 1.2 * s, 1e-3);
  EXPECT_NEAR(judge.landing()->t, t_out + s, 1e-3);
  EXPECT_EQ(judge.landing()->p.z(), z_land);
  EXPECT_NEAR(*judge.t_hit(), t_hit, kDt);
  EXPECT_FALSE(judge.second_contact());
}

// Hit at 0.7 m and knocked downward past z_land during the contact's flicker: a crossing
// before the hit contact's last tick is not the landing.
TEST(BallJudge, CrossingDuringTheHitContactIsDiscarded) {
  BallJudge judge(0.5);
  double t = 0.0;
  judge.Update(t, {0, 0, 0.8}, true, false);
  judge.Update(t += kDt, {0, 0, 0.7}, true, true);    // hit
  judge.Update(t += kDt, {0, 0, 0.55}, true, false);  // contact flickers off
  judge.Update(t += kDt, {0, 0, 0.49}, true, false);  // crosses
  EXPECT_TRUE(judge.landing().has_value());
  judge.Update(t += kDt, {0, 0, 0.48}, true, true);  // the same hit contact (< 20 ms)
  EXPECT_FALSE(judge.landing().has_value());
  EXPECT_FALSE(judge.second_contact());
  EXPECT_NEAR(*judge.t_hit_last_contact(), t, 1e-12);
  // The ball then rises and comes down again: that is the landing.
  judge.Update(t += kDt, {0.1, 0, 0.6}, true, false);
  judge.Update(t += kDt, {0.2, 0, 0.4}, true, false);
  ASSERT_TRUE(judge.landing().has_value());
  EXPECT_NEAR(judge.landing()->p.x(), 0.15, 1e-12);
}

// The ball leaves the robot, falls back onto it 0.3 s later (a second contact), bounces off
// and lands: the second contact is recorded at its first tick; contacts after the landing are
// not judged.
TEST(BallJudge, FallingBackOntoTheRobotIsASecondContact) {
  BallJudge judge(0.0335);
  double t = 0.0;
  judge.Update(t, {0, 0, 0.7}, true, false);
  judge.Update(t += kDt, {0, 0, 0.6}, true, true);  // hit
  for (int k = 0; k < 150; ++k) judge.Update(t += kDt, {0.01 * k, 0, 0.6 + 0.001 * k}, true, false);
  EXPECT_FALSE(judge.second_contact());
  const double t2 = t += kDt;
  judge.Update(t2, {1.5, 0, 0.5}, true, true);  // onto the trunk
  judge.Update(t += kDt, {1.6, 0, 0.3}, true, false);
  judge.Update(t += kDt, {1.7, 0, 0.02}, true, false);  // landing
  ASSERT_TRUE(judge.second_contact());
  EXPECT_NEAR(*judge.t_second_contact(), t2, 1e-12);
  ASSERT_TRUE(judge.landing().has_value());
  // A later contact (rolling into a foot) changes nothing.
  judge.Update(t += 0.1, {1.8, 0, 0.0335}, true, true);
  EXPECT_NEAR(*judge.t_second_contact(), t2, 1e-12);

  BallJudge after_landing(0.0335);
  t = 0.0;
  after_landing.Update(t, {0, 0, 0.7}, true, false);
  after_landing.Update(t += kDt, {0, 0, 0.6}, true, true);
  after_landing.Update(t += kDt, {0, 0, 0.8}, true, false);
  after_landing.Update(t += kDt, {0, 0, 0.02}, true, false);  // landing
  after_landing.Update(t += 0.1, {0, 0, 0.0335}, true, true);
  EXPECT_TRUE(after_landing.landing().has_value());
  EXPECT_FALSE(after_landing.second_contact());
}

// Before the release nothing is judged (the ball is held; a crossing from the held position
// to the first free sample is not a descent).
TEST(BallJudge, NothingBeforeTheRelease) {
  BallJudge judge(0.5);
  judge.Update(0.0, {0, 0, 1.8}, false, true);
  judge.Update(0.002, {0, 0, 0.4}, false, false);
  EXPECT_FALSE(judge.hit());
  EXPECT_FALSE(judge.landing().has_value());
  judge.Update(0.004, {0, 0, 0.3}, true, false);
  EXPECT_FALSE(judge.landing().has_value());
}

}  // namespace
}  // namespace bbq
