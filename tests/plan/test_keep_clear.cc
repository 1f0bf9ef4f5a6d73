// Keeping the ball clear of the landed robot (planner.keep_clear; planner.h "Keeping clear",
// JumpProblem's clearance rows): a plan whose ball would fall back onto the robot is re-planned
// to one side of the ball's descent, or refused with the reason; a plan that is clear is the
// paper's plan bit for bit; the rows' derivatives match finite differences at real plans.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "../test_setup.h"
#include "bbq/plan/jump_problem.h"
#include "bbq/plan/planner.h"

namespace bbq {
namespace {

PlannerSetup KeepClearSetup(bool keep_clear) {
  PlannerSetup s = testing::UnlimitedPlannerSetup();
  s.planner.keep_clear = keep_clear;
  return s;
}

JumpRequest Request(double ball_x, double ball_z, double target_x, double target_z) {
  JumpRequest r;
  r.ball_x = ball_x;
  r.ball_z = ball_z;
  r.target_x = target_x;
  r.target_z = target_z;
  return r;
}

// Grid cases (bbq cases grid) whose paper plan sends the ball back onto the landed robot:
// re-planned behind its descent, and (the closed loop, tests/sim) no longer touched by it.
const JumpRequest kBehind = Request(1.0 / 3.0, 1.5 + 0.5 / 9.0, 0.5 + 1.0 / 9.0, 0.5 * 4.0 / 9.0);
// The ball released above the robot's front and a target just ahead: no jump keeps clear.
const JumpRequest kRefused = Request(0.5, 1.6, 0.6, 0.0);
// The paper's showcase: the ball lands 1 m ahead, far from the robot.
const JumpRequest kClear = testing::Showcase();

TEST(KeepClear, PaperPlanOfAConflictCrossesTheTrunk) {
  JumpPlanner planner{KeepClearSetup(false)};
  for (const JumpRequest& r : {kBehind, kRefused}) {
    const Plan p = planner.Solve(r);
    ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
    EXPECT_TRUE(p.clearance_applies);
    EXPECT_EQ(p.clearance, Clearance::kNone);
    // Crosses the trunk (< 0), with room to spare: measured −0.043 m and −0.32 m.
    EXPECT_LT(p.clearance_kept, -0.02) << "descent " << p.descent_x << ", rest " << p.rest_x;
    EXPECT_FALSE(p.clearance_refused);
  }
}

TEST(KeepClear, ConflictIsReplannedBehindTheDescentAndStillLandsOnTarget) {
  const PlannerSetup s = KeepClearSetup(true);
  JumpPlanner planner{s};
  const Plan p = planner.Solve(kBehind);
  ASSERT_EQ(p.status, PlanStatus::kSolved) << p.message;
  EXPECT_EQ(p.clearance, Clearance::kBehind);
  EXPECT_GE(p.clearance_kept, -1e-6);
  EXPECT_LE(p.landing_error, 1e-3);
  EXPECT_LE(p.max_violation, 1e-6);
  EXPECT_GE(p.attempts, 2);  // the paper's plan, then the side
  // The rest pose's trunk front (CoM + front half-length) with the ball and the margin short of
  // the descent, computed here from the plan's reported numbers and the robot's size.
  const JumpProblemData& d = planner.problem().data();
  EXPECT_LE(p.rest_x + d.trunk_front + d.ball.radius + s.planner.clearance_margin,
            p.descent_x + 1e-6);
}

TEST(KeepClear, RefusesWithTheReasonWhenNeitherSideSolves) {
  JumpPlanner planner{KeepClearSetup(true)};
  const Plan p = planner.Solve(kRefused);
  EXPECT_EQ(p.status, PlanStatus::kInfeasible);
  EXPECT_TRUE(p.clearance_refused);
  EXPECT_NE(p.message.find("fall back onto the landed robot"), std::string::npos) << p.message;
  EXPECT_EQ(p.attempts, 3);  // the paper's plan and both sides
}

TEST(KeepClear, ClearPlanIsThePaperPlanBitForBit) {
  JumpPlanner on{KeepClearSetup(true)}, off{KeepClearSetup(false)};
  const Plan a = on.Solve(kClear), b = off.Solve(kClear);
  ASSERT_EQ(a.status, PlanStatus::kSolved) << a.message;
  EXPECT_EQ(a.clearance, Clearance::kNone);
  EXPECT_GE(a.clearance_kept, 0.0);
  EXPECT_EQ(a.solution, b.solution);
  EXPECT_EQ(a.attempts, b.attempts);
}

TEST(KeepClear, WarmReplanKeepsItsSide) {
  JumpPlanner planner{KeepClearSetup(true)};
  const Plan p = planner.Solve(kBehind);
  ASSERT_EQ(p.clearance, Clearance::kBehind);
  JumpRequest moved = kBehind;
  moved.ball_x += 0.005;  // a re-plan on a slightly different ball estimate
  const Plan w = planner.SolveWarm(moved, p);
  ASSERT_EQ(w.status, PlanStatus::kSolved) << w.message;
  EXPECT_EQ(w.clearance, Clearance::kBehind);
  EXPECT_GE(w.clearance_kept, -1e-6);
}

TEST(KeepClear, ClearanceRowsMatchFiniteDifferencesAtRealPlans) {
  for (const bool keep_clear : {false, true}) {  // the paper's plan, and the one kept behind
    SCOPED_TRACE(keep_clear ? "kept behind" : "paper plan");
    JumpPlanner planner{KeepClearSetup(keep_clear)};
    const Plan p = planner.Solve(kBehind);
    ASSERT_EQ(p.status, PlanStatus::kSolved);
    const JumpProblem& problem = planner.problem();
    std::vector<double> w = p.solution;
    const int n = problem.num_variables(), m = problem.num_constraints();
    const int row0 = problem.event_row(EventConstraint::kClearDescent);
    std::vector<double> vals(problem.jacobian_nnz()), dense(size_t(m) * n, 0.0);
    problem.JacobianValues(w.data(), vals.data());
    for (int e = 0; e < problem.jacobian_nnz(); ++e)
      dense[size_t(problem.jacobian_rows()[e]) * n + problem.jacobian_cols()[e]] += vals[e];
    std::vector<double> gp(m), gm(m), g0(m);
    problem.Constraints(w.data(), g0.data());
    double largest = 0.0;
    for (int j = 0; j < n; ++j) {
      const double h = 1e-6 * std::max(1.0, std::abs(w[j])), keep = w[j];
      w[j] = keep + h;
      problem.Constraints(w.data(), gp.data());
      w[j] = keep - h;
      problem.Constraints(w.data(), gm.data());
      w[j] = keep;
      for (int i = row0; i < row0 + 2; ++i) {
        const double fd = (gp[i] - gm[i]) / (2 * h);
        largest = std::max(largest, std::abs(fd));
        ASSERT_NEAR(dense[size_t(i) * n + j], fd, 1e-5 * std::max(1.0, std::abs(fd)))
            << "row " << i << " col " << j;
      }
    }
    EXPECT_GT(largest, 0.1);  // the rows depend on the take-off and the hit
    // The row values are the reported distances: rest x − descent x and rest x − target x.
    EXPECT_NEAR(g0[row0], p.rest_x - p.descent_x, 1e-12);
    EXPECT_NEAR(g0[row0 + 1], p.rest_x - kBehind.target_x, 1e-12);
  }
}

}  // namespace
}  // namespace bbq
