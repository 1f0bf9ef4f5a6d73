// The legs' reach and extension speed at every stance knot k = 1 .. N−1 (stage s = k − 1;
// X_0 is fixed), 4 rows per knot, over X_k only:
//   ℓ_min² ≤ |foot − hip|² ≤ ℓ_max²   front, rear                                   (2)
//     (hip = CoM + R(θ)(hip_front_x or hip_rear_x, hip_z), foot at (foot_x, foot_center_z))
//   s² − κ² ω² l₁² l₂² (1 − c²) ≤ 0   front, rear: the leg extension rate within the knee's
//     speed limit, s = ℓ ℓ̇ = −(foot − hip)·ṗ_hip, c = cos(knee) = (ℓ² − l₁² − l₂²)/(2 l₁ l₂),
//     since ℓ ℓ̇ = −l₁ l₂ sin(knee) q̇_knee and |q̇_knee| ≤ κ ω_calf,max                  (2)
// (The take-off speed bounds are X_{N−1}'s variable bounds.)
#pragma once

#include "bbq/plan/nlp_layout.h"

namespace bbq {

class ReachConstraint {
 public:
  static constexpr const char* kName = "reach";
  static constexpr int kRows = 4;  // per knot: length² front, rear; rate front, rear
  static constexpr int kVars = VariableLayout::kNx;  // X_k
  static constexpr int kJacobianNnz = kRows * kVars;

  static int stages(const VariableLayout& l) { return l.knots - 1; }
  static int knot(int s) { return s + 1; }
  // The local variables' indices in w for stage s (X_{s+1}).
  static void Variables(const VariableLayout& l, int s, int* vars) {
    for (int j = 0; j < kVars; ++j) vars[j] = l.X(knot(s)) + j;
  }

  // g: the knot's 4 rows.
  static void Values(const ConstraintInputs& in, const double* w, int s, double* g);
  // Dense, row by row over Variables.
  template <class Emit>
  static void JacobianStructure(const VariableLayout& l, int s, Emit emit) {
    for (int i = 0; i < kRows; ++i)
      for (int j = 0; j < kVars; ++j) emit(i, l.X(knot(s)) + j);
  }
  static void JacobianValues(const ConstraintInputs& in, const double* w, int s, double* values);
  // hess (6×6, row-major) = Σ_r lambda_r ∇² g_r over X_k, in closed form (the solvers' second
  // most frequent second derivative).
  static void Hessian(const ConstraintInputs& in, const double* w, int s, const double* lambda,
                      double* hess);
  static void Bounds(const ConstraintInputs& in, double* lo, double* hi);

  // The 4 rows at X = x.
  template <class T>
  static void Rows(const ConstraintInputs& in, const T* x, T* out);
};

}  // namespace bbq
