// Controller parameters (stand, jump MPC, flight, land). Pure structs, SI units.
// One sub-struct per controller, each with its own `visit` and its own YAML section under
// `control:`; add a new controller's section below the others and list it in ControlParams.
#pragma once

#include <array>
#include <string>

#include "bbq/control/jump_mpc_params.h"
#include "bbq/model/params.h"

namespace bbq {

// Stand controller (control/stand.h): joint PD to a time-parametrised joint trajectory plus
// gravity compensation tau = -J^T R^T f, f = (0, 0, m g / 4) per foot in W.
struct StandParams {
  // Poses as the hip-to-foot height (thigh joint to foot-sphere centre), foot straight below
  // the thigh joint (LegKinematics::StandJoints), given as a share of the robot's leg length
  // l1 + l2 (Aliengo, 0.5 m: 0.35 m and 0.25 m; DESIGN.md §6).
  double stand_fraction = 0.7;   // -, nominal stance
  double crouch_fraction = 0.5;  // -, crouched waiting pose the jump starts from
  double rise_time = 1.0;       // s, from the initial joints to the stance
  double hold_time = 0.3;       // s, in the stance before lowering
  double lower_time = 0.8;      // s, stance to crouch; then the crouch is held indefinitely
  double gravity_ramp_time = 0.0;  // s, feed-forward weight ramps 0 -> 1 from the start
  // Level the trunk: the reference foot positions are rotated by the measured roll and pitch
  // (stand.h), so the legs push the trunk level instead of holding joint angles.
  bool level_feedback = true;
  // Time constant (s) of the low-pass on the roll and pitch the levelling uses. The levelling
  // corrects a static tilt (the robot's mass is not symmetric: -5.5 mm/m of roll without it);
  // on the raw angles it closed a fast loop that oscillated in roll at 16 ms latency and
  // above (measured). 0: raw angles.
  double level_filter = 0.2;
  // Gains: stiffer gains level better without latency but oscillate at 8 ms (roll/hip mode).
  std::array<double, 3> kp = {40.0, 100.0, 100.0};  // N m/rad, [hip, thigh, calf]
  std::array<double, 3> kd = {1.5, 2.5, 2.5};       // N m s/rad

  double StandHeight(const RobotParams& robot) const { return stand_fraction * robot.leg_length(); }
  double CrouchHeight(const RobotParams& robot) const {
    return crouch_fraction * robot.leg_length();
  }

