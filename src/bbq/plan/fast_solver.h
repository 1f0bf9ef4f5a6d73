// FastSolver: a primal-dual interior-point method for the jump NLP (plan/jump_problem.h) whose
// Newton systems are solved by a Riccati recursion over the knots, bordered by the 5 global
// variables and the equality rows of the hit event. Same problem, same layout, same results
// as IPOPT (plan/ipopt_solver.h, the reference and fallback); on the paper grid ≈ 8× less
// CPU time per solve (bbq bench planner --solver both).
//
// Problem (JumpProblem):  min f(w)  s.t.  g_lo ≤ g(w) ≤ g_hi,  w_lo ≤ w ≤ w_hi.
// Each inequality row i gets a slack s_i (g_i(w) − s_i = 0, g_lo,i ≤ s_i ≤ g_hi,i); equality
// rows (g_lo = g_hi) stay as they are; variables with w_lo = w_hi (the initial state X_0) are
// fixed and leave the problem. The barrier problem
//   min φ_μ(w, s) = f(w) − μ Σ ln(w − w_lo) − μ Σ ln(w_hi − w) − μ Σ ln(s − s_lo) − μ Σ ln(s_hi −
//   s) s.t. c(w, s) = [g_E(w) − g_lo,E ; g_I(w) − s] = 0
// is solved for a decreasing sequence μ_j (Fiacco–McCormick, "monotone" as in IPOPT:
// μ ← max(tol/10, min(κ_μ μ, μ^θ_μ)) once the barrier error E_μ ≤ κ_ε μ), with the primal-dual
// Newton step of Wächter & Biegler (2006) and their filter line search (θ = ‖c‖₁ vs φ_μ, the
// switching condition with Armijo on φ_μ, up to 4 second-order corrections on the first trial,
// the
// fraction-to-the-boundary rule τ = max(τ_min, 1 − μ), separate primal and bound-dual steps,
// and the κ_Σ safeguard on the bound multipliers). The exact Hessian of the Lagrangian comes
// from the problem (closed form for the dynamics and leg-reach blocks, forward AD elsewhere).
//
// The Newton system. Eliminating the bound multipliers gives Σ_w = Z_l/(w − w_lo) + Z_u/(w_hi − w)
// and Σ_s alike; eliminating the slacks, and then the inequality multipliers, folds every
// inequality row into the Hessian: W̃ = W + Σ_w + J_Iᵀ D J_I with D = diag(1/(1/Σ_s + δ_c)).
// (Inequality rows are stage-local — friction on U_k, leg reach on X_k, event inequalities on
// (X_{N−1}, globals) — so the fold keeps the block structure.) What remains is
//   [ W̃ + δ_w I   J_Eᵀ ] [dw ]   [r_w]
//   [ J_E        −δ_c I ] [dλ_E] = [r_E]
// with J_E the dynamics rows x_{k+1} = A_k x_k + B_k u_k + e_k t_t (exact +I on x_{k+1}) and
// the 5 event equality rows. Order it as a chain (x_k, u_k, λ_k for k = 0..N−1) bordered by
// b = [globals p (5), event-equality multipliers ν (5)]:
//   K = [K_cc K_cb; K_bc K_bb].
// K_cc is an LQ problem with fixed x_0 and is factorised by the backward Riccati recursion
//   R̂_k = R_k + B_kᵀ P_{k+1} B_k,  Ŝ_k = S_k + B_kᵀ P_{k+1} A_k,  K_k = −R̂_k⁻¹ Ŝ_k,
//   P_k = Q_k + A_kᵀ P_{k+1} A_k + Ŝ_kᵀ K_k,   P_{N−1} = Q_{N−1},
// with an LDLᵀ factorisation of each Jacobi-scaled 4×4 R̂_k (its pivots are the reduced
// Hessian's, so their signs are K_cc's inertia); the border is eliminated by the 10×10 Schur
// complement S = K_bb − K_bc K_cc⁻¹ K_cb (one extra chain solve per border column), factorised
// by a symmetric eigendecomposition of D S D (D Jacobi scaling: S's diagonal spans many decades
// once bounds are nearly active). By Sylvester's law of inertia, inertia(K) = inertia(K_cc) +
// inertia(S), so K has the inertia IPOPT asks for (n positive, m_E negative eigenvalues: the
// Hessian is positive definite on the null space of the linearised equalities) exactly when
// the negative R̂_k pivots and negative eigenvalues of S number n_ν = 5 and none is (near)
// zero. That is the inertia test of IPOPT's regularisation: otherwise δ_w grows (first 1e-4,
// then ×100; later starting from δ_w,last/3 and ×8); a singular border gets δ_c = 1e-8 μ^¼ on
// the event rows. A KKT solve costs O(N (n_x³ + n_u³)) for the recursion plus 11 O(N n_x²)
// substitutions, ≈ 10⁵ flops for N = 20, where IPOPT hands MUMPS a general 475-row sparse
// LDLᵀ (73 % of its time).
//
// Termination: scaled KKT error E_0 ≤ tol (IPOPT's s_d, s_c scaling with s_max = 100) and
// ‖c‖∞ ≤ constraint_tolerance/10; when the line search stalls, E_0 ≤ fast_acceptable_tol
// (IPOPT's acceptable level) is accepted too. Failures are reported, never thrown: iteration limit,
// thread-CPU limit (planner.max_cpu_s, or NlpStart::cpu_limit_ms), line search failure (no
// restoration phase: the caller falls back to IPOPT), non-finite function values, a
// regularisation that does not restore the inertia.
// Local infeasibility (kInfeasible): the line search fails — no step along the Newton direction
// is acceptable to the filter, where IPOPT would enter its restoration phase — while the rows
// are still violated by more than kInfeasibleViolation (1e-3; the independent check accepts
// 1e-6). Measured on the ball-at-rest line (x 0, z 1.56, target x 3.30..3.60 m; 3.30 is
// solved): every start of every infeasible target ends so, with violations 0.05-0.37 and IPOPT
// agreeing (locally infeasible or no convergence in 200 iterations), in 4-5 ms instead of
// IPOPT's 0.3-0.5 s. It is a local verdict, as IPOPT's: the planner tries its other starts.
//
// Warm start: w, λ and the bound multipliers of a previous solution, pushed into the interior
// by warm_bound_push, with μ_0 = fast_warm_mu_init.
//
// Allocation: all workspace is sized in the constructor for the problem's structure; Solve()
// with a caller-held NlpResult whose vectors already have the right size does not touch the
// heap (tests/plan/test_fast_solver.cc counts malloc and operator new).
#pragma once

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>
#include <array>
#include <chrono>
#include <optional>
#include <vector>

