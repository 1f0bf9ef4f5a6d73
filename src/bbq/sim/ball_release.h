// The ball's true motion up to its release (ball.release, sim/release_params.h states the
// models): a pure function of (config, the case's release state, sim.seed). No MuJoCo here; the
// Simulation holds the ball on HeldPosition / HeldVelocity until release.time, then lets it fly.
//
// Random draws: EpisodeUniform(sim.seed, "release.<model>.<name>", index) (sim/randomize.h), a
// stream of their own, independent of the robot's sensor noise and of the ball sensors.
//
// Frames: W (x forward, y left, z up). Times: the simulation clock, s.
#pragma once

#include <Eigen/Core>

#include "bbq/model/ball_flight.h"
#include "bbq/model/ball_release.h"  // BallRelease: times on the simulation clock
#include "bbq/sim/sim_setup.h"

namespace bbq {

struct ReleaseMotion {
  enum class Kind { kReleaser, kHand, kToss };
  Kind kind = Kind::kReleaser;
  // The true release: when the ball is let go (hand, releaser) or thrown (toss), where, and its
  // velocity then. time is on the physics step grid for hand and toss (rounded up).
  BallRelease release;
  // What ball.sensor = perfect tells the robot (the paper's releaser: the state and time the
  // planner starts from): releaser: the case's release as given (today's path; a randomised
  // truth's release offsets are not told); hand: the true release; toss: the state the ball
  // passes the case point with (position, velocity, time).
  BallRelease told;
  // s: no ball sensor sees the ball before this time (toss: the throw; else 0).
  double visible_from = 0.0;

  // The hand's path (kind kHand; sim/release_params.h): held position and velocity at t <=
  // release.time: p = release.p_W + approach (1 − S(x)) + A ∘ (sin(ω t + φ) − sin(ω t_r + φ)),
  // x = (t − approach_t0) / approach_duration, S the quintic smoothstep (0 below 0, 1 above 1).
  // Other kinds: the release position, still.
  Eigen::Vector3d approach = Eigen::Vector3d::Zero();         // m
  Eigen::Vector3d sway_amplitude = Eigen::Vector3d::Zero();   // m
  Eigen::Vector3d sway_phase = Eigen::Vector3d::Zero();       // rad
  double sway_omega = 0.0;                                    // rad/s
  double approach_t0 = 0.0, approach_duration = 1.0;          // s
  Eigen::Vector3d hand_velocity = Eigen::Vector3d::Zero();    // m/s, HeldVelocity(release.time)
  Eigen::Vector3d random_velocity = Eigen::Vector3d::Zero();  // m/s, the N(0, σ²) part
  double apex_z = 0.0;  // m, toss: the lob's apex height (vacuum's)

  Eigen::Vector3d HeldPosition(double t) const;
  Eigen::Vector3d HeldVelocity(double t) const;
};

// The motion of ball.release for the case's release state `case_release` (its position,
// velocity, and for the releaser its time; the hand and the toss draw their own times).
// Throws std::invalid_argument for an inconsistent `releases` section (a window with lo > hi,
// a toss that cannot pass the case point).
ReleaseMotion MakeReleaseMotion(const SimSetup& setup, const BallRelease& case_release);

}  // namespace bbq
