// The simulation's speed yardstick (issue #12 "Simulation speed", "Throughput"): the CPU cost
// of bare MuJoCo stepping, against which an episode's cost is stated as a ratio measured on the
// same machine (machines differ; a ratio survives the load of a shared machine).
#pragma once

#include <string>

#include "bbq/sim/sim_setup.h"

namespace bbq {

struct SteppingCost {
  double sim_time_s = 0.0;                             // s, simulated
  long steps = 0;                                      // physics steps of setup.sim.timestep
  double cpu_s = 0.0;                                  // s, thread CPU of the stepping alone
  double mean_contacts = 0.0, mean_constraints = 0.0;  // MuJoCo ncon, nefc after each step
  // s of thread CPU per s simulated (0 if nothing was stepped).
  double CpuPerSimSecond() const { return sim_time_s > 0 ? cpu_s / sim_time_s : 0.0; }
};

// Bare stepping, as `mujoco-testspeed models/aliengo/scene.xml` does it: the scene of
// config.sim.scene with the config applied as Simulation loads it (timestep, solver, contact
// parameters...), from the model's initial state (qpos0: robot 0.5 m up with straight legs, ball
// at 1.8 m; both fall and come to rest on the floor), zero control, no controller, no noise, no
// checks: mj_step alone for ceil(sim_seconds / timestep) steps. Loading the model is not timed.
// Throws std::runtime_error as Simulation's constructor, std::invalid_argument for
// sim_seconds <= 0 or > 600.
SteppingCost MeasureBareStepping(const SimSetup& setup, double sim_seconds);

// The MuJoCo library's version, e.g. "2.2.2".
std::string MujocoVersion();

}  // namespace bbq
