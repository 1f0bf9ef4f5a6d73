// Realistic jump-MPC QPs for tests and benchmarks (`bbq bench mpc`, bench/bench_qp.cc).
//
// The take-off push of DESIGN.md §4–5: the CoM starts crouched at z0 and is pushed to the
// take-off velocity (vx_takeoff, vz_takeoff) with constant acceleration over `push_duration`;
// 4 feet in contact at the hip positions (on the ground). One sample is the MPC problem at a
// random time t_now of the push, with the dynamic-horizon rule dt = (t_takeoff − t_now) / h
// (t_now is drawn so that dt ≥ dt_min and the horizon stays h), a randomly perturbed measured
// state x_0 around the reference, and knot-wise A_k, B_k from the 3D SRBM (ZOH, yaw and foot
// vectors at the reference of each knot).
#pragma once

#include <random>

#include "bbq/model/params.h"
#include "bbq/qp/mpc_qp.h"

namespace bbq::qp {

struct JumpQpScenario {
  int horizon = 10;
  double z0 = 0.30;            // m, crouched CoM height
  double vz_takeoff = 1.6;     // m/s
  double vx_takeoff = 0.5;     // m/s
  double push_duration = 0.2;  // s
  double dt_min = 0.01;        // s
  double mu = 0.6;             // -
  double f_max = 250.0;        // N, per foot
  // Spread of the measured state around the reference (uniform ±): angles (rad), position (m),
  // angular velocity (rad/s), velocity (m/s), and the yaw of the whole motion (rad).
  double angle_noise = 0.05;
  double position_noise = 0.02;
  double angular_velocity_noise = 0.5;
  double velocity_noise = 0.3;
  double yaw_range = 0.3;
  MpcQp::Weights weights = DefaultWeights();

  // Q: Θ 20 20 5, p 50 50 100, ω 1 1 1, ṗ 5 5 10, g 0;  Q_p = 5 Q;  W = 1e-6 / N²
  // (the defaults of JumpMpcParams).
  static MpcQp::Weights DefaultWeights();
};

// Fills mpc->knot(0 .. horizon−1) with one random sample of the scenario and returns x_0.
// Throws std::invalid_argument if mpc->max_horizon() < scenario.horizon.
MpcQp::StateVector SampleJumpQp(const JumpQpScenario& scenario, const RobotParams& robot,
                                std::mt19937& rng, MpcQp* mpc);

}  // namespace bbq::qp
