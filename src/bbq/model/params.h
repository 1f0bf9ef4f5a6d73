// Physical parameters shared by the planner, the controllers and the tests.
// Plain structs with in-class defaults (SI units). Each has a `visit` member that lists its
// fields with name, allowed range and unit (or, for a word, the words allowed: the forms are
// listed in system/config.h); the configuration (system/config.h) uses it to load,
// validate and print YAML, so the list below is the single source of truth for a field.
#pragma once

#include <array>
#include <limits>
#include <string>

namespace bbq {

// The robot's rigid-body tree (models/<name>/robot.yaml, section robot.bodies: the bodies of the
// MJCF, the URDF's links on fixed joints lumped into them), read by model/centroidal.h. Body
// frames: the trunk's is B (the URDF trunk frame); a leg body's frame has its origin at its
// joint's centre and is parallel to its parent's frame at q = 0 (the URDF's moving joints carry
// no rotation), turned by q about `axis` (right hand). Unset figures are NaN (as RobotParams').
struct RobotBodyParams {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double mass = kUnset;                                  // kg
  std::array<double, 3> com = {kUnset, kUnset, kUnset};  // m, CoM in the body frame
  // kg m^2, inertia about the CoM in body axes: [xx, yy, zz, xy, xz, yz].
  std::array<double, 6> inertia = {kUnset, kUnset, kUnset, kUnset, kUnset, kUnset};

  template <class V>
  void visit(V& v) {
    v("mass", mass, 0.0, 200.0, "kg");
    v("com", com, -2.0, 2.0, "m");
    v("inertia", inertia, -100.0, 100.0, "kg m^2");
  }
};

// A leg body (hip, thigh or calf) with the joint it turns on.
struct RobotLinkParams {
  static constexpr double kUnset = RobotBodyParams::kUnset;
  std::array<double, 3> origin = {kUnset, kUnset, kUnset};  // m, body frame in the parent's
  std::array<double, 3> axis = {kUnset, kUnset, kUnset};    // -, unit, in the body frame
  RobotBodyParams body;

  template <class V>
  void visit(V& v) {
    v("origin", origin, -2.0, 2.0, "m");
    v("axis", axis, -1.0, 1.0, "-");
    body.visit(v);
  }
};

// The trunk and the 12 leg bodies; leg body 3 i + j is joint 3 i + j's (legs FR, FL, RR, RL;
// hip, thigh, calf: control/robot_state.h), its parent the trunk (j = 0) or leg body 3 i + j - 1.
struct RobotBodiesParams {
  static constexpr int kNumLinks = 12;
  static constexpr std::array<const char*, kNumLinks> kLinkNames = {
      "FR_hip", "FR_thigh", "FR_calf", "FL_hip", "FL_thigh", "FL_calf",
      "RR_hip", "RR_thigh", "RR_calf", "RL_hip", "RL_thigh", "RL_calf"};
  RobotBodyParams trunk;
  std::array<RobotLinkParams, kNumLinks> links;

  template <class V>
  void visit(V& v) {
    v.section("trunk", trunk);
    for (int k = 0; k < kNumLinks; ++k) v.section(kLinkNames[k], links[k]);
  }
};

// The robot's description: models/<name>/robot.yaml, generated from the robot's URDF by
// models/gen_robot.py and loaded under the `robot:` section by system/config.h
// (LoadConfigOrDefault); every other robot figure of the planner, the controllers and the
// simulation is derived from these (docs: README "Robots"). No robot's number is written here: a
// RobotParams that was not loaded holds NaN, which every consumer's first use turns into NaN and
// the loader refuses.
struct RobotParams {
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  using Range = std::array<double, 2>;