  template <class V>
  void visit(V& v) {
    v("stand_fraction", stand_fraction, 0.2, 0.95, "-");
    v("crouch_fraction", crouch_fraction, 0.2, 0.95, "-");
    v("rise_time", rise_time, 0.01, 10.0, "s");
    v("hold_time", hold_time, 0.0, 10.0, "s");
    v("lower_time", lower_time, 0.01, 10.0, "s");
    v("gravity_ramp_time", gravity_ramp_time, 0.0, 10.0, "s");
    v("level_feedback", level_feedback);
    v("level_filter", level_filter, 0.0, 10.0, "s");
    v("kp", kp, 0.0, 1000.0, "N m/rad");
    v("kd", kd, 0.0, 100.0, "N m s/rad");
  }
};

// Flight controller (control/flight.h): joint PD freeze from take-off to t_hit + delay, then a
// Cartesian impedance moving the feet to landing positions held in the heading frame H
// (W rotated by the take-off yaw); positions relative to the base origin.
struct FlightParams {
  double impedance_delay = 0.03;  // s, after the planned t_hit before the feet swing out
  std::array<double, 3> freeze_kp = {60.0, 60.0, 60.0};  // N m/rad, [hip, thigh, calf]
  std::array<double, 3> freeze_kd = {2.0, 2.0, 2.0};     // N m s/rad
  std::array<double, 3> impedance_kp = {500.0, 500.0, 500.0};  // N/m, [x, y, z] in B
  std::array<double, 3> impedance_kd = {15.0, 15.0, 15.0};     // N s/m
  // The landing feet, in H relative to the base origin (z: as at take-off), are under the
  // thigh joints: (±hip_x, ±(hip_y + thigh_offset_y)) of the robot (FlightController::Begin).
  double swing_time = 0.1;  // s, blend from the feet at the switch to the targets (0: a step)
  // The swing's frame H turns with the trunk's roll (flight.h). Held level, the legs' swing
  // sideways turns the trunk the other way (angular momentum), which moves the targets further:
  // after sideways jumps at up to 0.6 m/s (balls 5-12 cm aside, 8 ms) the trunk rolled by
  // 0.28-0.53 rad after the landing, 0.15-0.36 with it, and the 12 cm one then fell (measured).
  // Off by default: at 0.3 m/s the 200 hand drops land the same either way, and at 12-16 ms of
  // true latency (the Monte Carlo) the roll it follows comes late: 36 of 2000 episodes fell
  // against 23 with it off (of the 18 that fell with it and not before, 17 stand with it off).
  bool swing_follows_roll = false;
  // The attitude servo of the freeze (flight.h), [roll (hips), pitch (thighs)]; a gain of 0
  // turns that axis off. Measured without it: on Table I at 0 and 8 ms the roll at the hit
  // −2.9 to +0.1 mrad from the plan's, the pitch −0.7 to +5.7 mrad; with it the roll within
  // 1.1 mrad. Pitch 50 vs 100: Table I median 0.8 vs 1.3 cm (100 leaves the pitch within
  // ±1.6 mrad and lands 1-3 cm short: a bias of the hit of its own that the kick offset), at
  // 16 ms median 5.4 vs 4.3 cm, Monte Carlo (2000 cases, every randomised factor) 79.7 vs
  // 81.8 %: 100, for the robot that is not the model. Roll 60 overshot at 16 ms.
  std::array<double, 2> attitude_servo_gain = {30.0, 100.0};  // 1/s
  double attitude_servo_lag = 0.02;                          // s, τ_s: the joint servo's lag
  std::array<double, 2> attitude_servo_max = {0.05, 0.15};   // rad, |δ_φ|, |δ_θ|

  template <class V>
  void visit(V& v) {
    v("impedance_delay", impedance_delay, 0.0, 2.0, "s");
    v("freeze_kp", freeze_kp, 0.0, 1000.0, "N m/rad");
    v("freeze_kd", freeze_kd, 0.0, 100.0, "N m s/rad");
    v("impedance_kp", impedance_kp, 0.0, 20000.0, "N/m");
    v("impedance_kd", impedance_kd, 0.0, 2000.0, "N s/m");
    v("swing_time", swing_time, 0.0, 2.0, "s");
    v("swing_follows_roll", swing_follows_roll);
    v("attitude_servo_gain", attitude_servo_gain, 0.0, 1000.0, "1/s");
    v("attitude_servo_lag", attitude_servo_lag, 0.0, 0.5, "s");
    v("attitude_servo_max", attitude_servo_max, 0.0, 0.5, "rad");
  }
};

// Landing controller (control/land.h): on first contact a damping joint PD holding the
// touchdown joints (plus gravity compensation m g / n_contact per stance foot), then a squat to
// the rest pose with the stand controller's law, held.
struct LandParams {
  double damp_time = 0.15;  // s, damping phase after the first contact
  // Soft in position, so the legs do not spring the trunk back up (measured in bbq sim at 0 and
  // 8 ms latency: 60 N m/rad bounced feet off the ground after the damping, 30 did not).
  std::array<double, 3> damp_kp = {30.0, 30.0, 30.0};  // N m/rad, [hip, thigh, calf]
  std::array<double, 3> damp_kd = {3.0, 4.0, 4.0};     // N m s/rad
  bool damp_gravity_compensation = true;
  double squat_time = 0.5;    // s, joints from the end of damping to the rest pose
  // Hip-to-foot height of the rest squat (StandJoints) as a share of the leg length l1 + l2.
  double rest_fraction = 0.5;                             // -
  std::array<double, 3> squat_kp = {40.0, 100.0, 100.0};  // N m/rad
  std::array<double, 3> squat_kd = {1.5, 2.5, 2.5};       // N m s/rad
  // Level the trunk as the stand controller does. Off: equal joints on flat ground already
  // level the trunk, and levelling from the landing pitch (~0.15 rad) at once jerked the legs
  // (measured at 8 ms latency: pitch rate peaks 2 rad/s with it, 1 rad/s without).
  bool squat_level_feedback = false;
  // The squat by the convex MPC (jump_mpc's parameters) tracking a CoM reference eased to the
  // rest height, level, at rest; false: the joint-space PD squat above. The rest pose is held
  // by the PD law either way.
  bool squat_mpc = true;
  // s, how often the squat MPC solves its QP (0: every tick). Between solves each tick applies
  // the last solve's forces for its knot, mapped to torques at the measured state (JumpMpc::
  // Compute with this resolve period): the squat tracks a slow reference, and its QPs were
  // two thirds of the episode's controller CPU at every tick.
  double squat_mpc_period = 0.01;

