// Physical parameters shared by the planner, the controllers and the tests.
// Plain structs with in-class defaults (SI units). Each has a `visit` member that lists its
// fields with name, allowed range and unit (or, for a word, the words allowed: the forms are
// listed in io/config.h); the I/O layer (io/config.h) uses it to load,
// validate and print YAML, so the list below is the single source of truth for a field.
#pragma once

#include <array>
#include <string>

namespace bbq {

// Aliengo data from ../shared/models/aliengo/aliengo.urdf (Unitree, BSD-3).
struct RobotParams {
  double mass = 24.937;            // kg, whole robot incl. rotors (URDF sum)
  double inertia_xx = 0.30;        // kg m^2, composite inertia about the CoM, body frame
  double inertia_yy = 1.06;        // kg m^2 (pitch: the planar model's I), locked robot at take-off
  double inertia_zz = 1.10;        // kg m^2
  double hip_x = 0.2407;           // m, |x| of the hip (abduction) joints in the trunk frame
  double hip_y = 0.051;            // m, |y| of the hip joints
  double thigh_offset_y = 0.0868;  // m, hip joint to thigh joint along y
  double thigh_length = 0.25;      // m
  double calf_length = 0.25;       // m
  double foot_radius = 0.0265;     // m
  double trunk_length = 0.647;     // m, collision box
  double trunk_width = 0.15;       // m
  double trunk_height = 0.112;     // m
  double contact_height = 0.056;   // m, trunk origin to trunk top along body z
  // Whole-robot CoM in the trunk frame (x forward, z up) with the legs in the take-off pose
  // (extended, feet below the hips), measured in the model (tests/sim). The planner's point is
  // the whole-robot CoM; its hips and trunk top are placed from it with this offset, which
  // holds from take-off to the hit (the legs are frozen in between). It is -10.7 mm crouched.
  double takeoff_com_x = 0.0015;   // m
  double takeoff_com_z = -0.0178;  // m
  // Leg links (models/aliengo/aliengo.xml, the URDF with its rotors lumped): mass and CoM in the
  // link's frame (leg_kinematics.h LinkPoint; the sagittal x, z; y is mirrored per side).
  double thigh_mass = 0.771;        // kg
  double thigh_com_x = -0.0046;     // m
  double thigh_com_z = -0.0399;     // m
  double calf_mass = 0.267;         // kg
  double calf_com_x = 0.0022;       // m
  double calf_com_z = -0.1667;      // m
  double hip_thigh_torque_limit = 35.278;  // N m
  double calf_torque_limit = 44.4;         // N m
  double hip_thigh_speed_limit = 20.0;     // rad/s
  double calf_speed_limit = 15.89;         // rad/s

