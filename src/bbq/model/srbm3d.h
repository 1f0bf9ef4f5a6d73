// 3D single-rigid-body model (SRBM) of the convex MPC (Di Carlo et al. 2018, "Dynamic
// locomotion in the MIT Cheetah 3 through convex MPC", Sec. IV).
//
// State (13):  x = [Θ, p, ω, ṗ, g]
//   Θ = (φ, θ, ψ)  roll, pitch, yaw, rad; ZYX Euler angles: R_WB = R_z(ψ) R_y(θ) R_x(φ)
//   p              CoM position in W, m
//   ω              angular velocity in W, rad/s
//   ṗ              CoM velocity in W, m/s
//   g              gravity magnitude, m/s^2 (a constant state, > 0, e.g. 9.81), so gravity is
//                  part of A and the model is linear, not affine.
// Input (12):  u = [f_FR, f_FL, f_RR, f_RL], ground reaction forces in W, N, the force the
//   ground applies to the robot (f_z > 0 pushes the robot up).
// Parameters: yaw ψ (the only linearisation point), r_i = foot i position minus CoM, in W (m),
//   mass m (kg; configurable, the MPC may use a different mass than the robot), body inertia
//   I_B about the CoM (kg m^2).
//
// Continuous dynamics ẋ = A x + B u, with the paper's simplifications (small roll and pitch,
// ω × Iω neglected):
//   Θ̇ = R_z(ψ)^T ω
//   ṗ = ṗ
//   ω̇ = I_W^-1 Σ_i r_i × f_i,    I_W = R_z(ψ) I_B R_z(ψ)^T
//   p̈ = Σ_i f_i / m + (0, 0, -g)
// Signs: pitch is about +y, so positive θ is nose down; an upward force on the front feet
// (r_x > 0) gives a torque τ_y = -r_x f_z < 0, i.e. the nose pitches up (θ decreases).
#pragma once

#include <Eigen/Core>
#include <array>

#include "bbq/model/params.h"

namespace bbq {

class Srbm3d {
 public:
  static constexpr int kNx = 13;  // state size
  static constexpr int kNu = 12;  // input size
  // Indices of the state blocks (each 3 long, except the gravity state).
  static constexpr int kTheta = 0;
  static constexpr int kPos = 3;
  static constexpr int kOmega = 6;
  static constexpr int kVel = 9;
  static constexpr int kGravity = 12;

  using State = Eigen::Matrix<double, kNx, 1>;
  using Input = Eigen::Matrix<double, kNu, 1>;
  using StateMatrix = Eigen::Matrix<double, kNx, kNx>;
  using InputMatrix = Eigen::Matrix<double, kNx, kNu>;
  using FootVectors = std::array<Eigen::Vector3d, 4>;  // FR, FL, RR, RL

  // Throws std::invalid_argument if mass <= 0 or I_B is not symmetric positive definite.
  Srbm3d(double mass, const Eigen::Matrix3d& inertia_B);
  // Diagonal body inertia from `robot`, and the model mass `mass` (kg).
  Srbm3d(const RobotParams& robot, double mass);

  // Continuous-time A (13x13) and B (13x12) at yaw `yaw` (rad) with feet r_W (foot minus CoM,
  // in W, m). A foot that is not in contact is handled by the caller (zero force bounds);
  // B is built for all four.
  void Continuous(double yaw, const FootVectors& r_W, StateMatrix* A, InputMatrix* B) const;

  // ẋ = A x + B u, for tests and simulation of the model.
  State Derivative(double yaw, const FootVectors& r_W, const State& x, const Input& u) const;

  // Zero-order-hold discretisation over dt (s): u constant over the step,
  //   [Ad Bd; 0 I] = exp([A B; 0 0] dt)       (matrix exponential of the 25x25 augmented matrix).
  // Exact for this model. (Since A^3 = 0 here it equals Ad = I + A dt + A² dt²/2,
  // Bd = B dt + A B dt²/2; the exponential is kept general so that A may change.)
  static void DiscretizeZoh(const StateMatrix& A, const InputMatrix& B, double dt, StateMatrix* Ad,
                            InputMatrix* Bd);

  // Cheap first-order (forward Euler) discretisation: Ad = I + A dt, Bd = B dt.
  // Error O(dt²) per step: it drops the dt²/2 terms (gravity and force into position, ω into Θ)
  // which ZOH keeps; fine for short dt, but positions lag by g dt²/2 per step.
  static void DiscretizeEuler(const StateMatrix& A, const InputMatrix& B, double dt,
                              StateMatrix* Ad, InputMatrix* Bd);

  // R_z(ψ): rotation about world z by yaw ψ (rad).
  static Eigen::Matrix3d RotZ(double yaw);

  double mass() const { return mass_; }
  const Eigen::Matrix3d& inertia_B() const { return inertia_B_; }

 private:
  double mass_;
  Eigen::Matrix3d inertia_B_;
  Eigen::Matrix3d inertia_B_inv_;
};

}  // namespace bbq
