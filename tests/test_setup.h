// Settings shared by tests that check WHAT a computation gives, not how fast it is.
//
// The production planner stops a request at planner.max_cpu_s (0.5 s of CPU). A Debug +
// ASan/UBSan solve costs about that much, so a test that used the production budget would
// pass or fail with the speed of the machine and the build. Such tests plan without a time
// limit (kNoTimeLimit, the largest value the config allows); the time-limit behaviour itself is
// tested on its own with a tiny limit (tests/plan).
#pragma once

#include "bbq/plan/planner.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq::testing {

// The shipped configuration with the default robot, Aliengo: config/default.yaml with
// models/aliengo/robot.yaml and tuning.yaml (system/config.h), loaded once. Tests take the robot
// and the parameters from here: the structs' own defaults hold no robot's numbers.
inline const Config& AliengoConfig() {
  static const Config config = LoadConfigOrDefault("", "aliengo");
  return config;
}
inline const RobotParams& Aliengo() {
  return AliengoConfig().robot;
}

constexpr double kNoTimeLimit = 600.0;  // s of CPU: far above any sanitised solve

inline PlannerParams UnlimitedPlannerParams() {
  PlannerParams p = AliengoConfig().planner;
  p.max_cpu_s = kNoTimeLimit;
  return p;
}

// The paper's showcase: the ball at (0, 1.56) m at rest, the target x = 1 m on the ground
// (JumpRequest's defaults, spelled out so a change of the defaults does not move the tests).
inline JumpRequest Showcase() {
  JumpRequest r;
  r.ball_x = 0.0;
  r.ball_z = 1.56;
  r.target_x = 1.0;
  r.target_z = 0.0;
  return r;
}

// The planner of the shipped configuration (production time budget).
inline PlannerSetup AliengoPlannerSetup() {
  return MakePlannerSetup(AliengoConfig());
}

inline PlannerSetup UnlimitedPlannerSetup() {
  PlannerSetup s = MakePlannerSetup(AliengoConfig());
  s.planner = UnlimitedPlannerParams();
  return s;
}

}  // namespace bbq::testing
