// How the ball is let go (config section `releases`; ball.release picks one, model/params.h).
// Pure structs: the release models themselves live in sim/ball_release.h. Every random draw is
// seeded by the episode's sim.seed (sim/randomize.h's hashed streams), so a case row and a seed
// fix the episode.
//
// releaser: the paper's: the ball held still at the case's position, let go at sim.release_time
//   with the case's velocity (no parameters).
// hand: a person drops it. Release point = the case's ball position + an offset uniform in the
//   box ±offset_box (x, y lateral, z); release time uniform in time_window (s, simulation clock;
//   rounded up to a physics step); release velocity = the case's + the hand's + N(0, σ²) per
//   axis, σ = velocity_sigma. Before the release the ball is held kinematically on the hand's
//   smooth path: it moves into place from approach_offset away (smoothstep over
//   approach_duration, ending hold_before before the release) and sways all along with
//   amplitude sway_amplitude (per axis) at sway_hz, random phase per axis; the path passes
//   through the release point at the release time, its velocity there is the hand's.
// toss: thrown from in front of the robot (the target side) at throw_z height, in a lob that
//   comes down through the case's point (plus a lateral offset uniform in ±case_y): its apex
//   is apex_above over the case point, its horizontal speed at the case point `speed`, coming
//   from the direction heading_deg (0: from straight in front, +x; positive: from the left, +y),
//   all uniform in their ranges; the throw point follows (the flight time from throw_z over the
//   apex to the case point times the speed, back along the heading). The ranges are what the
//   planner solves at the case point (|vx| <= ~1.5 m/s, a descent of <= 3 m/s there: `bbq plan
//   --ball 0.3,1.8,-1.0,-3` solves, -1.0,-5 does not), so a lob through the paper's box is thrown
//   from 0.1-1 m in front of it: a throw from 1-3 m needs 3 m/s or a descent of 5+ m/s there.
//   The ball reaches the case point at a time uniform in arrival_window. The throw velocity is
//   solved for the ball flight model of the config (air.enabled: with drag), so the simulated
//   ball passes through the point. Before the throw the ball is held still at the throw point
//   and no sensor sees it (it is in the thrower's hand): the ball is in flight when first seen.
#pragma once

#include <array>

namespace bbq {

struct HandReleaseParams {
  std::array<double, 3> offset_box = {0.03, 0.02, 0.03};         // m, half-widths x, y, z
  std::array<double, 2> time_window = {2.3, 3.0};                // s, release time (robot crouched)
  double velocity_sigma = 0.15;                                  // m/s, per axis
  std::array<double, 3> approach_offset = {-0.10, 0.05, -0.25};  // m, start minus release point
  double approach_duration = 0.8;                                // s, moving into place
  double hold_before = 0.4;                                      // s, in place before the release
  double sway_amplitude = 0.02;                                  // m, per axis
  double sway_hz = 1.0;                                          // Hz

  template <class V>
  void visit(V& v) {
    v("offset_box", offset_box, 0.0, 0.5, "m");
    v("time_window", time_window, 0.0, 600.0, "s");
    v("velocity_sigma", velocity_sigma, 0.0, 2.0, "m/s");
    v("approach_offset", approach_offset, -2.0, 2.0, "m");
    v("approach_duration", approach_duration, 0.01, 10.0, "s");
    v("hold_before", hold_before, 0.0, 10.0, "s");
    v("sway_amplitude", sway_amplitude, 0.0, 0.2, "m");
    v("sway_hz", sway_hz, 0.0, 10.0, "Hz");
  }
};

struct TossReleaseParams {
  std::array<double, 2> speed = {0.2, 1.0};           // m/s, horizontal, at the case point
  std::array<double, 2> heading_deg = {-20.0, 20.0};  // deg, where the ball comes from
  std::array<double, 2> apex_above = {0.1, 0.4};      // m, apex over the case point
  std::array<double, 2> throw_z = {1.0, 1.5};         // m, height of the throw point
  double case_y = 0.02;                               // m, lateral offset bound at the case point
  std::array<double, 2> arrival_window = {3.6, 4.1};  // s, when the ball reaches the case point

  template <class V>
  void visit(V& v) {
    v("speed", speed, 0.0, 10.0, "m/s");
    v("heading_deg", heading_deg, -90.0, 90.0, "deg");
    v("apex_above", apex_above, 0.0, 30.0, "m");
    v("throw_z", throw_z, 0.1, 5.0, "m");
    v("case_y", case_y, 0.0, 0.5, "m");
    v("arrival_window", arrival_window, 0.0, 600.0, "s");
  }
};

struct ReleaseParams {
  HandReleaseParams hand;
  TossReleaseParams toss;

  template <class V>
  void visit(V& v) {
    v.section("hand", hand);
    v.section("toss", toss);
  }
};

}  // namespace bbq