  std::string name = "aliengo";  // models/<name>/: the robot of every verb (--robot)
  double mass = kUnset;          // kg, whole robot incl. rotors (URDF sum)
  // Composite inertia about the whole-robot CoM, body frame, with the legs in the take-off pose
  // (feet below the hips, hip-to-foot 0.8 of the leg length): the locked robot in flight; yy is
  // the planar model's pitch inertia.
  double inertia_xx = kUnset;      // kg m^2
  double inertia_yy = kUnset;      // kg m^2
  double inertia_zz = kUnset;      // kg m^2
  double hip_x = kUnset;           // m, |x| of the hip (abduction) joints in the trunk frame
  double hip_y = kUnset;           // m, |y| of the hip joints
  double thigh_offset_y = kUnset;  // m, hip joint to thigh joint along y
  double thigh_length = kUnset;    // m
  double calf_length = kUnset;     // m
  double foot_radius = kUnset;     // m
  double trunk_length = kUnset;    // m, collision box
  double trunk_width = kUnset;     // m
  double trunk_height = kUnset;    // m
  double contact_height = kUnset;  // m, trunk origin to trunk top along body z
  // Whole-robot CoM in the trunk frame (x forward, z up) with the legs in the take-off pose
  // (above). The planner's point is the whole-robot CoM; its hips and trunk top are placed from
  // it with this offset, which holds from take-off to the hit (the legs are frozen in between).
  double takeoff_com_x = kUnset;  // m
  double takeoff_com_z = kUnset;  // m
  // Leg links (the MJCF: the URDF with its rotors lumped): mass and CoM in the link's frame
  // (leg_kinematics.h LinkPoint; the sagittal x, z; y is mirrored per side).
  double thigh_mass = kUnset;                  // kg
  double thigh_com_x = kUnset;                 // m
  double thigh_com_z = kUnset;                 // m
  double calf_mass = kUnset;                   // kg
  double calf_com_x = kUnset;                  // m
  double calf_com_z = kUnset;                  // m
  double hip_thigh_torque_limit = kUnset;      // N m
  double calf_torque_limit = kUnset;           // N m
  double hip_thigh_speed_limit = kUnset;       // rad/s
  double calf_speed_limit = kUnset;            // rad/s
  Range hip_range = {kUnset, kUnset};          // rad, joint range (URDF)
  Range thigh_front_range = {kUnset, kUnset};  // rad (a continuous joint: +-2 pi)
  Range thigh_rear_range = {kUnset, kUnset};   // rad
  Range calf_range = {kUnset, kUnset};         // rad
  // Reflected rotor inertia of each joint (the gearbox's: rotor inertia x ratio^2), the MJCF's
  // armature; the jump MPC's leg model uses the same.
  double armature_hip_thigh = kUnset;  // kg m^2
  double armature_calf = kUnset;       // kg m^2
  // The whole-robot CoM in the trunk frame in the crouch pose (hip-to-foot 0.5 of the leg
  // length), the pose the robot waits in.
  double crouch_com_x = kUnset;  // m
  double crouch_com_z = kUnset;  // m
  // The rigid-body tree (above): what the centroidal state estimate is computed from
  // (model/centroidal.h).
  RobotBodiesParams bodies;

  double leg_length() const { return thigh_length + calf_length; }  // m, l1 + l2

  template <class V>
  void visit(V& v) {
    v("name", name, {"aliengo", "go2"});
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
    v("hip_range", hip_range, -6.3, 6.3, "rad");
    v("thigh_front_range", thigh_front_range, -6.3, 6.3, "rad");
    v("thigh_rear_range", thigh_rear_range, -6.3, 6.3, "rad");
    v("calf_range", calf_range, -6.3, 6.3, "rad");
    v("armature_hip_thigh", armature_hip_thigh, 0.0, 1.0, "kg m^2");
    v("armature_calf", armature_calf, 0.0, 1.0, "kg m^2");
    v("crouch_com_x", crouch_com_x, -0.5, 0.5, "m");
    v("crouch_com_z", crouch_com_z, -0.5, 0.5, "m");
    v.section("bodies", bodies);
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
