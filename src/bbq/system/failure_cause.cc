#include "bbq/system/failure_cause.h"

namespace bbq {

const char* ToString(FailureCause cause) {
  switch (cause) {
    case FailureCause::kNone:
      return "none";
    case FailureCause::kSimulationError:
      return "simulation_error";
    case FailureCause::kPlanInfeasible:
      return "plan_infeasible";
    case FailureCause::kPlanLate:
      return "plan_late";
    case FailureCause::kMissedHit:
      return "missed_hit";
    case FailureCause::kSecondContact:
      return "second_contact";
    case FailureCause::kFell:
      return "fell";
    case FailureCause::kLandingBeyondRadius:
      return "landing_beyond_radius";
  }
  return "unknown";
}

FailureCause ClassifyEpisode(const EpisodeOutcome& o) {
  if (o.simulation_fault || o.mujoco_warnings > 0) return FailureCause::kSimulationError;
  if (!o.plan_usable) return FailureCause::kPlanInfeasible;
  if (o.plan_late) return FailureCause::kPlanLate;
  if (!o.jumped || !o.hit) return FailureCause::kMissedHit;
  if (o.second_contact) return FailureCause::kSecondContact;
  if (!o.upright || !o.joints_within_limits) return FailureCause::kFell;
  // NaN (no landing) fails the comparison too.
  if (!(o.landing_error_m <= o.success_radius)) return FailureCause::kLandingBeyondRadius;
  return FailureCause::kNone;
}

}  // namespace bbq
