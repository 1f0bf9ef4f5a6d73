#include "bbq/sim/sim_setup.h"

namespace bbq {

BallFlight BallFlightOf(const SimSetup& s) {
  if (!s.air.enabled) return BallFlight{s.world.gravity, 0.0};
  return BallFlight::FromAir(s.world.gravity, s.air.density, s.air.drag_coefficient, s.ball.radius,
                             s.ball.mass);
}

}  // namespace bbq
