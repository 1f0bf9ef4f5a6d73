// Plan ⇄ JSON (DESIGN.md §7) and the planner set-up from a Config.
#pragma once

#include <nlohmann/json.hpp>

#include "bbq/io/config.h"
#include "bbq/plan/planner.h"

namespace bbq {

PlannerSetup MakePlannerSetup(const Config& config);
nlohmann::ordered_json PlanToJson(const Plan& plan, bool with_trajectory = true);
// A human-readable summary of a plan (several lines).
std::string PlanSummary(const Plan& plan, const JumpRequest& request);

}  // namespace bbq
