// The jump NLP of the paper's §III with the corrections of DESIGN.md §3–4, defined once and
// independently of any solver: variables, bounds, constraints, exact first and second
// derivatives and their sparsity. IPOPT (plan/ipopt_solver.h) and any structure-exploiting
// solver take this same object.
//
// Decision vector w, stage-interleaved (k = 0 .. N−1 knots from t_j to t_t, δt = (t_t − t_j)/(N−1)):
//   w = [X_0, U_0, X_1, U_1, ..., U_{N−2}, X_{N−1}, t_t, t_h, l_h, θ_h, τ_e]
//   X_k = planar state [x, z, θ, ẋ, ż, θ̇] (model/planar.h), U_k = [f_fx, f_fz, f_rx, f_rz],
//   t_t take-off and t_h hit time (s, from the ball's release), l_h contact point along the
//   trunk (m), θ_h pitch at the hit (rad), τ_e ball flight time after the hit (s).
// The hit state is not a variable: it is the ballistic flight of X_{N−1} for t_h − t_t.
//
// Cost: s Σ_k U_kᵀ U_k (s = cost_scale).
// Constraints, in row order:
//   per interval k = 0..N−2:  X_{k+1} − f(X_k, U_k, δt) = 0                    (6)
//                             ±f_x − μ f_z ≤ 0 for front and rear              (4)
//   per knot k = 1..N−1:      ℓ_min² ≤ |foot − hip|² ≤ ℓ_max², front and rear  (2)
//                               (hip = CoM + R(θ)(hip_front_x or hip_rear_x, hip_z))
//                             leg extension rate within the knee's speed limit (2):
//                               s² − κ² ω² l₁² l₂² (1 − c²) ≤ 0, with s = ℓ ℓ̇ = −(foot − hip)·ṗ_hip
//                               and c = cos(knee) = (ℓ² − l₁² − l₂²)/(2 l₁ l₂), since
//                               ℓ ℓ̇ = −l₁ l₂ sin(knee) q̇_knee and |q̇_knee| ≤ κ ω_calf,max
//   event (9 rows, then 2 clearance rows):
//                    ball centre at t_h = CoM + R(θ_h)[l_h, h + r]           (2)
//                    θ_h = θ_t + θ̇_t (t_h − t_t)                               (1)
//                    ball centre at z_land = target_z + r after τ_e          (1)
//                    ball x at that time = target_x                          (1)
//                    descending there: v⁺_z − g τ_e ≤ −v_desc                (1)
//                    approaching at the hit: (v⁻ − v_p)·n ≤ −v_approach       (1)
//                    hit no lower than take-off: ż_t Δ − ½gΔ² ≥ 0             (1)
//                    flight time Δ = t_h − t_t ∈ [flight_min, flight_max]    (1)
//   clearance (2 rows): the ball's descent against the robot at rest after its landing,
//                    x_r − x_c and x_r − target_x, with
//                    x_r = x_t + ẋ_t (2 ż_t / g + a) + b ẋ_t |ẋ_t|   (the rest CoM x;
//                      a, b = planner.landing_slide_time, landing_slide_gain)
//                    x_c = p_x + v⁺_x τ_c, τ_c = (v⁺_z + √(v⁺_z² + 2g (p_z − z_c))) / g: the
//                      ball's x where its centre descends through z_c = rest_top + r (the
//                      trunk top of the rest pose; the ball comes down ~0.8 s after the hit,
//                      when the landing's squat has ended). The ball's path from there to the
//                      target is monotonic in x, so both ends on one side of the trunk keep it
//                      clear. Only when the ball lands below z_c + margin (CheckClearance).
//                    Bounds by SetClearance: kAhead both ≥ rear + r + margin (the trunk's
//                    rear end past the ball), kBehind both ≤ −(front + r + margin), kNone
//                    loose (≥ −kClearanceLoose, never active).
// Bounds: X_0 = initial (crouched) state; take-off bounds on X_{N−1}; force bounds on U;
// |l_h|, |θ_h|, t_t − t_j, τ_e as in PlannerParams.
#pragma once

#include <limits>
#include <vector>

#include "bbq/model/ball.h"
#include "bbq/model/jump_request.h"
#include "bbq/model/lateral_motion.h"
#include "bbq/model/planar.h"
#include "bbq/plan/params.h"
#include "bbq/plan/plan.h"