  double RestHeight(const RobotParams& robot) const { return rest_fraction * robot.leg_length(); }

  template <class V>
  void visit(V& v) {
    v("damp_time", damp_time, 0.0, 5.0, "s");
    v("damp_kp", damp_kp, 0.0, 1000.0, "N m/rad");
    v("damp_kd", damp_kd, 0.0, 100.0, "N m s/rad");
    v("damp_gravity_compensation", damp_gravity_compensation);
    v("squat_time", squat_time, 0.01, 10.0, "s");
    v("rest_fraction", rest_fraction, 0.2, 0.95, "-");
    v("squat_kp", squat_kp, 0.0, 1000.0, "N m/rad");
    v("squat_kd", squat_kd, 0.0, 100.0, "N m s/rad");
    v("squat_level_feedback", squat_level_feedback);
    v("squat_mpc", squat_mpc);
    v("squat_mpc_period", squat_mpc_period, 0.0, 0.1, "s");
  }
};

// Episode logic (control/phase_machine.h): planning time, take-off and landing detection.
struct PhaseParams {
  // The planning-latency model: when, after the release, the plan becomes available to the
  // controllers (simulated time; the host's wall clock never enters an episode).
  //   "modelled"  max(the plan's work (Plan::work) at the costs below, planning_budget): as on
  //               hardware, a plan acts only after it was computed, but the computing time is
  //               modelled from what the solver did, so the episode is the same on every
  //               machine, however fast or busy, and in every build (sanitizers included).
  //               The costs are this planner's on the 2-core reference machine (`bbq bench
  //               planner` prints the fit for the machine it runs on beside them).
  //   "measured"  max(the plan's measured thread-CPU time, planning_budget): the episode
  //               depends on this machine's speed once a solve costs more than its floor
  //               (a study of the host's own planning time).
  //   "fixed"     planning_latency_fixed, whatever the solve cost (tests, studies of a given
  //               planning delay).
  // A re-plan's latency is the same model with replan.budget as its floor (ReplanLatency).
  std::string planning_latency = "modelled";
  double planning_budget = 0.08;         // s, floor of the modelled or measured latency
  double planning_latency_fixed = 0.08;  // s
  // "modelled": ms per run (set-up, checks) and per iteration of each solver.
  double cost_per_fast_solve_ms = 0.05;
  double cost_per_ipopt_solve_ms = 1.7;
  double cost_per_fast_iteration_ms = 0.1;
  double cost_per_ipopt_iteration_ms = 0.73;
  // Take-off: all feet off the ground from t_takeoff - takeoff_window on, or t >= t_takeoff.
  double takeoff_window = 0.03;    // s
  // Landing: a foot contact at least min_flight_time after all feet left the ground (or any
  // contact once t >= t_hit if they never did).
  double min_flight_time = 0.05;   // s
  // The loop latency the controllers compensate (commands act this long after the measurement
  // they come from): the jump MPC predicts the state over it, and the stance ends (time
  // trigger) this much before t_takeoff so that the flight torques arrive at take-off.
  // < 0: the simulated latency (sim.latency_ms), i.e. the latency is known, as on hardware
  // where it is measured.
  double command_latency = -1.0;   // s