  template <class V>
  void visit(V& v) {
    v("mass", mass, 1.0, 200.0, "kg");
    v("inertia_xx", inertia_xx, 1e-3, 100.0, "kg m^2");
    v("inertia_yy", inertia_yy, 1e-3, 100.0, "kg m^2");
    v("inertia_zz", inertia_zz, 1e-3, 100.0, "kg m^2");
    v("hip_x", hip_x, 0.01, 2.0, "m");
    v("hip_y", hip_y, 0.0, 1.0, "m");
    v("thigh_offset_y", thigh_offset_y, 0.0, 1.0, "m");
    v("thigh_length", thigh_length, 0.01, 2.0, "m");
    v("calf_length", calf_length, 0.01, 2.0, "m");
    v("foot_radius", foot_radius, 0.0, 0.2, "m");
    v("trunk_length", trunk_length, 0.01, 3.0, "m");
    v("trunk_width", trunk_width, 0.01, 3.0, "m");
    v("trunk_height", trunk_height, 0.01, 3.0, "m");
    v("contact_height", contact_height, 0.0, 1.0, "m");
    v("takeoff_com_x", takeoff_com_x, -0.5, 0.5, "m");
    v("takeoff_com_z", takeoff_com_z, -0.5, 0.5, "m");
    v("thigh_mass", thigh_mass, 0.0, 100.0, "kg");
    v("thigh_com_x", thigh_com_x, -1.0, 1.0, "m");
    v("thigh_com_z", thigh_com_z, -1.0, 1.0, "m");
    v("calf_mass", calf_mass, 0.0, 100.0, "kg");
    v("calf_com_x", calf_com_x, -1.0, 1.0, "m");
    v("calf_com_z", calf_com_z, -1.0, 1.0, "m");
    v("hip_thigh_torque_limit", hip_thigh_torque_limit, 0.1, 1000.0, "N m");
    v("calf_torque_limit", calf_torque_limit, 0.1, 1000.0, "N m");
    v("hip_thigh_speed_limit", hip_thigh_speed_limit, 0.1, 1000.0, "rad/s");
    v("calf_speed_limit", calf_speed_limit, 0.1, 1000.0, "rad/s");
  }
};

// ITF tennis ball, and what the robot knows of it (issue #11).
//   sensor   how the robot sees the ball: "perfect" (the paper's: the releaser hands over the
//            exact state at the release time), "mocap" (external motion capture), "camera"
//            (a camera on the trunk, its error model), "camera_render" (that camera rendered
//            and the ball found in the image); the last three: section `sensors` (io/).
//   release  how the ball is let go: "releaser" (the paper's: held still at the case's
//            position, let go with the case's velocity), "hand" (a person: position, time
//            and velocity random, the hand moving before), "toss" (thrown from in front,
//            already flying when first seen); section `releases` (io/).
struct BallParams {
  double mass = 0.057;    // kg
  double radius = 0.0335; // m
  std::string sensor = "perfect";
  std::string release = "releaser";

  template <class V>
  void visit(V& v) {
    v("mass", mass, 1e-4, 10.0, "kg");
    v("radius", radius, 1e-3, 1.0, "m");
    v("sensor", sensor, {"perfect", "mocap", "camera", "camera_render"});
    v("release", release, {"releaser", "hand", "toss"});
  }
};

// The air the ball flies through (model/ball_flight.h). Off: vacuum (the paper's model). On,
// the simulation applies MuJoCo's fluid model to the ball with this density and viscosity, and
// the planner and the ball estimator predict the flight with the quadratic drag of
// drag_coefficient (k = ρ C_d π r² / (2 m)).
struct AirParams {
  bool enabled = false;
  double density = 1.204;          // kg/m³, dry air at 20 °C, sea level
  double viscosity = 1.81e-5;      // Pa s, dynamic viscosity of that air
  double drag_coefficient = 0.55;  // -, tennis ball (Mehta & Pallis 2001)

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("density", density, 0.0, 10.0, "kg/m^3");
    v("viscosity", viscosity, 0.0, 1.0, "Pa s");
    v("drag_coefficient", drag_coefficient, 0.0, 5.0, "-");
  }
};

// Ball–trunk collision law (DESIGN.md §3.1), in the contact frame (n = trunk normal, t = tangent):
//   v+_n = -e v-_n + (1 + e) v_p,n          (momentum, ball mass << robot mass)
//   v+_t = v_p,t + k_t (v-_t - v_p,t)       (k_t = 1: frictionless, tangential speed kept)
// e and k_t are measured in the simulator (tests/sim) and kept here.
struct CollisionParams {
  double restitution = 0.789;      // e, -: the mode of the MuJoCo calibration (tests/sim)
  double tangential_keep = 1.0;    // k_t, -

  template <class V>
  void visit(V& v) {
    v("restitution", restitution, 0.0, 1.0, "-");
    v("tangential_keep", tangential_keep, 0.0, 1.0, "-");
  }
};

struct WorldParams {
  double gravity = 9.81;  // m/s^2, magnitude; gravity points along -z
  double friction = 0.6;  // ground friction coefficient, -

  template <class V>
  void visit(V& v) {
    v("gravity", gravity, 0.0, 100.0, "m/s^2");
    v("friction", friction, 0.01, 5.0, "-");
  }
};

}  // namespace bbq
