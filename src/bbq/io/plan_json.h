// Plan ⇄ JSON (DESIGN.md §7) and the planner set-up from a Config.
#pragma once

#include <nlohmann/json.hpp>

#include "bbq/io/config.h"
#include "bbq/plan/planner.h"

namespace bbq {

PlannerSetup MakePlannerSetup(const Config& config);
// The ball's flight of `config` (model/ball_flight.h): with air.enabled the drag flight
// BallFlight::FromAir(world.gravity, air.density, air.drag_coefficient, ball.radius, ball.mass),
// else vacuum (drag_k = 0). What the planner's drag correction uses (BallFlightOf(PlannerSetup))
// and what the ball estimator must be given.
BallFlight BallFlightOf(const Config& config);
nlohmann::ordered_json PlanToJson(const Plan& plan, bool with_trajectory = true);
// A human-readable summary of a plan (several lines).
std::string PlanSummary(const Plan& plan, const JumpRequest& request);

}  // namespace bbq
