// The integration defects of the planar single-rigid-body model (model/planar.h), one block
// per interval k = 0 .. N−2 of δt = (t_t − t_j)/(N − 1):
//   g_k = X_{k+1} − f(X_k, U_k, δt) = 0   (6 rows: x, z, θ, ẋ, ż, θ̇)
// Local variables of interval k: [X_k (6), U_k (4), t_t] (Variables).
#pragma once

#include "bbq/plan/nlp_layout.h"

namespace bbq {

class DynamicsConstraint {
 public:
  static constexpr const char* kName = "dynamics";
  static constexpr int kRows = VariableLayout::kNx;                            // per interval
  static constexpr int kVars = VariableLayout::kNx + VariableLayout::kNu + 1;  // X_k, U_k, t_t
  // Jacobian entries per interval: each row's 11 local variables and its +1 on X_{k+1}.
  static constexpr int kJacobianNnz = kRows * (kVars + 1);

  static int stages(const VariableLayout& l) { return l.knots - 1; }
  // The local variables' indices in w for interval k.
  static void Variables(const VariableLayout& l, int k, int* vars);

  // g: the interval's 6 rows.
  static void Values(const ConstraintInputs& in, const double* w, int k, double* g);
  // The interval's Jacobian entries, row by row: (row within the block, column of w).
  template <class Emit>
  static void JacobianStructure(const VariableLayout& l, int k, Emit emit) {
    for (int i = 0; i < kRows; ++i) {
      for (int j = 0; j < VariableLayout::kNx + VariableLayout::kNu; ++j)
        emit(i, l.X(k) + j);  // X_k, U_k contiguous
      emit(i, l.G(VariableLayout::kTt));
      emit(i, l.X(k + 1) + i);
    }
  }
  // The values in JacobianStructure's order (kJacobianNnz of them).
  static void JacobianValues(const ConstraintInputs& in, const double* w, int k, double* values);
  // hess (kVars × kVars, row-major) = Σ_i lambda_i ∇² g_{k,i} over Variables, lambda: the
  // interval's 6 multipliers. In closed form: the dynamics are polynomial and this is the
  // solvers' most frequent second derivative.
  static void Hessian(const ConstraintInputs& in, const double* w, int k, const double* lambda,
                      double* hess);
  // lo, hi: the interval's 6 rows (equalities).
  static void Bounds(double* lo, double* hi);

  // f(X_k, U_k, δt(t_t)) for local = [X_k, U_k, t_t] (6 outputs).
  template <class T>
  static void Step(const ConstraintInputs& in, const T* local, T* out);
};

}  // namespace bbq