#include "bbq/plan/jump_problem.h"
#include "bbq/plan/nlp_result.h"
#include "bbq/plan/nlp_solver.h"
#include "bbq/plan/params.h"

namespace bbq {

class FastSolver final : public NlpSolver {
 public:
  // Sets up for `problem`'s structure (knots, sparsity); throws std::invalid_argument if the
  // structure is not the stage-wise one described above.
  FastSolver(const JumpProblem& problem, const PlannerParams& params);

  // Solves `problem` (same structure as at construction; the request may differ).
  NlpResult Solve(const JumpProblem& problem, const NlpStart& start, bool warm) override;
  // Same, into `result`; no heap allocation once result's vectors have their final sizes.
  void Solve(const JumpProblem& problem, const NlpStart& start, bool warm, NlpResult* result);
  const char* name() const override { return "fast"; }
  const char* label() const override { return "the fast solver"; }

 private:
  static constexpr int kNx = JumpProblem::kNx, kNu = JumpProblem::kNu, kNg = JumpProblem::kNg;
  static constexpr int kNs = kNx + kNu;   // stage variables (x_k, u_k)
  static constexpr int kMaxBorderEq = 8;  // equality rows outside the dynamics (event: 5)
  static constexpr int kMaxBorder = kNg + kMaxBorderEq;
  using Mat10 = Eigen::Matrix<double, kNs, kNs>;
  using Mat6 = Eigen::Matrix<double, kNx, kNx>;
  using Mat4 = Eigen::Matrix<double, kNu, kNu>;
  using MatB = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxBorder, kMaxBorder>;
  using VecB = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBorder, 1>;

