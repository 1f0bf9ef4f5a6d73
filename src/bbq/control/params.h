// Controller parameters (stand, jump MPC, flight, land). Pure structs, SI units.
// One sub-struct per controller, each with its own `visit` and its own YAML section under
// `control:`; add a new controller's section below the others and list it in ControlParams.
#pragma once

#include <array>

namespace bbq {

// Stand controller (control/stand.h): joint PD to a time-parametrised joint trajectory plus
// gravity compensation tau = -J^T R^T f, f = (0, 0, m g / 4) per foot in W.
struct StandParams {
  // Poses as the hip-to-foot height (thigh joint to foot-sphere centre, m), foot straight
  // below the thigh joint (LegKinematics::StandJoints).
  double stand_height = 0.35;   // m, nominal stance
  double crouch_height = 0.25;  // m, crouched waiting pose the jump starts from (DESIGN.md §6)
  double rise_time = 1.0;       // s, from the initial joints to the stance
  double hold_time = 0.3;       // s, in the stance before lowering
  double lower_time = 0.8;      // s, stance to crouch; then the crouch is held indefinitely
  double gravity_ramp_time = 0.0;  // s, feed-forward weight ramps 0 -> 1 from the start
  // Level the trunk: the reference foot positions are rotated by the measured roll and pitch
  // (stand.h), so the legs push the trunk level instead of holding joint angles.
  bool level_feedback = true;
  // Gains: stable with loop latency up to ~12 ms (unstable at 20 ms); stiffer gains level
  // better without latency but oscillate at 8 ms (roll/hip mode).
  std::array<double, 3> kp = {40.0, 100.0, 100.0};  // N m/rad, [hip, thigh, calf]
  std::array<double, 3> kd = {1.5, 2.5, 2.5};       // N m s/rad

  template <class V>
  void visit(V& v) {
    v("stand_height", stand_height, 0.1, 0.5, "m");
    v("crouch_height", crouch_height, 0.1, 0.5, "m");
    v("rise_time", rise_time, 0.01, 10.0, "s");
    v("hold_time", hold_time, 0.0, 10.0, "s");
    v("lower_time", lower_time, 0.01, 10.0, "s");
    v("gravity_ramp_time", gravity_ramp_time, 0.0, 10.0, "s");
    v("level_feedback", level_feedback);
    v("kp", kp, 0.0, 1000.0, "N m/rad");
    v("kd", kd, 0.0, 100.0, "N m s/rad");
  }
};

struct ControlParams {
  StandParams stand;

  template <class V>
  void visit(V& v) {
    v.section("stand", stand);
  }
};

}  // namespace bbq
