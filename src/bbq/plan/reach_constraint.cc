#include "bbq/plan/reach_constraint.h"

#include <Eigen/Core>
#include <cmath>

#include "bbq/plan/block_derivatives.h"

namespace bbq {

template <class T>
void ReachConstraint::Rows(const ConstraintInputs& in, const T* x, T* out) {
  const JumpProblemData& d = in.data;
  const PlanarModel& r = d.robot;
  const double l1 = d.thigh_length, l2 = d.calf_length;
  const double omega = d.params.leg_speed_fraction * d.calf_speed_limit;
  const double foot_x[2] = {r.foot_front_x, r.foot_rear_x};
  const double hip[2] = {d.hip_front_x, d.hip_rear_x};
  for (int leg = 0; leg < 2; ++leg) {
    T hx, hz;
    RotatePlanar<T, double>(x[2], hip[leg], d.hip_z, &hx, &hz);
    const T dx = foot_x[leg] - x[0] - hx, dz = d.foot_center_z - x[1] - hz;
    const T len2 = dx * dx + dz * dz;
    // ṗ_hip = v + θ̇ (h_z, −h_x)  (d/dθ of R b, model/planar.h)
    const T s = -(dx * (x[3] + x[5] * hz) + dz * (x[4] - x[5] * hx));
    const T c = (len2 - (l1 * l1 + l2 * l2)) * (1.0 / (2.0 * l1 * l2));
    out[leg] = len2;
    out[2 + leg] = s * s - (omega * omega * l1 * l1 * l2 * l2) * (1.0 - c * c);
  }
}

void ReachConstraint::Values(const ConstraintInputs& in, const double* w, int s, double* g) {
  Rows(in, w + in.layout.X(knot(s)), g);
}

void ReachConstraint::JacobianValues(const ConstraintInputs& in, const double* w, int s,
                                     double* values) {
  const auto rows = [&in](const auto* a, auto* b) { Rows(in, a, b); };
  BlockJacobian<kVars, kRows>(rows, w + in.layout.X(knot(s)), values);
}

void ReachConstraint::Hessian(const ConstraintInputs& in, const double* w, int s, const double* lam,
                              double* hess) {
  // Σ lam_r ∇² Rows_r over X = [x z θ ẋ ż θ̇], by the chain rule on Rows' intermediates
  // (d = foot − CoM − hip, S = −d · ṗ_hip, C = cos of the knee angle):
  //   ∇²|d|² = 2(∇d_x ∇d_xᵀ + ∇d_z ∇d_zᵀ + d_x ∇²d_x + d_z ∇²d_z),
  //   ∇²(S² − K(1 − C²)) = 2(∇S ∇Sᵀ + S ∇²S) + 2K(∇C ∇Cᵀ + C ∇²C).
  using V = Eigen::Matrix<double, kVars, 1>;
  using M = Eigen::Matrix<double, kVars, kVars>;
  const double* x = w + in.layout.X(knot(s));
  const JumpProblemData& data = in.data;
  const PlanarModel& r = data.robot;
  const double l1 = data.thigh_length, l2 = data.calf_length;
  const double omega = data.params.leg_speed_fraction * data.calf_speed_limit;
  const double K = omega * omega * l1 * l1 * l2 * l2, inv2l = 1.0 / (2.0 * l1 * l2);
  const double foot_x[2] = {r.foot_front_x, r.foot_rear_x};
  const double hip[2] = {data.hip_front_x, data.hip_rear_x};
  const double ct = std::cos(x[2]), st = std::sin(x[2]);
  const double vx = x[3], vz = x[4], vt = x[5];
  M H = M::Zero();
  for (int leg = 0; leg < 2; ++leg) {
    // R(θ) (h, h_z); ∂hx/∂θ = hz, ∂hz/∂θ = −hx
    const double hx = ct * hip[leg] + st * data.hip_z, hz = ct * data.hip_z - st * hip[leg];
    const double dx = foot_x[leg] - x[0] - hx, dz = data.foot_center_z - x[1] - hz;
    V gdx = V::Zero(), gdz = V::Zero();
    gdx(0) = -1.0;
    gdx(2) = -hz;
    gdz(1) = -1.0;
    gdz(2) = hx;
    M hdx = M::Zero(), hdz = M::Zero();
    hdx(2, 2) = hx;
    hdz(2, 2) = hz;
    const double len2 = dx * dx + dz * dz;
    const V glen = 2.0 * (dx * gdx + dz * gdz);
    const M hlen = 2.0 * (gdx * gdx.transpose() + gdz * gdz.transpose() + dx * hdx + dz * hdz);
    // S = −(dx A + dz B), A = ẋ + θ̇ hz, B = ż − θ̇ hx.
    const double A = vx + vt * hz, B = vz - vt * hx;
    V gA = V::Zero(), gB = V::Zero();
    gA(3) = 1.0;
    gA(5) = hz;
    gA(2) = -vt * hx;
    gB(4) = 1.0;
    gB(5) = -hx;
    gB(2) = -vt * hz;
    M hA = M::Zero(), hB = M::Zero();
    hA(2, 5) = hA(5, 2) = -hx;
    hA(2, 2) = -vt * hz;
    hB(2, 5) = hB(5, 2) = -hz;
    hB(2, 2) = vt * hx;
    const double S = -(dx * A + dz * B);
    const V gS = -(A * gdx + dx * gA + B * gdz + dz * gB);
    const M hS = -(gdx * gA.transpose() + gA * gdx.transpose() + A * hdx + dx * hA +
                   gdz * gB.transpose() + gB * gdz.transpose() + B * hdz + dz * hB);
    const double C = (len2 - (l1 * l1 + l2 * l2)) * inv2l;
    const V gC = inv2l * glen;
    const M hC = inv2l * hlen;
    H += lam[leg] * hlen;
    H += lam[2 + leg] *
         (2.0 * (gS * gS.transpose() + S * hS) + 2.0 * K * (gC * gC.transpose() + C * hC));
  }
  using RowMajorM = Eigen::Matrix<double, kVars, kVars, Eigen::RowMajor>;
  Eigen::Map<RowMajorM> out(hess);
  out = H;
}

void ReachConstraint::Bounds(const ConstraintInputs& in, double* lo, double* hi) {
  const JumpProblemData& d = in.data;
  for (int leg = 0; leg < 2; ++leg) {
    lo[leg] = d.leg_length_min * d.leg_length_min;
    hi[leg] = d.leg_length_max * d.leg_length_max;
    lo[2 + leg] = -kUnbounded;
    hi[2 + leg] = 0.0;
  }
}

}  // namespace bbq
