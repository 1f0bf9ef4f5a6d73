// Controller parameters (stand, jump MPC, flight, land). Pure struct, SI units.
#pragma once

namespace bbq {

struct ControlParams {
  template <class V>
  void visit(V&) {}
};

}  // namespace bbq
