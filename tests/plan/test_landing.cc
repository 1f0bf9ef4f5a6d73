// The flight-phase landing model (model/landing.h) against the planner's own event equations:
// from a plan's take-off state it must find the plan's hit and landing, and its gradient must
// predict the landing of a perturbed take-off.
#include <gtest/gtest.h>

#include <cmath>

#include "bbq/model/landing.h"
#include "bbq/plan/planner.h"
#include "../test_setup.h"

namespace bbq {
namespace {

struct Case {
  double ball_x, target_x;
};

class LandingModel : public ::testing::TestWithParam<Case> {};

TEST_P(LandingModel, FindsThePlansHitAndLandingAndItsGradientPredictsPerturbations) {
  JumpPlanner planner{testing::UnlimitedPlannerSetup()};
  JumpRequest req;
  req.ball_x = GetParam().ball_x;
  req.ball_z = 1.56;
  req.target_x = GetParam().target_x;
  const Plan p = planner.Solve(req);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  const JumpProblemData& d = planner.problem().data();
  const BallRelease rel = ReleaseOf(req);
  const double z_land = req.target_z + d.ball.radius, max_flight = d.params.flight_max;
  // From a poor guess, so that the bracket and Newton do the work.
  const FlightLanding f = PredictLanding(d.ball, rel, p.takeoff_state.data(), p.t_takeoff,
                                         p.t_takeoff + 0.5 * max_flight, max_flight, z_land);
  ASSERT_TRUE(f.hit);
  EXPECT_NEAR(f.t_hit, p.t_hit, 1e-6);
  EXPECT_NEAR(f.l_hit, p.l_hit, 1e-5);
  EXPECT_NEAR(f.landing_x, req.target_x, 1e-4);
  EXPECT_LT(f.approach, 0.0);

  const Vector6d g = p.landing_gradient;
  ASSERT_TRUE(p.landing_gradient_failure.empty()) << p.landing_gradient_failure;
  ASSERT_GT(g.norm(), 0.0);
  // The exact gradient (implicit hit time, forward AD) against central differences of the
  // landing found by PredictLanding's own root search.
  for (int i = 0; i < 6; ++i) {
    constexpr double kH = 1e-6;
    Vector6d xp = p.takeoff_state, xm = p.takeoff_state;
    xp[i] += kH;
    xm[i] -= kH;
    const FlightLanding a =
        PredictLanding(d.ball, rel, xp.data(), p.t_takeoff, p.t_hit, max_flight, z_land);
    const FlightLanding b =
        PredictLanding(d.ball, rel, xm.data(), p.t_takeoff, p.t_hit, max_flight, z_land);
    const double fd = (a.landing_x - b.landing_x) / (2.0 * kH);
    EXPECT_NEAR(g[i], fd, 1e-5 * std::max(1.0, std::abs(fd))) << "component " << i;
  }
  // A pitch error moves the landing most (m per rad >> m per m or m/s).
  EXPECT_GT(std::abs(g[2]), std::abs(g[0]));
  // First order: landing(x + δ) − landing(x) = g·δ + O(|δ|²), checked at two sizes.
  const double steps[6] = {1e-3, 1e-3, 1e-3, 1e-2, 1e-2, 1e-2};  // m, rad, m/s, rad/s
  for (int i = 0; i < 6; ++i) {
    double err[2];
    for (int s = 0; s < 2; ++s) {
      Vector6d x = p.takeoff_state;
      const double h = steps[i] / (1 << s);
      x[i] += h;
      const FlightLanding fp =
          PredictLanding(d.ball, rel, x.data(), p.t_takeoff, p.t_hit, max_flight, z_land);
      ASSERT_TRUE(fp.hit);
      err[s] = std::abs(fp.landing_x - f.landing_x - g[i] * h);
    }
    // Quadratic remainder: halving the step cuts it by ~4 (allow 3, or both negligible).
    EXPECT_TRUE(err[1] < err[0] / 3.0 || err[0] < 1e-9)
        << "component " << i << ": " << err[0] << " then " << err[1];
  }
}

INSTANTIATE_TEST_SUITE_P(PaperCases, LandingModel,
                         ::testing::Values(Case{0.0, 1.0}, Case{0.25, 1.5}, Case{0.4, 2.0}));

TEST(LandingGradientFailures, AreReportedNotZeroedSilently) {
  const BallModel ball = MakeProblemData(testing::AliengoPlannerSetup()).ball;
  const double x_t[6] = {0.0, 0.38, 0.0, 0.0, 1.5, 0.0};
  BallRelease below;  // a ball under the trunk top's plane all along: no hit
  below.p_W.x() = 0.0;
  below.p_W.z() = 0.1;
  below.v_W.z() = -1.0;
  const LandingGradient none = LandingGradientOf(ball, below, x_t, 0.3, 0.5, 0.4, 0.0);
  EXPECT_FALSE(none.ok());
  EXPECT_STREQ(none.failure, "no hit");
  EXPECT_EQ(none.gradient.norm(), 0.0);
  BallRelease above;  // a hit, and a landing height the ball never comes down to
  above.p_W.x() = 0.0;
  above.p_W.z() = 1.56;
  const LandingGradient high = LandingGradientOf(ball, above, x_t, 0.3, 0.5, 0.4, 50.0);
  EXPECT_FALSE(high.ok());
  EXPECT_STREQ(high.failure, "no landing");
  const LandingGradient fine = LandingGradientOf(ball, above, x_t, 0.3, 0.5, 0.4, 0.0);
  EXPECT_TRUE(fine.ok()) << fine.failure;
  EXPECT_GT(fine.gradient.norm(), 0.0);
}

TEST(LandingModelMisses, APlaneCrossingFarFromTheTrunkOrNoneAtAll) {
  BallModel ball = MakeProblemData(testing::AliengoPlannerSetup()).ball;  // Aliengo's trunk top
  const double x_t[6] = {0.0, 0.38, 0.1, 0.0, 1.2, 0.1};
  // The model finds the trunk top's plane, not the trunk: a ball 3 m ahead crosses the plane
  // 3 m along it (the caller checks l against the trunk's length).
  BallRelease ahead;
  ahead.p_W.x() = 3.0;
  ahead.p_W.z() = 1.56;
  const FlightLanding f = PredictLanding(ball, ahead, x_t, 0.37, 0.45, 0.4, ball.radius);
  ASSERT_TRUE(f.hit);
  EXPECT_GT(f.l_hit, 2.5);
  // A ball already below the plane at take-off is no hit.
  BallRelease low = ahead;
  low.p_W.x() = 0.0;
  low.p_W.z() = 1.0;  // at t = 0.37 s: 0.33 m, below the trunk top + r (0.49 m)
  const double z_ball = low.p_W.z() - 0.5 * ball.gravity * 0.37 * 0.37;
  ASSERT_LT(z_ball, x_t[1] + ball.contact_height + ball.radius);
  EXPECT_FALSE(PredictLanding(ball, low, x_t, 0.37, 0.45, 0.4, ball.radius).hit);
}

}  // namespace
}  // namespace bbq
