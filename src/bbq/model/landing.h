// Where the ball lands for a given take-off: the forward model of the jump's flight phase,
// shared by the planner's check and the controllers (which steer the take-off by it).
//
// From take-off at t_t (s, from the ball's release) in planar state x_t = [x, z, θ, ẋ, ż, θ̇] of
// the CoM, the robot flies ballistically with a constant (locked) pitch rate (PlanarFlight,
// model/planar.h). The hit is the first time t_h ≥ t_t at which the ball centre is at height
// h + r above the trunk top's plane, i.e. in the body frame of the robot at t_h
//   b_z(t_h) = h + r,   (b_x, b_z) = R(θ)ᵀ (p_ball − p_com),   l = b_x,
// found by Newton's method from a guess (the plan's t_h), safeguarded by bisection on a
// bracket in [t_t, t_t + max_flight]. The ball then leaves by CollideBall (model/ball.h) and
// lands where its centre descends through z_land = target_z + r (LandingTime).
//
// Its gradient with respect to x_t is by central differences (the function is smooth where
// the hit is transversal; the step is 1e-6 in SI units of each component).
#pragma once

#include <Eigen/Core>

#include "bbq/model/ball.h"
#include "bbq/model/ball_release.h"

namespace bbq {

struct FlightLanding {
  bool hit = false;        // the ball reaches the trunk top's plane in the window
  double t_hit = 0.0;      // s, from the release
  double l_hit = 0.0;      // m, contact point along the trunk from the CoM
  double landing_x = 0.0;  // m, where the ball centre crosses z_land (NaN if it never does)
  double approach = 0.0;   // m/s, (v⁻ − v_p)·n at the hit, < 0 when approaching
};

FlightLanding PredictLanding(const BallModel& ball, const BallRelease& release,
                             const double* x_takeoff, double t_takeoff, double t_hit_guess,
                             double max_flight, double z_land);

// ∂ landing_x / ∂ x_takeoff (1/unit of each state component), exact. The hit time t_h(x)
// solves f(x, t) = 0 (f: the ball centre's height over the trunk top's plane minus r), so
// dt_h/dx = −f_x / f_t (implicit function theorem); the landing is
//   L(x, t) = p_x(t) + v'_x(x, t) τ(p_z(t), v'_z(x, t))
// (v' the ball's velocity after the collision law, τ its flight down to z_land) and
//   dL/dx = L_x + L_t dt_h/dx,
// with f and L differentiated in (x, t) by forward AD (model/jet.h) at the predicted hit.
struct LandingGradient {
  Eigen::Matrix<double, 6, 1> gradient = Eigen::Matrix<double, 6, 1>::Zero();
  // Why there is none (gradient zero), or null: "no hit" (PredictLanding finds none), "no
  // landing" (the ball never comes down to z_land), "grazing hit" (f_t = 0: the ball meets
  // the plane tangentially and t_h is not differentiable).
  const char* failure = nullptr;
  bool ok() const { return failure == nullptr; }
};
LandingGradient LandingGradientOf(const BallModel& ball, const BallRelease& release,
                                  const double* x_takeoff, double t_takeoff, double t_hit_guess,
                                  double max_flight, double z_land);

}  // namespace bbq
