// The robot's whole-body (centroidal) state from its base and joint state: the state
// estimator's computation, once per control tick, pure (Eigen in, Eigen out), so the simulator
// and a hardware driver call the same code (issue #10 §3).
//
// The model is the robot's rigid-body tree of models/<name>/robot.yaml (RobotBodiesParams,
// model/params.h): the trunk and, per leg, hip, thigh and calf (the foot lumped in), each leg
// body on one revolute joint. Per body k (0 the trunk, 1 + 3 i + j joint 3 i + j's body) the
// forward pass gives, all in W:
//   trunk      R_0 = R_WB,  p_0 = p_WB,  ω_0 = R_WB ω_B,  v_0 = v_WB
//   leg body   p_k = p_P + R_P o_k,  R_k = R_P Rot(a_k, q_k),  ω_k = ω_P + R_k a_k q̇_k,
//              v_k = v_P + ω_P × (p_k − p_P)              (P the parent, o_k its origin, a_k axis)
//   CoM        c_k = p_k + R_k c̄_k,  ċ_k = v_k + ω_k × (c_k − p_k)
// and the sums (M = Σ m_k, r_k = c_k − c):
//   c  = Σ m_k c_k / M                    com_W, the whole robot's CoM
//   ċ  = Σ m_k ċ_k / M                    vcom_W, its velocity
//   L  = Σ R_k Ī_k R_kᵀ ω_k + m_k r_k × (ċ_k − ċ)    L_W, angular momentum about the CoM c
//   Ic = Σ R_k Ī_k R_kᵀ + m_k (|r_k|² E − r_k r_kᵀ)    Ic_W, the locked (composite) inertia
//                                                         about c: L = Ic ω if the legs are still
// (Ī_k the body's inertia about its CoM in its axes). These are MuJoCo's subtree_com,
// subtree_linvel and subtree_angmom of the trunk body (tests/sim/centroidal_vs_mujoco_test.cc
// checks them to 1e-9 against MuJoCo for both robots). Rotor inertia (the MJCF's armature) is no
// rigid-body inertia and is not in the model.
//
// Frames and units: W world (x forward, y left, z up), B the trunk frame (URDF); SI units.
// The base velocity is the trunk frame origin's, in W (MuJoCo's free joint), the angular
// velocity in B (the gyro's). Compute allocates nothing.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>

#include "bbq/model/params.h"

namespace bbq {

// What the estimate is computed from: the base pose and twist and the joints (the fields of
// control/robot_state.h's RobotState of the same names; joint 3 i + j of leg i, Unitree order).
struct BaseJointState {
  Eigen::Vector3d p_WB = Eigen::Vector3d::Zero();            // m, trunk frame origin in W
  Eigen::Quaterniond q_WB = Eigen::Quaterniond::Identity();  // B to W (normalised on use)
  Eigen::Vector3d v_WB = Eigen::Vector3d::Zero();            // m/s, trunk origin velocity, W
  Eigen::Vector3d w_B = Eigen::Vector3d::Zero();             // rad/s, trunk angular velocity, B
  Eigen::Matrix<double, 12, 1> q = Eigen::Matrix<double, 12, 1>::Zero();   // rad
  Eigen::Matrix<double, 12, 1> dq = Eigen::Matrix<double, 12, 1>::Zero();  // rad/s
};

// The robot's centroidal state, all in W (see the header comment).
struct CentroidalState {
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();     // m
  Eigen::Vector3d vcom_W = Eigen::Vector3d::Zero();    // m/s
  Eigen::Vector3d L_W = Eigen::Vector3d::Zero();       // kg m^2/s, about com_W
  Eigen::Matrix3d Ic_W = Eigen::Matrix3d::Identity();  // kg m^2, about com_W
};

class CentroidalModel {
 public:
  static constexpr int kNumBodies = 1 + RobotBodiesParams::kNumLinks;  // trunk + 12 leg bodies

  // One body of the tree, in its parent's and its own frame (the header comment's symbols).
  struct Body {
    int parent = -1;                                    // body index; -1 for the trunk
    Eigen::Vector3d origin = Eigen::Vector3d::Zero();   // m, o_k, in the parent's frame
    Eigen::Vector3d axis = Eigen::Vector3d::Zero();     // a_k, unit, body frame (trunk: 0)
    double mass = 0.0;                                  // kg, m_k
    Eigen::Vector3d com = Eigen::Vector3d::Zero();      // m, c̄_k, body frame
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // kg m^2, Ī_k, about c̄_k, body axes
  };

  // From the robot's description (RobotParams::bodies). Throws std::invalid_argument naming the
  // body and the value if a figure is not finite, a mass is negative, the total mass is not
  // positive, an axis is not of unit length (to 1e-9) or an inertia is not symmetric positive
  // semi-definite (to 1e-12 kg m^2 relative to its largest entry).
  explicit CentroidalModel(const RobotBodiesParams& bodies);

  // The centroidal state at `x` (header comment). `x.q_WB` is normalised first.
  CentroidalState Compute(const BaseJointState& x) const;

  double mass() const { return mass_; }  // kg, M
  const Body& body(int k) const { return bodies_[k]; }

 private:
  std::array<Body, kNumBodies> bodies_;
  double mass_ = 0.0;
};

}  // namespace bbq
