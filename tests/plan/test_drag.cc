// The planner with air (issue #11 §4, planner.h's header comment): the outer drag correction
// around the ballistic NLP converges in a few warm re-plans to a plan whose drag flight lands
// within planner.drag_tolerance (5 mm), on requests of the paper's grid box (ball x 0–0.5 m,
// z 1.5–2.0 m; target x 0.5–1.5 m, z 0–0.5 m); air off changes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "../test_setup.h"
#include "bbq/model/ball_flight.h"
#include "bbq/model/planar.h"
#include "bbq/plan/planner.h"

namespace bbq {
namespace {

// The drag correction of the paper's NLP: the keep-clear rule (test_keep_clear.cc) off, as it
// refuses one of the grid box's corners below (ball (0.5, 1.6), target (0.6, 0)).
PlannerSetup VacuumSetup() {
  PlannerSetup s = testing::UnlimitedPlannerSetup();
  s.planner.keep_clear = false;
  return s;
}

PlannerSetup AirSetup(bool compensate = true) {
  PlannerSetup s = VacuumSetup();
  s.air.enabled = true;
  s.planner.drag_compensation = compensate;
  return s;
}

JumpRequest Request(double bx, double bz, double tx, double tz) {
  JumpRequest r;
  r.ball_x = bx, r.ball_z = bz, r.target_x = tx, r.target_z = tz;
  return r;
}

// Corners, edges and inside of the paper's grid box.
const JumpRequest kGridRequests[] = {
    Request(0.0, 1.56, 1.0, 0.0), Request(0.5, 2.0, 1.5, 0.5), Request(0.25, 1.75, 0.75, 0.25),
    Request(0.4, 1.5, 1.5, 0.0),  Request(0.1, 1.9, 0.5, 0.4), Request(0.0, 2.0, 1.2, 0.1),
    Request(0.5, 1.6, 0.6, 0.0),  Request(0.3, 1.5, 1.4, 0.5),
};

// Where the true ball lands after the plan: flown with drag from the release to the plan's hit
// time, bounced off the plan's trunk there by the collision law, flown with drag to z_land.
// Independent of the planner's own check (which VerifyPlanInAir is): only the plan's trunk
// state at the hit and the contact point are taken from it.
double IndependentDragLandingX(const PlannerSetup& s, const JumpRequest& r, const Plan& p,
                               const JumpProblem& problem) {
  const BallFlight f = BallFlightOf(s);
  Eigen::Vector3d pb(r.ball_x, 0.0, r.ball_z), vb(r.ball_vx, 0.0, r.ball_vz);
  PropagateBall(f, p.t_hit, &pb, &vb, 1e-4);
  const double c = std::cos(p.hit_state[2]), sn = std::sin(p.hit_state[2]);
  const double l = c * (pb.x() - p.hit_state[0]) - sn * (pb.z() - p.hit_state[1]);
  const double v_in[2] = {vb.x(), vb.z()};
  double v_out[2], approach;
  CollideBall(problem.data().ball, p.hit_state.data(), l, v_in, v_out, &approach);
  EXPECT_LT(approach, 0.0);
  Eigen::Vector3d v(v_out[0], 0.0, v_out[1]);
  double t;
  EXPECT_TRUE(BallDescendsThrough(f, r.target_z + s.ball.radius, 10.0, &pb, &v, &t, 1e-4));
  return pb.x();
}

TEST(PlannerDrag, ConvergesInAFewReplansOnTheGridBox) {
  const PlannerSetup s = AirSetup();
  JumpPlanner planner{s};
  int most = 0;
  for (const JumpRequest& r : kGridRequests) {
    SCOPED_TRACE(::testing::Message() << "ball (" << r.ball_x << ", " << r.ball_z << "), target ("
                                      << r.target_x << ", " << r.target_z << ")");
    const Plan p = planner.Solve(r);
    ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
    std::printf("ball (%.2f, %.2f) target (%.2f, %.2f): %d re-plans, residuals [mm]:", r.ball_x,
                r.ball_z, r.target_x, r.target_z, p.drag_iterations);
    for (double e : p.drag_residuals) std::printf(" %.3f", 1e3 * e);
    std::printf(", target shift %.1f mm, %.2f ms CPU\n", 1e3 * p.drag_target_shift, p.cpu_ms);
    ASSERT_EQ(p.drag_residuals.size(), static_cast<size_t>(p.drag_iterations + 1));
    EXPECT_GT(p.drag_residuals.front(), s.planner.drag_tolerance);  // drag matters here
    EXPECT_LE(p.drag_landing_error, s.planner.drag_tolerance);
    EXPECT_EQ(p.drag_landing_error, p.drag_residuals.back());
    EXPECT_EQ(p.landing_error, p.drag_landing_error);  // the check is the drag flight's
    for (size_t i = 1; i < p.drag_residuals.size(); ++i)
      EXPECT_LT(p.drag_residuals[i], p.drag_residuals[i - 1]);
    EXPECT_LE(p.drag_iterations, 3);
    most = std::max(most, p.drag_iterations);
    EXPECT_FALSE(p.early_contact);
    // The drag shortens the flight: the NLP aims beyond the target.
    EXPECT_GT(p.drag_target_shift, 0.0);
    // Independently: the true ball lands within the tolerance.
    EXPECT_NEAR(IndependentDragLandingX(s, r, p, planner.problem()), r.target_x,
                s.planner.drag_tolerance);
    // The NLP's virtual ballistic ball is on the drag flight at the hit (built at the previous
    // plan's t_h, within a few ms of this one).
    const JumpRequest& nlp = planner.problem().request();
    const double p0[2] = {nlp.ball_x, nlp.ball_z}, v0[2] = {nlp.ball_vx, nlp.ball_vz};
    double pv[2], vv[2];
    BallisticState(p0, v0, s.world.gravity, p.t_hit, pv, vv);
    Eigen::Vector3d pd(r.ball_x, 0.0, r.ball_z), vd(r.ball_vx, 0.0, r.ball_vz);
    PropagateBall(BallFlightOf(s), p.t_hit, &pd, &vd);
    EXPECT_LT(std::hypot(pv[0] - pd.x(), pv[1] - pd.z()), 2e-4);
    EXPECT_LT(std::hypot(vv[0] - vd.x(), vv[1] - vd.z()), 2e-3);
    EXPECT_NEAR(p.ball_hit_position[0], pd.x(), 1e-12);
    EXPECT_NEAR(p.ball_hit_position[1], pd.z(), 1e-12);
  }
  std::printf("most re-plans: %d\n", most);
}

TEST(PlannerDrag, VacuumPlanMissesInAirAndTheCheckSaysSo) {
  const PlannerSetup air = AirSetup();
  JumpPlanner vacuum{VacuumSetup()};
  const JumpRequest r = Request(0.0, 1.56, 1.0, 0.0);
  Plan p = vacuum.Solve(r);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  const double vacuum_error = p.landing_error;
  // With a zero-drag flight the drag check agrees with the ballistic one.
  Plan same = p;
  EXPECT_TRUE(VerifyPlanInAir(vacuum.problem(), air.robot, BallFlight{air.world.gravity, 0.0}, r,
                              1e-3, &same));
  EXPECT_NEAR(same.landing_error, vacuum_error, 1e-6);
  EXPECT_NEAR(same.predicted_landing[0], p.predicted_landing[0], 1e-6);
  // Through air it falls short by centimetres and fails the check.
  EXPECT_FALSE(VerifyPlanInAir(vacuum.problem(), air.robot, BallFlightOf(air), r,
                               air.planner.drag_tolerance, &p));
  EXPECT_GT(p.landing_error, 0.01);
  EXPECT_LT(p.predicted_landing[0], r.target_x);
}

TEST(PlannerDrag, AirOffPlansExactlyAsToday) {
  PlannerSetup off = VacuumSetup();
  off.air.density = 3.0, off.air.drag_coefficient = 1.0;  // ignored while air is off
  off.planner.drag_tolerance = 0.05, off.planner.drag_iterations = 1;
  JumpPlanner a{VacuumSetup()}, b{off};
  for (const JumpRequest& r : kGridRequests) {
    const Plan pa = a.Solve(r), pb = b.Solve(r);
    ASSERT_EQ(pa.status, pb.status);
    EXPECT_EQ(pa.solution, pb.solution);  // bit for bit
    EXPECT_EQ(pa.landing_error, pb.landing_error);
    EXPECT_EQ(pa.predicted_landing, pb.predicted_landing);
    EXPECT_EQ(pb.drag_iterations, 0);
    EXPECT_TRUE(pb.drag_residuals.empty());
    const Plan wa = a.SolveWarm(r, pa), wb = b.SolveWarm(r, pb);
    EXPECT_EQ(wa.solution, wb.solution);
    EXPECT_TRUE(wb.drag_residuals.empty());
  }
}

TEST(PlannerDrag, UncompensatedPlanIsTheVacuumPlanAndRecordsTheMiss) {
  JumpPlanner vacuum{VacuumSetup()}, uncompensated{AirSetup(false)};
  for (const JumpRequest& r : kGridRequests) {
    const Plan pv = vacuum.Solve(r), pu = uncompensated.Solve(r);
    ASSERT_EQ(pu.status, PlanStatus::kSolved) << pu.message;
    EXPECT_EQ(pu.solution, pv.solution);
    EXPECT_EQ(pu.landing_error, pv.landing_error);  // the plan's check stays the vacuum one
    EXPECT_EQ(pu.drag_iterations, 0);
    ASSERT_EQ(pu.drag_residuals.size(), 1u);
    EXPECT_GT(pu.drag_landing_error, 0.005);  // what the drag does to it
  }
}

TEST(PlannerDrag, WarmReplanStartsFromThePreviousCorrection) {
  JumpPlanner planner{AirSetup()};
  const JumpRequest r = Request(0.25, 1.75, 1.0, 0.0);
  const Plan first = planner.Solve(r);
  ASSERT_EQ(first.status, PlanStatus::kSolved) << first.message;
  // A slightly different estimate of the same ball: the correction carries over.
  JumpRequest r2 = r;
  r2.ball_x += 0.01, r2.ball_vz = -0.05;
  const Plan warm = planner.SolveWarm(r2, first);
  ASSERT_EQ(warm.status, PlanStatus::kSolved) << warm.message;
  EXPECT_LE(warm.drag_landing_error, 0.005);
  EXPECT_LE(warm.drag_iterations, 1);
  EXPECT_LT(warm.drag_residuals.front(), first.drag_residuals.front());
  std::printf("cold: %d re-plans, %.2f ms CPU; warm: %d re-plans, %.2f ms CPU\n",
              first.drag_iterations, first.cpu_ms, warm.drag_iterations, warm.cpu_ms);
}

TEST(PlannerDrag, ATighterToleranceTakesMoreReplansAndTooFewFail) {
  PlannerSetup s = AirSetup();
  s.planner.drag_tolerance = 1e-5;
  JumpPlanner tight{s};
  const JumpRequest r = Request(0.5, 2.0, 1.5, 0.5);
  const Plan p = tight.Solve(r);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  EXPECT_LE(p.drag_landing_error, 1e-5);
  s.planner.drag_iterations = 1;
  JumpPlanner few{s};
  const Plan q = few.Solve(r);
  if (p.drag_iterations > 1) {
    EXPECT_EQ(q.status, PlanStatus::kFailed);
    EXPECT_NE(q.message.find("drag correction did not reach"), std::string::npos) << q.message;
  }
  EXPECT_LE(q.drag_iterations, 1);
}

TEST(PlannerDrag, TheCorrectionStaysInsideTheRequestsBudget) {
  PlannerSetup s = AirSetup();
  s.planner.max_cpu_s = 1e-3;  // 1 ms of CPU: less than the correction needs
  JumpPlanner planner{s};
  const Plan p = planner.Solve(Request(0.0, 1.56, 1.0, 0.0));
  if (p.status != PlanStatus::kSolved) {
    EXPECT_NE(p.message.find("budget"), std::string::npos) << p.message;
  } else {
    EXPECT_LE(p.drag_landing_error, s.planner.drag_tolerance);
  }
}

}  // namespace
}  // namespace bbq