  enum class Factor { kOk, kChainNotConvex, kBorderNotConvex, kBorderSingular };
  struct Step {  // a Newton step: primal, slack, multipliers, bound multipliers
    std::vector<double> dw, ds, dlam, dzl, dzu, dvl, dvu;
  };
  struct Exit {  // how a solve ends
    NlpResult::Status status;
    const char* message;  // a string literal ("" on convergence)
  };
  using MaybeExit = std::optional<Exit>;  // empty: the solve goes on

  // The steps of Solve, in the order of an iteration (Wächter & Biegler 2006, Algorithm A).
  // They share the iterate (w_, s_, λ, z, v and their derivatives) and the state of the solve
  // in progress (members below); a step that can end the solve says how.
  // Checks `problem` against the set-up and `start`, loads the bounds, and sets the starting
  // point (SetStartingPoint) with f, ∇f, J, W at it; then μ_0, the filter's θ limits from θ at
  // the start, an empty filter, δ_w,last = 0 and the CPU limit of this solve.
  MaybeExit Initialize(const JumpProblem& problem, const NlpStart& start, bool warm);
  // w pushed into the interior of its bounds (IPOPT §3.6), λ and the bound multipliers from
  // `start` if `warm` gives them all (z ≥ warm_bound_push), else λ = 0, z = 1; g(w); the slacks
  // s = g(w) pushed alike, v from λ. Non-finite guess or g: the exit.
  MaybeExit SetStartingPoint(const JumpProblem& problem, const NlpStart& start, bool warm);
  // At the start of iteration `iter`: converged (E_0 ≤ tol, ‖c‖∞ ≤ constraint_tolerance/10),
  // or a limit reached (iterations, thread CPU since the start of Solve).
  MaybeExit TestConvergence(int iter) const;
  // Monotone barrier update: μ ← max(μ_min, min(κ_μ μ, μ^θ_μ)) while E_μ ≤ κ_ε μ, the filter
  // emptied at each new μ; then τ = max(τ_min, 1 − μ).
  void UpdateBarrier();
  // Builds W̃ and the dynamics blocks at the iterate and factorises K with the smallest
  // δ_w (and δ_c on a singular border) that gives it the wanted inertia (IPOPT §3.1); sets
  // delta_w_last_ when δ_w > 0. Exit if δ_w would exceed kDeltaWMax.
  MaybeExit FactorizeWithInertiaCorrection();
  // The Newton step step_ for μ from that factorisation, and its largest primal and
  // bound-dual step lengths alpha_max_, alpha_z_ (fraction to the boundary). Exit if not finite.
  MaybeExit ComputeSearchDirection();
  // Backtracking filter line search along step_ from alpha_max_ (IPOPT §2.3), with second-order
  // corrections after a rejected first trial (§2.4). On return without an exit the accepted
  // point is in wt_, st_, gt_ and the step taken is soc_taken_ ? soc_ : step_ with lengths
  // alpha_, alpha_dual_; theta_, phi_ are the current point's, switching_ok_ the accepted
  // trial's. A stall (α < α_min): LineSearchStalled.
  MaybeExit FilterLineSearch(const JumpProblem& problem);
  // Adds (θ, φ_μ) of the current point, with the margins γ_θ, γ_φ, to the filter unless the
  // accepted step was an f-type one (switching condition and Armijo).
  void AugmentFilter();
  // w, s, g ← the accepted trial point's.
  void AcceptTrialPoint();
  // λ += α dλ; z, v += α_z dz, dv, each then clamped to [μ/(κ_Σ d), κ_Σ μ/d] with d its
  // (new) distance to its bound (§2.2 (16)). Along the step the line search took.
  void UpdateMultipliers();
  // Copies the iterate, cost and the times since the start of Solve into `res`.
  void Finish(const Exit& exit, NlpResult* res) const;

