// The trunk's orientation as Euler angles and the planar CoM state of the planner, read from a
// RobotState.
//
// Euler angles (srbm3d.h, DESIGN.md §2): R_WB = R_z(ψ) R_y(θ) R_x(φ), roll φ, pitch θ (about +y,
// positive nose down), yaw ψ. Their rates from the body angular velocity ω_B (exact for ZYX):
//   φ̇ = ω_x + tan θ (sin φ ω_y + cos φ ω_z),   θ̇ = cos φ ω_y − sin φ ω_z,
//   ψ̇ = (sin φ ω_y + cos φ ω_z) / cos θ.
//
// Planar state [x, z, θ, ẋ, ż, θ̇] (plan/plan.h) of the point c at offset c_B from the base
// origin (the CoM if c_B is the CoM offset; the base origin itself if c_B = 0):
//   p_c = p_WB + R_WB c_B,   v_c = v_WB + R_WB (ω_B × c_B).
#pragma once

#include <Eigen/Core>

#include "bbq/control/robot_state.h"
#include "bbq/plan/plan.h"

namespace bbq {

// (φ, θ, ψ), rad, of R_WB.
Eigen::Vector3d EulerZyx(const Eigen::Matrix3d& R_WB);
// (φ̇, θ̇, ψ̇), rad/s, from the body angular velocity ω_B at the angles (φ, θ, ψ).
Eigen::Vector3d EulerZyxRates(const Eigen::Vector3d& euler, const Eigen::Vector3d& w_B);
// The planar [x, z, θ, ẋ, ż, θ̇] of the point at c_B (m, in B) on the trunk.
Vector6d PlanarState(const RobotState& state, const Eigen::Vector3d& c_B);
// The planner's state as measured (the planar point is the whole-robot CoM):
//   [c_x, c_z, θ, ċ_x, ċ_z, ω_y],  ω = Ic⁻¹ L
// with θ the trunk's pitch and ω_y the pitch rate of the locked robot, the rate the
// trunk turns at once the legs stop moving relative to it (as in flight: L is conserved; the
// trunk's own rate is not while the legs still swing). Without a centroidal estimate
// (state.has_centroidal false: a hand-made state, hardware without the model) it is the
// trunk origin's PlanarState.
Vector6d MeasuredPlanarState(const RobotState& state);
// The sideways start of the lateral motion (model/lateral_motion.h) as measured: the same
// CoM's y and ẏ (the trunk origin's without a centroidal estimate), the base origin's y less
// the CoM's, and `y_feet` (m, W: the middle of the stance feet, the caller's measurement).
LateralStart MeasuredLateralStart(const RobotState& state, double y_feet);

}  // namespace bbq