  template <class V>
  void visit(V& v) {
    v("planning_latency", planning_latency, {"modelled", "measured", "fixed"});
    v("planning_budget", planning_budget, 0.0, 5.0, "s");
    v("planning_latency_fixed", planning_latency_fixed, 0.0, 5.0, "s");
    v("cost_per_fast_solve_ms", cost_per_fast_solve_ms, 0.0, 1e3, "ms");
    v("cost_per_ipopt_solve_ms", cost_per_ipopt_solve_ms, 0.0, 1e3, "ms");
    v("cost_per_fast_iteration_ms", cost_per_fast_iteration_ms, 0.0, 1e3, "ms");
    v("cost_per_ipopt_iteration_ms", cost_per_ipopt_iteration_ms, 0.0, 1e3, "ms");
    v("takeoff_window", takeoff_window, 0.0, 1.0, "s");
    v("min_flight_time", min_flight_time, 0.0, 2.0, "s");
    v("command_latency", command_latency, -1.0, 0.1, "s");
  }
};

// Re-planning (control/phase_machine.h PhaseMachine::Replan; the estimated ball's loop,
// system/closed_loop.h). Only with a ball sensor other than "perfect": the perfect ball is
// planned once at the release, as in the paper.
struct ReplanParams {
  // false: one plan at the first trusted estimate (no re-plan).
  bool enabled = true;
  // s, least time between two re-plans (0: at every new estimate the planner is free for).
  double period = 0.0;
  // s, a re-plan acts this long after it starts at the least (ReplanLatency): the floor of
  // its modelled or measured time, its whole latency ("fixed").
  double budget = 0.003;
  // s: a stance re-plan must act at least this long (plus the command latency) before the
  // take-off of both the current and the new plan, or it is late (refused).
  double min_stance_left = 0.03;
  // A re-plan whose warm start fails tries the planner's cold attempts too (true), or keeps
  // the last good plan at once (false: its time stays that of one warm solve; the cold
  // attempts made the hand drops' p99 re-plan time 10.5 ms, median 0.6 ms).
  bool cold_fallback = false;
  // A re-plan's iteration budget over all its solves (JumpPlanner::SolveWarm max_iterations;
  // the drag correction's second solve included); spent, the re-plan fails and the last good
  // plan stays. 0: none (planner.max_iterations per solve). 10 bounds a re-plan's modelled
  // cost near 1 ms (hand200: re-plan CPU p99 2.48 -> 1.06 ms, 99 of 100 successes kept); 8
  // made it 0.99 ms, but a re-plan it stopped in the stance left the next switch a larger
  // torque step than any tick's (tests/sim/replan_test.cc).
  int max_iterations = 10;

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
    v("period", period, 0.0, 1.0, "s");
    v("budget", budget, 0.0, 1.0, "s");
    v("min_stance_left", min_stance_left, 0.0, 1.0, "s");
    v("cold_fallback", cold_fallback);
    v("max_iterations", max_iterations, 0, 100000, "-");
  }
};

struct ControlParams {
  StandParams stand;
  JumpMpcParams jump_mpc;
  FlightParams flight;
  LandParams land;
  PhaseParams phases;
  ReplanParams replan;

  template <class V>
  void visit(V& v) {
    v.section("stand", stand);
    v.section("jump_mpc", jump_mpc);
    v.section("flight", flight);
    v.section("land", land);
    v.section("phases", phases);
    v.section("replan", replan);
  }
};

}  // namespace bbq
