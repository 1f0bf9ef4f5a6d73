// What each part of the system is built from, out of the one configuration (system/config.h):
// the planner's PlannerSetup, the simulation's SimSetup, the ball's flight.
#pragma once

#include "bbq/model/ball_flight.h"
#include "bbq/plan/planner.h"
#include "bbq/sim/sim_setup.h"
#include "bbq/system/config.h"

namespace bbq {

// The planner of `config`: its sections, and the crouch and rest heights of the stand and land
// controllers.
PlannerSetup MakePlannerSetup(const Config& config);
// The simulation of `config`: its sections, the scene SceneOf(config) and config_text
// DumpConfig(config).
SimSetup SimSetupOf(const Config& config);
// The ball's flight of `config` (model/ball_flight.h): with air.enabled the drag flight
// BallFlight::FromAir(world.gravity, air.density, air.drag_coefficient, ball.radius, ball.mass),
// else vacuum (drag_k = 0). What the planner's drag correction uses (BallFlightOf(PlannerSetup))
// and what the ball estimator must be given.
BallFlight BallFlightOf(const Config& config);

}  // namespace bbq
