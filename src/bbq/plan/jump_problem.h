// The jump NLP of the paper's §III with the corrections of DESIGN.md §3–4, defined once and
// independently of any solver: variables, bounds, constraints, exact first and second
// derivatives and their sparsity. IPOPT (plan/ipopt_solver.h) and any structure-exploiting
// solver take this same object.
//
// JumpProblem is the formulation: it owns the variable layout (plan/nlp_layout.h, where
// X_k, U_k and the globals sit in w), the cost, the variables' bounds, and assembles the
// constraint pieces, each with its own rows, bounds, Jacobian and Hessian:
//   DynamicsConstraint (plan/dynamics_constraint.h): X_{k+1} − f(X_k, U_k, δt) = 0,
//     6 rows per interval k = 0..N−2;
//   FrictionConstraint (plan/friction_constraint.h): the friction cones, 4 per interval;
//   ReachConstraint (plan/reach_constraint.h): leg reach and extension speed, 4 per knot
//     k = 1..N−1;
//   EventConstraint (plan/event_constraint.h): hit, landing point, flight time, clearance
//     (11 rows).
// Row order (the offsets computed once, in the constructor): per interval k = 0..N−2 its
// dynamics then its friction rows (stride 10), then the reach rows per knot, then the events.
// The hit state is not a variable: it is the ballistic flight of X_{N−1} for t_h − t_t.
//
// Cost: s Σ_k U_kᵀ U_k (s = cost_scale).
// Variable bounds: X_0 = initial (crouched) state; CoM height ≥ 0.05 m; take-off bounds on
// X_{N−1} (pitch, ẋ, ż, θ̇); force bounds on U; t_t − t_j (stance_lo/hi), t_h, |l_h|, |θ_h|,
// τ_e as in PlannerParams.
#pragma once

#include <vector>

#include "bbq/model/jump_request.h"
#include "bbq/model/lateral_motion.h"
#include "bbq/plan/dynamics_constraint.h"
#include "bbq/plan/event_constraint.h"
#include "bbq/plan/friction_constraint.h"
#include "bbq/plan/jump_problem_data.h"
#include "bbq/plan/nlp_layout.h"
#include "bbq/plan/params.h"
#include "bbq/plan/plan.h"
#include "bbq/plan/reach_constraint.h"

namespace bbq {

class JumpProblem {
 public:
  static constexpr int kNx = VariableLayout::kNx, kNu = VariableLayout::kNu,
                       kNg = VariableLayout::kNg;  // state, input, global variables
  using Global = VariableLayout::Global;
  static constexpr Global kTt = VariableLayout::kTt, kTh = VariableLayout::kTh,
                          kLh = VariableLayout::kLh, kThetaH = VariableLayout::kThetaH,
                          kTauE = VariableLayout::kTauE;

  explicit JumpProblem(const JumpProblemData& data);

  // Shortest remaining stance a mid-stance re-plan may plan (s): t_t − t_j's floor.
  static constexpr double kStanceLeftMin = 0.01;

  void SetRequest(const JumpRequest& request);
  // The robot's state at the jump start and its stance feet (W), e.g. as measured at the
  // ball's release; replaces the configured crouched pose for the following solves. `lateral`:
  // its sideways start (the lateral motion's; the NLP does not use it).
  void SetStart(const double* x0, double foot_front_x, double foot_rear_x,
                const LateralStart& lateral = {}) {
    for (int i = 0; i < kNx; ++i) data_.initial_state[i] = x0[i];
    data_.robot.foot_front_x = foot_front_x;
    data_.robot.foot_rear_x = foot_rear_x;
    data_.lateral_start = lateral;
  }
  const JumpRequest& request() const { return request_; }
  const JumpProblemData& data() const { return data_; }

