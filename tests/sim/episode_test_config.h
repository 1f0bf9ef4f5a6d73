// The configuration of closed-loop episodes in tests: the shipped default, planned without the
// production CPU-time budget and with a fixed planning latency (the planning budget), so the
// episode is the same in a Release and in a Debug + ASan/UBSan build, on any machine. In a
// Release build the default model gives the same episode (its solves take far less than the
// budget): tests/sim/determinism_test.cc runs that model.
#pragma once

#include "../test_setup.h"
#include "bbq/system/config.h"

namespace bbq::testing {

inline Config EpisodeTestConfig(const std::string& robot = "") {
  Config c = LoadConfigOrDefault("", robot);
  c.planner.max_cpu_s = kNoTimeLimit;
  c.control.phases.planning_latency = "fixed";
  c.control.phases.planning_latency_fixed = c.control.phases.planning_budget;
  return c;
}

}  // namespace bbq::testing
