// The jump NLP's bookkeeping, in one place: where each variable sits in the decision vector w
// (VariableLayout), which constraint rows a piece owns (RowBlock), and what every constraint
// piece reads besides w (ConstraintInputs). The pieces are plan/*_constraint.h; the formulation
// that lays them out is plan/jump_problem.h.
#pragma once

#include "bbq/model/jump_request.h"
#include "bbq/plan/jump_problem_data.h"
#include "bbq/plan/plan.h"

namespace bbq {

// Stands for an absent bound (IPOPT's default nlp_upper_bound_inf is 1e19).
inline constexpr double kUnbounded = 1e20;

// Decision vector w, stage-interleaved (k = 0 .. N−1 knots from t_j to t_t):
//   w = [X_0, U_0, X_1, U_1, ..., U_{N−2}, X_{N−1}, t_t, t_h, l_h, θ_h, τ_e]
//   X_k = planar state [x, z, θ, ẋ, ż, θ̇] (model/planar.h), U_k = [f_fx, f_fz, f_rx, f_rz] (N),
//   then the globals: t_t take-off and t_h hit time (s, from the ball's release), l_h contact
//   point along the trunk (m), θ_h pitch at the hit (rad), τ_e ball flight time after the hit (s).
struct VariableLayout {
  static constexpr int kNx = 6, kNu = 4, kNg = 5;  // state, input, global variables
  enum Global { kTt = 0, kTh = 1, kLh = 2, kThetaH = 3, kTauE = 4 };

  int knots = 0;  // N

  int X(int k) const { return k * (kNx + kNu); }        // index of X_k in w
  int U(int k) const { return k * (kNx + kNu) + kNx; }  // index of U_k in w
  int G(int i) const { return (knots - 1) * (kNx + kNu) + kNx + i; }
  int size() const { return G(kNg); }
};

// The rows a constraint piece owns: `per_stage` rows for each of `stages` stages (intervals,
// knots or one event), stage s's first at `first + s · stride`. stride = per_stage when the
// piece's rows are contiguous, more when pieces share a stage's rows (the formulation
// interleaves them).
struct RowBlock {
  int first = 0, stride = 0, per_stage = 0, stages = 0;

  int row(int s, int i = 0) const { return first + s * stride + i; }
  int count() const { return per_stage * stages; }
};

// What a constraint piece reads besides w: the problem's description, the current request,
// its jump start t_j (s) and the clearance side (the clearance rows' bounds).
struct ConstraintInputs {
  const JumpProblemData& data;
  const VariableLayout& layout;
  const JumpRequest& request;
  double t_jump;
  Clearance clearance;
};

}  // namespace bbq