  // The clearance rows' bounds for the following solves (kNone: inactive).
  void SetClearance(Clearance side) { clearance_ = side; }
  Clearance clearance() const { return clearance_; }
  // The ball's descent against the robot at rest, at a solution w.
  struct ClearanceCheck {
    bool applies = false;  // the ball descends below the robot's top before its landing height
    double rest_x = 0.0;     // m, x_r: the rest CoM x
    double descent_x = 0.0;  // m, x_c
    // m, how far the trunk's rear end is past the ball's path (ahead) and how far its front
    // end stays short of it (behind), both less r + margin: a side keeps clear when ≥ 0.
    double ahead = 0.0, behind = 0.0;
    bool clear() const { return !applies || ahead >= 0.0 || behind >= 0.0; }
  };
  ClearanceCheck CheckClearance(const double* w) const;

  int knots() const { return N_; }
  int num_variables() const { return n_; }
  int num_constraints() const { return m_; }
  const VariableLayout& layout() const { return layout_; }
  int X(int k) const { return layout_.X(k); }  // index of X_k in w
  int U(int k) const { return layout_.U(k); }  // index of U_k in w
  int G(int i) const { return layout_.G(i); }  // index of global i (Global) in w
  // The pieces' rows.
  const RowBlock& dynamics_rows() const { return dynamics_rows_; }
  const RowBlock& friction_rows() const { return friction_rows_; }
  const RowBlock& reach_rows() const { return reach_rows_; }
  const RowBlock& event_rows() const { return event_rows_; }
  // The row of event i (EventConstraint::Row).
  int event_row(int i = 0) const { return event_rows_.row(0, i); }
  // First row of interval k's dynamics block X_{k+1} − f(X_k, U_k, δt).
  int dynamics_row(int k) const { return dynamics_rows_.row(k); }

  void Bounds(double* w_lo, double* w_hi, double* g_lo, double* g_hi) const;
  double Cost(const double* w) const;
  void CostGradient(const double* w, double* grad) const;
  void Constraints(const double* w, double* g) const;

  // Jacobian of the constraints: fixed triplet structure, values in the same order.
  int jacobian_nnz() const { return static_cast<int>(jac_rows_.size()); }
  const std::vector<int>& jacobian_rows() const { return jac_rows_; }
  const std::vector<int>& jacobian_cols() const { return jac_cols_; }
  void JacobianValues(const double* w, double* values) const;

  // Hessian of the Lagrangian σ ∇²cost + Σ λ_i ∇²g_i: lower triangle (row ≥ col), unique entries.
  int hessian_nnz() const { return static_cast<int>(hess_rows_.size()); }
  const std::vector<int>& hessian_rows() const { return hess_rows_; }
  const std::vector<int>& hessian_cols() const { return hess_cols_; }
  void HessianValues(const double* w, double sigma, const double* lambda, double* values) const;

  // The paper's cold-start guess (t = [0.2, 0.4] s, p = 0, X = X_0, 175 N per leg pair).
  void PaperGuess(double* w) const;
  // A second guess from the ball's geometry, for the retry after a failed cold start.
  void GeometricGuess(double* w) const;
  // Maximum violation of bounds and constraints at w (the independent check uses it).
  double MaxViolation(const double* w) const;

  // The jump start t_j of the current request (s, its clock): request().t_jump or planner.t_jump.
  double t_jump() const { return t_jump_; }
  // Bounds of t_t − t_j (s) for the current request (the stance left to plan).
  double stance_lo() const;
  double stance_hi() const;
  double TimeStep(const double* w) const { return (w[G(kTt)] - t_jump_) / (N_ - 1); }

 private:
  ConstraintInputs inputs() const { return {data_, layout_, request_, t_jump_, clearance_}; }

  JumpProblemData data_;
  JumpRequest request_;
  Clearance clearance_ = Clearance::kNone;
  double t_jump_ = 0.0;  // s, t_j of request_ (see t_jump())
  int N_, n_, m_;
  VariableLayout layout_;
  RowBlock dynamics_rows_, friction_rows_, reach_rows_, event_rows_;
  std::vector<int> jac_rows_, jac_cols_;
  std::vector<int> hess_rows_, hess_cols_;
  // Hessian slots of each piece's lower-triangle block (per stage, in stage order) and of the
  // cost's diagonal.
  std::vector<int> hess_dyn_, hess_event_, hess_reach_, hess_cost_;
};

}  // namespace bbq
