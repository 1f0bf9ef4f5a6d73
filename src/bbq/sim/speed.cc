#include "bbq/sim/speed.h"

#include <cmath>
#include <stdexcept>

#include "bbq/model/cpu_clock.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/simulation.h"

namespace bbq {
namespace {}  // namespace

SteppingCost MeasureBareStepping(const SimSetup& setup, double sim_seconds) {
  if (!(sim_seconds > 0.0 && sim_seconds <= 600.0))
    throw std::invalid_argument("MeasureBareStepping: sim_seconds must be in (0, 600]");
  const Simulation sim(setup);  // the configured model (not timed)
  const mjModel* m = sim.handles().m;
  mjData* d = mj_makeData(m);
  mj_resetData(m, d);  // qpos0, zero control
  const long steps = static_cast<long>(std::ceil(sim_seconds / m->opt.timestep - 1e-9));
  double contacts = 0.0, constraints = 0.0;
  const double cpu0 = ThreadCpuSeconds();
  for (long n = 0; n < steps; ++n) {
    mj_step(m, d);
    contacts += d->ncon;
    constraints += d->nefc;
  }
  SteppingCost c;
  c.cpu_s = ThreadCpuSeconds() - cpu0;
  c.sim_time_s = d->time;
  c.steps = steps;
  c.mean_contacts = contacts / steps;
  c.mean_constraints = constraints / steps;
  mj_deleteData(d);
  return c;
}

std::string MujocoVersion() {
  return mj_versionString();
}

}  // namespace bbq
