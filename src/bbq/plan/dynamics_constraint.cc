#include "bbq/plan/dynamics_constraint.h"

#include <algorithm>

#include "bbq/plan/block_derivatives.h"

namespace bbq {
namespace {

constexpr int kNx = VariableLayout::kNx, kNu = VariableLayout::kNu;
constexpr int kVars = DynamicsConstraint::kVars;

void Gather(const VariableLayout& l, const double* w, int k, double* local) {
  std::copy(w + l.X(k), w + l.X(k) + kNx + kNu, local);
  local[kNx + kNu] = w[l.G(VariableLayout::kTt)];
}

}  // namespace

void DynamicsConstraint::Variables(const VariableLayout& l, int k, int* vars) {
  for (int j = 0; j < kNx + kNu; ++j) vars[j] = l.X(k) + j;
  vars[kNx + kNu] = l.G(VariableLayout::kTt);
}

template <class T>
void DynamicsConstraint::Step(const ConstraintInputs& in, const T* local, T* out) {
  const int N = in.layout.knots;
  const T dt = (local[kNx + kNu] - in.t_jump) * (1.0 / (N - 1));
  PlanarStep<T, T>(in.data.robot, local, local + kNx, dt, out);
}

void DynamicsConstraint::Values(const ConstraintInputs& in, const double* w, int k, double* g) {
  double local[kVars], out[kRows];
  Gather(in.layout, w, k, local);
  Step(in, local, out);
  for (int i = 0; i < kNx; ++i) g[i] = w[in.layout.X(k + 1) + i] - out[i];
}

void DynamicsConstraint::JacobianValues(const ConstraintInputs& in, const double* w, int k,
                                        double* values) {
  const auto step = [&in](const auto* a, auto* b) { Step(in, a, b); };
  double local[kVars], jac[kRows * kVars];
  Gather(in.layout, w, k, local);
  BlockJacobian<kVars, kRows>(step, local, jac);
  int v = 0;
  for (int i = 0; i < kRows; ++i) {
    for (int j = 0; j < kVars; ++j) values[v++] = -jac[i * kVars + j];
    values[v++] = 1.0;
  }
}

void DynamicsConstraint::Hessian(const ConstraintInputs& in, const double* w, int k,
                                 const double* lambda, double* hess) {
  // Σ_i lam_i ∇² f_i for f = PlanarStep(X, U, δt(t_t)), local: [x z θ ẋ ż θ̇ | u0..u3 | t_t],
  // lam = −lambda (the rows are X_{k+1} − f, and X_{k+1} enters linearly).
  // Only a_θ is curved in (X, U) (r × f is bilinear in CoM position and force), and t_t enters
  // through δt = c (t_t − t_j), c = 1/(N − 1):
  //   f_p = p + δt v + ½ δt² a(X, U),  f_v = v + δt a(X, U)   (p, v, a per axis x, z, θ).
  double local[kVars], lam[kRows];
  Gather(in.layout, w, k, local);
  for (int i = 0; i < kRows; ++i) lam[i] = -lambda[i];
  const PlanarModel& m = in.data.robot;
  constexpr int kT = kNx + kNu, kU = kNx;
  const double c = 1.0 / (in.layout.knots - 1), dt = (local[kT] - in.t_jump) * c;
  const double* u = local + kU;
  const double inv_m = 1.0 / m.mass, inv_i = 1.0 / m.inertia;
  const double rfx = m.foot_front_x - local[0], rfz = m.foot_front_z - local[1];
  const double rrx = m.foot_rear_x - local[0], rrz = m.foot_rear_z - local[1];
  double a[3];
  PlanarAcceleration(m, local, u, a);
  // ∇a_i over the 11 inputs (zero in θ, rates and t_t).
  double da[3][kVars] = {};
  da[0][kU + 0] = da[0][kU + 2] = inv_m;
  da[1][kU + 1] = da[1][kU + 3] = inv_m;
  da[2][0] = (u[1] + u[3]) * inv_i;
  da[2][1] = -(u[0] + u[2]) * inv_i;
  da[2][kU + 0] = rfz * inv_i;
  da[2][kU + 1] = -rfx * inv_i;
  da[2][kU + 2] = rrz * inv_i;
  da[2][kU + 3] = -rrx * inv_i;
  std::fill(hess, hess + kVars * kVars, 0.0);
  auto add = [hess](int i, int j, double v) {
    hess[i * kVars + j] += v;
    if (i != j) hess[j * kVars + i] += v;
  };
  double tt = 0.0;
  for (int i = 0; i < 3; ++i) {
    tt += lam[i] * c * c * a[i];
    add(kT, i + 3, lam[i] * c);                          // ∂²(δt v)/∂t ∂v
    const double wt = lam[i] * dt * c + lam[i + 3] * c;  // ∂²/∂t ∂y of ½δt² a, δt a
    for (int y = 0; y < kT; ++y)
      if (da[i][y] != 0.0) add(kT, y, wt * da[i][y]);
  }
  add(kT, kT, tt);
  // ∇²a_θ: ∂²/∂x ∂u_fz = ∂²/∂x ∂u_rz = 1/I, ∂²/∂z ∂u_fx = ∂²/∂z ∂u_rx = −1/I.
  const double wyy = (0.5 * dt * dt * lam[2] + dt * lam[5]) * inv_i;
  add(kU + 1, 0, wyy);
  add(kU + 3, 0, wyy);
  add(kU + 0, 1, -wyy);
  add(kU + 2, 1, -wyy);
}

void DynamicsConstraint::Bounds(double* lo, double* hi) {
  for (int i = 0; i < kRows; ++i) lo[i] = hi[i] = 0.0;
}

}  // namespace bbq