  // The line search's pieces.
  // Fraction to the boundary with τ = tau_: the largest primal step *ap and bound-dual step
  // *az in (0, 1] along `st`.
  void MaxSteps(const Step& st, double* ap, double* az) const;
  // ∇φ_μ · (dw, ds) along step_.
  double BarrierSlope() const;
  // The trial point w + a·st.dw, s + a·st.ds into wt_, st_ and its g into gt_; its θ and φ_μ
  // (always written); false if either is not finite.
  bool Trial(const JumpProblem& problem, const Step& st, double a, double* th, double* ph);
  bool InFilter(double th, double ph) const;
  // Whether a trial (θ, φ) with step length `a` is acceptable to the filter and gives
  // sufficient progress over (theta_, phi_): Armijo on φ_μ if the switching condition holds,
  // else a cut in θ or φ; sets switching_ok_ (to the switching condition) unless rejected by
  // θ_max or the filter first.
  bool Acceptable(double a, double th, double ph);
  // Up to kMaxSoc second-order corrections of the first trial (its point in wt_, st_, gt_):
  // c_soc ← α_soc c_soc + c(trial), each step from the same factorisation; stops when one is
  // not finite or cuts θ by less than κ_soc. true if one is accepted: then soc_taken_, and
  // alpha_, alpha_dual_ are its step lengths.
  bool SecondOrderCorrection(const JumpProblem& problem);
  // The end of a stalled line search (no restoration phase): converged at IPOPT's acceptable
  // level, locally infeasible if the rows are still violated by more than
  // kInfeasibleViolation (module comment), else a failure.
  Exit LineSearchStalled() const;

  // Structure.
  // Reads the bound values from `problem` (they change with JumpProblem::SetStart) and the
  // bounded sides from them; nullptr, or why they do not fit the structure of the set-up.
  const char* LoadBounds(const JumpProblem& problem);
  double* HessSlot(int a, int b);  // storage of W̃(a, b) in the block form, or nullptr
  int StageOf(int v) const { return v < g0_ ? v / kNs : -1; }

  // One iteration's pieces.
  // f, ∇f, J, W (and g unless have_g: g_ already holds g(w_)) at w_; false if not finite.
  bool EvalAt(const JumpProblem& problem, bool have_g);
  void BuildBlocks();                       // W̃ and the dynamics blocks from J, W, Σ
  Factor Factorize(double delta_w, double delta_c);
  void SolveChain(const double* rw, const double* rl, double* dw, double* dl) const;
  void SolveKkt(const double* rw, const double* rl, double* dw, double* dl) const;
  // The step for barrier μ with constraint residual c (c(w, s), or the SOC's c_soc).
  void ComputeStep(double mu, const std::vector<double>& c, Step* step);
  void Residual(const double* g, const double* s, std::vector<double>* c) const;
  double BarrierError(double mu, double* primal) const;  // E_μ; *primal = ‖c‖∞
  double Theta(const double* g, const double* s) const;
  double Phi(double f, const double* w, const double* s, double mu) const;
  double RowViolation() const;  // max over rows of g(w_)'s distance outside [g_lo, g_hi]

  PlannerParams params_;
  int N_, n_, m_, nnz_j_, nnz_h_, g0_;
  int n_border_eq_;
  std::vector<double> w_lo_, w_hi_, g_lo_, g_hi_;
  std::vector<char> fixed_, has_lo_, has_hi_, row_eq_, s_lo_, s_hi_;
  std::vector<int> dyn_row_of_;           // row -> interval k, or −1
  std::vector<int> border_eq_rows_;       // equality rows outside the dynamics
  std::vector<int> jrow_start_, jentry_;  // CSR of the Jacobian triplets (entry indices)
  std::vector<int> jrow_, jcol_;
  std::vector<double*> hess_dst_a_, hess_dst_b_;  // per Hessian triplet
  std::vector<double*> jac_dst_;                  // dynamics triplets -> Jx/Ju/Jg, else nullptr
  std::vector<int> fold_start_;                   // per inequality row: fold pairs
  std::vector<double*> fold_dst_;
  std::vector<int> fold_a_, fold_b_;  // triplet indices of the pair

