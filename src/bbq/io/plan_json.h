// Plan ⇄ JSON (DESIGN.md §7).
#pragma once

#include <nlohmann/json.hpp>

#include "bbq/plan/planner.h"

namespace bbq {

nlohmann::ordered_json PlanToJson(const Plan& plan, bool with_trajectory = true);
// A human-readable summary of a plan (several lines).
std::string PlanSummary(const Plan& plan, const JumpRequest& request);

}  // namespace bbq