namespace bbq {

struct JumpProblemData {
  PlanarModel robot;          // mass, pitch inertia, gravity, foot positions (W)
  BallModel ball;             // radius, e, k_t, contact height
  PlannerParams params;
  double friction = 0.6;      // μ of the ground
  // Hip joints (thigh axes) in the body frame relative to the planar point (the CoM): front
  // (hip_front_x, hip_z), rear (hip_rear_x, hip_z), m.
  // The robot's numbers below are NaN until MakeProblemData (plan/planner.h) sets them from
  // the robot's description.
  static constexpr double kUnset = std::numeric_limits<double>::quiet_NaN();
  double hip_front_x = kUnset, hip_rear_x = kUnset, hip_z = kUnset;
  double foot_center_z = kUnset;  // m, foot centre height in stance (reach is to it)
  double descend_speed_min = 0.1; // m/s, ball must be falling at least this fast at landing
  double thigh_length = kUnset, calf_length = kUnset;  // m, l₁, l₂
  double leg_length_min = kUnset,
         leg_length_max = kUnset;    // m, hip to foot (planner.leg_extension_*)
  double hit_l_max = kUnset;         // m, |l_h| (planner.hit_l_fraction of the trunk's half-length)
  double calf_speed_limit = kUnset;  // rad/s, ω
  double initial_state[6] = {0, kUnset, 0, 0, 0, 0};
  double trunk_half_width = kUnset;  // m, half the trunk top's width (the lateral rule)
  // The robot's sideways start (SetStart; not in the planar NLP): where the lateral motion
  // (model/lateral_motion.h, Plan::lateral) starts from.
  LateralStart lateral_start;
  // For the clearance rows: the trunk box's ends ahead of and behind the CoM (x, m) and the
  // trunk top's height in the landing's rest pose (m).
  double trunk_front = kUnset, trunk_rear = kUnset, rest_top = kUnset;
};

class JumpProblem {
 public:
  static constexpr int kNx = 6, kNu = 4, kNg = 5;  // state, input, global variables
  static constexpr int kEventRows = 11;
  static constexpr int kClearanceRow = 9;     // first clearance row within the event rows
  static constexpr double kClearanceLoose = 100.0;  // m, the rows' lower bound with kNone
  enum Global { kTt = 0, kTh = 1, kLh = 2, kThetaH = 3, kTauE = 4 };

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
  int X(int k) const { return k * (kNx + kNu); }        // index of X_k in w
  int U(int k) const { return k * (kNx + kNu) + kNx; }  // index of U_k in w
  int G(int i) const { return (N_ - 1) * (kNx + kNu) + kNx + i; }
  int event_row() const { return event_row_; }
  // First row of interval k's dynamics block X_{k+1} − f(X_k, U_k, δt) (6 rows, then 4 friction).
  int dynamics_row(int k) const { return 10 * k; }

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
  // Block evaluators; their local variable lists are fixed by the layout above.
  template <class T>
  void DynamicsBlock(const T* in, T* out) const;  // in: X_k, U_k, t_t (11) -> f(...) (6)
  // Σ_i lam_i ∇² DynamicsBlock_i (11×11, row-major), in closed form: the dynamics are
  // polynomial and this is the solvers' most frequent second derivative.
  void DynamicsHessian(const double* in, const double* lam, double* hess) const;
  // Σ_r lam_r ∇² ReachBlock_r (6×6, row-major), in closed form (same reason).
  void ReachHessian(const double* in, const double* lam, double* hess) const;
  template <class T>
  void EventBlock(const T* in, T* out) const;     // in: X_{N−1}, globals (11) -> 9 rows
  template <class T>
  void ReachBlock(const T* in, T* out) const;     // in: X_k (6) -> 2 lengths², 2 rate rows
  void GatherDynamics(const double* w, int k, double* local) const;
  void GatherEvent(const double* w, double* local) const;
  int HessIndex(int r, int c);

  JumpProblemData data_;
  JumpRequest request_;
  Clearance clearance_ = Clearance::kNone;
  double t_jump_ = 0.0;  // s, t_j of request_ (see t_jump())
  int N_, n_, m_, event_row_, reach_row_;
  std::vector<int> jac_rows_, jac_cols_;
  std::vector<int> hess_rows_, hess_cols_;
  // Hessian slots: per dynamics block 11x11 lower, event 11x11 lower, reach 3x3 lower, cost.
  std::vector<int> hess_dyn_, hess_event_, hess_reach_, hess_cost_;
};

}  // namespace bbq