  // Iterates and their derivatives.
  std::vector<double> w_, s_, lam_, zl_, zu_, vl_, vu_;
  std::vector<double> g_, grad_, jac_, hess_, gradL_;
  double f_ = 0.0;
  // Trial point.
  std::vector<double> wt_, st_, gt_;
  // Step.
  std::vector<double> dw_, ds_, dlam_, dzl_, dzu_, dvl_, dvu_, rw_, rl_, dtmp_, ltmp_;
  std::vector<double> sig_w_, sig_s_, fold_d_, csoc_, rl_soc_;
  Step step_, soc_;
  std::vector<int> dyn_start_;  // first row of interval k's dynamics

  // Blocks (stage k: x_k, u_k; stage N−1: x only, top-left 6×6).
  std::vector<Mat10> W_;                             // W̃ + δ_w I on stage k
  Eigen::Matrix<double, kNg, kNg> Hpp_;              // W̃ + δ_w I on the globals
  std::vector<Mat10> Wb_;                            // W̃ before δ_w
  std::vector<Eigen::Matrix<double, kNs, kNg>> Cb_;  // W̃(stage k, globals)
  Eigen::Matrix<double, kNg, kNg> Hppb_;
  std::vector<Mat6> Jx_;                             // ∂g_k/∂x_k = −A_k
  std::vector<Eigen::Matrix<double, kNx, kNu>> Ju_;  // ∂g_k/∂u_k = −B_k
  std::vector<Eigen::Matrix<double, kNx, kNg>> Jg_;  // ∂g_k/∂p
  // Riccati factorisation.
  std::vector<Mat6> P_;
  std::vector<Eigen::Matrix<double, kNu, kNx>> Su_, K_;
  std::vector<Eigen::LDLT<Mat4>> Ru_;                    // of D_k R̂_k D_k
  std::vector<Eigen::Matrix<double, kNu, 1>> ru_scale_;  // D_k
  template <class M>
  auto RuSolve(int k, const M& b) const {  // R̂_k⁻¹ b
    using R = Eigen::Matrix<double, kNu, M::ColsAtCompileTime>;
    return R(ru_scale_[k].asDiagonal() * Ru_[k].solve(R(ru_scale_[k].asDiagonal() * b)));
  }
  mutable std::vector<Eigen::Matrix<double, kNx, 1>> sv_;
  mutable std::vector<Eigen::Matrix<double, kNu, 1>> kff_;
  // Border: columns of K_cb (n + m each), Y = K_cc⁻¹ K_cb, Schur factors.
  std::vector<double> kcb_, y_;
  std::array<int, kMaxBorder> col_first_{}, col_last_{};  // nonzero range of each K_cb column
  MatB Kbb_, S_;
  Eigen::SelfAdjointEigenSolver<MatB> S_eig_;  // of D S D
  VecB s_scale_;
  double delta_c_ = 0.0;

  // Filter.
  std::vector<double> filter_theta_, filter_phi_;
  int filter_size_ = 0;

  // The solve in progress (set by Initialize unless noted).
  std::chrono::steady_clock::time_point wall_start_;  // set by Solve
  double cpu_start_ms_ = 0.0;                         // thread CPU at the start (Solve)
  double cpu_limit_ms_ = 0.0;                         // thread-CPU limit of this solve
  int max_iterations_ = 0;                            // iteration limit of this solve
  double viol_tol_ = 0.0;                             // ‖c‖∞ for convergence
  double mu_min_ = 0.0;                               // μ's floor, tol/10
  double mu_ = 0.0, tau_ = 0.0;                       // barrier, fraction to the boundary
  double theta_max_ = 0.0, theta_min_ = 0.0;          // filter's θ limits
  double delta_w_last_ = 0.0;                         // last δ_w > 0, 0 if none yet
  // The iteration in progress: the step's lengths (ComputeSearchDirection, FilterLineSearch),
  // θ, φ_μ and its slope at the current point, and what the line search accepted.
  double alpha_max_ = 0.0, alpha_z_ = 0.0;
  double theta_ = 0.0, phi_ = 0.0, dphi_ = 0.0;
  double alpha_ = 0.0, alpha_dual_ = 0.0;
  bool soc_taken_ = false;     // the accepted step is soc_, not step_
  bool switching_ok_ = false;  // f-type step: no filter augmentation
};

}  // namespace bbq
