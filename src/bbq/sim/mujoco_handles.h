// Internal to src/bbq/sim: raw MuJoCo handles of a Simulation (for the renderer and tests that
// need to look inside). Including this header includes mujoco.h.
#pragma once

#include <mujoco/mujoco.h>

#include "bbq/sim/simulation.h"

namespace bbq {

struct Simulation::Handles {
  mjModel* m = nullptr;  // the true model (the nominal one without a truth)
  mjData* d = nullptr;
};

// Routes MuJoCo's global warning callback to stderr (instead of MUJOCO_LOG.TXT), unless the
// program installed a handler of its own (the tests': tests/mujoco_warnings.h). Idempotent.
// (mju_error keeps MuJoCo's default: print and exit; throwing through C frames is not safe.)
void InstallMujocoHandlers();

// Count of all MuJoCo warnings recorded in `d` (mjData::warning) and a readable summary.
int MujocoWarningCount(const mjData* d);
std::string MujocoWarningText(const mjData* d);

}  // namespace bbq
