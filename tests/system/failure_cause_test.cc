// The failure cause of an episode (system/failure_cause.h): every cause and its precedence.
#include "bbq/system/failure_cause.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

namespace bbq {
namespace {

// A successful closed-loop episode: planned, jumped, hit, upright, landed 3 cm off.
EpisodeOutcome Success() {
  EpisodeOutcome o;
  o.plan_usable = true;
  o.jumped = true;
  o.hit = true;
  o.upright = true;
  o.landing_error_m = 0.03;
  o.success_radius = 0.1;
  return o;
}

TEST(FailureCause, EachCauseAlone) {
  EXPECT_EQ(ClassifyEpisode(Success()), FailureCause::kNone);
  auto with = [](auto change) {
    EpisodeOutcome o = Success();
    change(o);
    return ClassifyEpisode(o);
  };
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.simulation_fault = true; }),
            FailureCause::kSimulationError);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.mujoco_warnings = 1; }), FailureCause::kSimulationError);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.plan_usable = false; }), FailureCause::kPlanInfeasible);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.plan_late = true; }), FailureCause::kPlanLate);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.jumped = false; }), FailureCause::kMissedHit);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.hit = false; }), FailureCause::kMissedHit);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.second_contact = true; }), FailureCause::kSecondContact);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.upright = false; }), FailureCause::kFell);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.joints_within_limits = false; }), FailureCause::kFell);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.landing_error_m = 0.1000001; }),
            FailureCause::kLandingBeyondRadius);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.landing_error_m = 0.1; }), FailureCause::kNone);
  EXPECT_EQ(with([](EpisodeOutcome& o) { o.landing_error_m = std::nan(""); }),
            FailureCause::kLandingBeyondRadius);
}

// Precedence: with every failure present, removing the top one reveals the next, in the
// documented order.
TEST(FailureCause, PrecedenceOrder) {
  EpisodeOutcome o;
  o.simulation_fault = true;
  o.mujoco_warnings = 2;
  o.plan_usable = false;
  o.plan_late = true;
  o.jumped = false;
  o.hit = false;
  o.second_contact = true;
  o.upright = false;
  o.joints_within_limits = false;
  o.landing_error_m = 0.5;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kSimulationError);
  o.simulation_fault = false;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kSimulationError);
  o.mujoco_warnings = 0;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kPlanInfeasible);
  o.plan_usable = true;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kPlanLate);
  o.plan_late = false;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kMissedHit);
  o.jumped = true;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kMissedHit);
  o.hit = true;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kSecondContact);
  o.second_contact = false;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kFell);
  o.upright = true;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kFell);
  o.joints_within_limits = true;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kLandingBeyondRadius);
  o.landing_error_m = 0.02;
  EXPECT_EQ(ClassifyEpisode(o), FailureCause::kNone);
}

TEST(FailureCause, NamesAreTheContractsList) {
  EXPECT_STREQ(ToString(FailureCause::kNone), "none");
  EXPECT_STREQ(ToString(FailureCause::kSimulationError), "simulation_error");
  EXPECT_STREQ(ToString(FailureCause::kPlanInfeasible), "plan_infeasible");
  EXPECT_STREQ(ToString(FailureCause::kPlanLate), "plan_late");
  EXPECT_STREQ(ToString(FailureCause::kMissedHit), "missed_hit");
  EXPECT_STREQ(ToString(FailureCause::kSecondContact), "second_contact");
  EXPECT_STREQ(ToString(FailureCause::kFell), "fell");
  EXPECT_STREQ(ToString(FailureCause::kLandingBeyondRadius), "landing_beyond_radius");
}

}  // namespace
}  // namespace bbq
