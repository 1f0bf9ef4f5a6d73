// Dense first and second derivatives of a small constraint block out = f(in) (NV inputs,
// NR outputs) through forward-mode Jets (model/jet.h); the constraint pieces' fallback where
// no closed form is written.
#pragma once

#include <algorithm>

#include "bbq/model/jet.h"

namespace bbq {

// jac (NR×NV, row-major) = ∂f/∂in at in.
template <int NV, int NR, class F>
void BlockJacobian(const F& f, const double* in, double* jac) {
  using J = Jet<NV, false>;
  J jin[NV], jout[NR];
  for (int i = 0; i < NV; ++i) jin[i] = J::Variable(in[i], i);
  f(jin, jout);
  for (int r = 0; r < NR; ++r)
    for (int i = 0; i < NV; ++i) jac[r * NV + i] = jout[r].g[i];
}

// hess (NV×NV, row-major) = Σ_r lambda_r ∇² f_r at in.
template <int NV, int NR, class F>
void BlockHessian(const F& f, const double* in, const double* lambda, double* hess) {
  using J = Jet<NV, true>;
  J jin[NV], jout[NR];
  for (int i = 0; i < NV; ++i) jin[i] = J::Variable(in[i], i);
  f(jin, jout);
  std::fill(hess, hess + NV * NV, 0.0);
  for (int r = 0; r < NR; ++r) {
    if (lambda[r] == 0.0) continue;
    for (int i = 0; i < NV * NV; ++i) hess[i] += lambda[r] * jout[r].h[i];
  }
}

}  // namespace bbq
