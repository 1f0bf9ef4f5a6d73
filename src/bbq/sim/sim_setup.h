// What the simulation is built from: the configuration's sections it reads, and the MJCF scene.
// The whole configuration (system/config.h) lives above sim/; system/setups.h makes a SimSetup
// out of it (SimSetupOf), as it makes the planner's PlannerSetup.
#pragma once

#include <string>

#include "bbq/model/ball_flight.h"
#include "bbq/model/params.h"
#include "bbq/sim/randomize.h"
#include "bbq/sim/release_params.h"
#include "bbq/sim/sensor_params.h"
#include "bbq/sim/sim_params.h"

namespace bbq {

struct SimSetup {
  RobotParams robot;
  BallParams ball;
  WorldParams world;
  AirParams air;  // off: vacuum
  SimParams sim;
  SensorParams sensors;       // the ball sensor of ball.sensor
  ReleaseParams releases;     // the ball release of ball.release
  RandomizeParams randomize;  // the truth drawn with randomize.enabled
  // The MJCF scene to load: sim.scene or the robot's own (system/config.h SceneOf), relative
  // to the source tree unless absolute (ResolveSourcePath).
  std::string scene;
  // The whole configuration this setup was made from, as text (SimSetupOf: DumpConfig), or
  // empty: what the episode runner checks that it runs the simulation of its own configuration
  // with (system/episode.h), and part of the key of a saved start.
  std::string config_text;
};

// The ball's true flight: with air.enabled the drag flight BallFlight::FromAir(world.gravity,
// air.density, air.drag_coefficient, ball.radius, ball.mass), else vacuum (drag_k = 0); the
// same flight as the planner's BallFlightOf(PlannerSetup) for the same sections.
BallFlight BallFlightOf(const SimSetup& setup);

}  // namespace bbq
