// The friction cones of the two leg pairs' ground forces, per interval k = 0 .. N−2 (4 rows):
//   f_x − μ f_z ≤ 0,  −f_x − μ f_z ≤ 0   for the front (U_k[0], U_k[1]) and the rear
//   (U_k[2], U_k[3]) pair, μ = JumpProblemData::friction.
// Linear in U_k, so no Hessian. (The normal-force bounds are U_k's variable bounds.)
#pragma once

#include "bbq/plan/nlp_layout.h"

namespace bbq {

class FrictionConstraint {
 public:
  static constexpr const char* kName = "friction";
  static constexpr int kRows = 4;  // per interval: front +, front −, rear +, rear −
  static constexpr int kJacobianNnz = 2 * kRows;

  static int stages(const VariableLayout& l) { return l.knots - 1; }

  // g: the interval's 4 rows.
  static void Values(const ConstraintInputs& in, const double* w, int k, double* g) {
    const double mu = in.data.friction;
    for (int leg = 0; leg < 2; ++leg) {
      const double fx = w[in.layout.U(k) + 2 * leg], fz = w[in.layout.U(k) + 2 * leg + 1];
      g[2 * leg] = fx - mu * fz;
      g[2 * leg + 1] = -fx - mu * fz;
    }
  }
  // The interval's Jacobian entries: (row within the block, column of w).
  template <class Emit>
  static void JacobianStructure(const VariableLayout& l, int k, Emit emit) {
    for (int leg = 0; leg < 2; ++leg)
      for (int sign = 0; sign < 2; ++sign) {
        emit(2 * leg + sign, l.U(k) + 2 * leg);
        emit(2 * leg + sign, l.U(k) + 2 * leg + 1);
      }
  }
  // The values in JacobianStructure's order (constant).
  static void JacobianValues(const ConstraintInputs& in, double* values) {
    const double mu = in.data.friction;
    for (int leg = 0; leg < 2; ++leg) {
      values[4 * leg + 0] = 1.0;
      values[4 * leg + 1] = -mu;
      values[4 * leg + 2] = -1.0;
      values[4 * leg + 3] = -mu;
    }
  }
  // lo, hi: the interval's 4 rows (≤ 0).
  static void Bounds(double* lo, double* hi) {
    for (int i = 0; i < kRows; ++i) {
      lo[i] = -kUnbounded;
      hi[i] = 0.0;
    }
  }
};

}  // namespace bbq
