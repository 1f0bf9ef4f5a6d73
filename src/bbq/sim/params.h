// Simulation parameters (MuJoCo harness). Pure struct: no MuJoCo here, so io/ can load it.
#pragma once

#include <string>

namespace bbq {

struct SimParams {
  double timestep = 0.0005;    // s, MuJoCo step (ball impacts need <= 0.5 ms, DESIGN.md §6)
  double control_dt = 0.001;   // s, control loop period (1 kHz)
  double latency_ms = 0.0;     // ms, sensor-to-actuator loop latency
  int seed = 1;                // -, seed of the sensor noise
  double duration = 4.0;       // s, longest episode (simulated time)

  template <class V>
  void visit(V& v) {
    v("timestep", timestep, 1e-5, 0.01, "s");
    v("control_dt", control_dt, 1e-4, 0.05, "s");
    v("latency_ms", latency_ms, 0.0, 20.0, "ms");
    v("seed", seed, 0, 1000000000, "-");
    v("duration", duration, 0.01, 600.0, "s");
  }
};

}  // namespace bbq
