#include "bbq/system/setups.h"

namespace bbq {

PlannerSetup MakePlannerSetup(const Config& c) {
  PlannerSetup s;
  s.planner = c.planner;
  s.robot = c.robot;
  s.ball = c.ball;
  s.collision = c.collision;
  s.world = c.world;
  s.air = c.air;
  s.crouch_height = c.control.stand.CrouchHeight(c.robot);
  s.rest_height = c.control.land.RestHeight(c.robot);
  return s;
}

SimSetup SimSetupOf(const Config& c) {
  SimSetup s;
  s.robot = c.robot;
  s.ball = c.ball;
  s.world = c.world;
  s.air = c.air;
  s.sim = c.sim;
  s.sensors = c.sensors;
  s.releases = c.releases;
  s.randomize = c.randomize;
  s.scene = SceneOf(c);
  s.config_text = DumpConfig(c);
  return s;
}

BallFlight BallFlightOf(const Config& c) {
  return BallFlightOf(MakePlannerSetup(c));
}

}  // namespace bbq
