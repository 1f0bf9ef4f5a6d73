// Jump controller: convex MPC on the 3D single-rigid-body model (DESIGN.md §5; Di Carlo et al.
// 2018) tracking the planner's reference up to take-off, with the paper's terminal cost and
// dynamic horizon. The output is a function of (state, reference, t, parameters) and of the
// commands sent within the last loop latency (step 1b; forgotten after a gap in t); the QP's
// previous active set is also kept, a warm start that changes the speed, not the solution.
//
// Each Compute(state, reference, t):
//   1. Measured SRBM state x_0 = [Θ, p, ω, ṗ, g] (srbm3d.h): Θ = ZYX Euler angles of R_WB;
//      with the state's centroidal estimate (robot_state.h) p = c, ṗ = ċ (whole-robot CoM) and
//      ω = Ic⁻¹ L, the locked rate, so that the SRBM's ṗ and Iω are the robot's exact linear
//      and angular momentum (m c̈ = Σ f + m g, L̇ = Σ r_i × f_i hold for any leg motion) and
//      the take-off leaves the plan's ballistic flight and flight pitch rate. Without it,
//      p = p_WB + R_WB c_B (c_B = com_offset), ω = R_WB ω_B, ṗ = v_WB + R_WB (ω_B × c_B).
//   1b. Loop latency L (command_latency): the torques computed from a measurement at t_m act
//      from t = t_m + L. x_0 is the measured state rolled forward over [t_m, t) with the
//      commands sent in [t_m − L, t_m) (kept; each acts for its tick), through the same SRBM
//      (measured feet and yaw); everything below is at t. With L = 0, x_0 is the measurement.
//   2. Dynamic horizon (DESIGN.md §3.3, Algorithm 1 with the sign fixed): with T = t_t − t,
//      dt = T / h; if dt < dt_min, h = max(1, ⌊T / dt_min⌋) and dt = T / h, so that the last
//      knot lands exactly on t_t (dt ≥ dt_min); if T < dt_min, one knot of T (at least 1 ms):
//      the take-off stays the terminal knot to the end (a dt_min knot past t_t asked for less
//      force in the last 10 ms and lost the landing term: measured 2-4 cm of landing).
//   3. Trunk-rate offset: while the legs move, the trunk turns at ω_trunk = ω + d, not at the
//      locked ω (d = −Ic⁻¹ h_legs, the legs' own angular momentum). d, measured now and held
//      over the horizon, enters the angle dynamics, Θ̇ = R_zᵀ (ω + d), as an affine term
//      through the constant gravity state (A(Θ, g) = R_zᵀ d / g). The plan's angles assume
//      Θ̇ = R_zᵀ ω, so their reference is bent by the same offset to meet the plan at take-off:
//      Θ_ref(τ) = Θ_plan(τ) − R_zᵀ d (t_t − τ). The take-off state, which the flight keeps, is
//      then the plan's in both angle and locked rate. (A filtered slope ḋ in the prediction
//      helped at 0 ms but hurt at 8 ms latency: measured, not kept.)
//      Knot k (k = 0 .. h−1) spans [t + k dt, t + (k+1) dt]: A_k, B_k from the SRBM at the
//      reference yaw and feet r_i = p_foot,i − p_ref(t + k dt) (feet at their measured ground
//      contact points, fixed during stance), discretised exactly (zero-order hold; A³ = 0 for
//      this model, so Ad = I + A dt + A² dt²/2, Bd = B dt + A B dt²/2); reference
//      x_ref,k+1 = reference(t + (k+1) dt) (bent as above; continued past t_t with the last
//      interval's rate, JumpReference::Extrapolated); feet in contact as measured now.
//   4. QP (qp/mpc_qp.h): Σ ‖x_k − x_ref,k‖²_Q + ‖u_k‖²_W (Q's roll: q_angle[0] +
//      lateral_roll_weight × the reference's stance_lateral_shift) with Q_p = terminal_scale Q on
//      x_h plus, when the horizon ends at take-off, landing_weight ((∇x_land · e_h)² + (∇y_land ·
//      e_h)²), e_h = x_h − x_ref,h: the first-order landing error, along and across, of the
//      take-off error (the plan's landing gradient and lateral gain; with a hit roll in the
//      reference, the lateral term holds the landing at the plan's lateral shift), friction
//      pyramids (μ) and 0 ≤ f_z ≤ force_max; solved by a qp::QpSolver (qp::DenseQpSolver
//      unless another is given).
//   5. Torques from the first knot's forces f_i (ground on robot, W; DESIGN.md §3.5):
//      the leg pushes the ground with −f_i, so τ_i = J_iᵀ R_WBᵀ (−f_i) = −J_iᵀ R_WBᵀ f_i,
//      J_i = ∂p_foot,i,B / ∂q_i (LegKinematics::FootJacobian); plus the rotors' share
//      I_r q̈_ref (rotor_inertia): q̈_ref by central second differences (±5 ms) of the leg's
//      inverse kinematics to its fixed foot along the reference's trunk motion (relative to
//      now: position of the CoM reference, pitch of the bent angle reference). A feedforward:
//      feeding back a measured q̈ would cancel inertia through the loop's delay, which
//      destabilised the trunk's roll at 8 ms latency (measured). Feet not in contact: τ_i = 0.
// If no foot is in contact, or the QP fails, the command is zero (status in last()).
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "bbq/control/jump_mpc_params.h"
#include "bbq/control/robot_state.h"
#include "bbq/model/leg_kinematics.h"
#include "bbq/model/params.h"
#include "bbq/model/srbm3d.h"
#include "bbq/plan/plan.h"
#include "bbq/qp/dense_qp_solver.h"
#include "bbq/qp/mpc_qp.h"
#include "bbq/qp/qp_solver.h"

namespace bbq {

// The trajectory the MPC tracks: SRBM states (13, srbm3d.h layout) at increasing times t (s,
// on the controller's clock), linearly interpolated and held constant outside [t.front(),
// t.back()]; take-off at t_takeoff (s).
struct JumpReference {
  std::vector<double> t;
  std::vector<Srbm3d::State> x;
  double t_takeoff = 0.0;
  // ∂ landing x / ∂ take-off state (SRBM layout, m per unit; zero if unknown): the plan's
  // landing_gradient, for the terminal cost's landing term.
  Srbm3d::State landing_gradient = Srbm3d::State::Zero();
  // ∂ landing y / ∂ take-off state through the roll at the hit, φ_t + ω_x (t_h − t_t).
  Srbm3d::State lateral_landing_gradient = Srbm3d::State::Zero();
  // m, |y_t − y_j|: how far the stance moves the CoM sideways (the plan's lateral motion), for
  // the roll weight (JumpMpcParams::lateral_roll_weight).
  double stance_lateral_shift = 0.0;

  // Throws std::invalid_argument if empty, sizes differ or t does not increase.
  void Validate() const;
  Srbm3d::State At(double time) const;
  // As At, but after t.back() the last interval's rate continues (the stance's final
  // acceleration): the target of a knot that ends past take-off.
  Srbm3d::State Extrapolated(double time) const;
};

// The planner's planar CoM trajectory [x, z, θ, ẋ, ż, θ̇] (plan/plan.h, sagittal plane y = 0,
// zero roll and yaw) as a JumpReference: Θ = (0, θ, 0), p = (x, 0, z), ω = (0, θ̇, 0),
// ṗ = (ẋ, 0, ż), g = gravity (with plan.lateral_moves, y and ẏ are the plan's lateral motion,
// model/lateral_motion.h; else 0); with a plan.hit_roll φ_h ≠ 0 (a lateral shift of the landing)
// the roll Θ_x and its rate ω_x follow φ_h S(σ) over the stance (S: the smoothstep, at rest at
// both ends; see the .cc), so the take-off, and thus the hit, has roll φ_h.
// Plan times are from the ball's release; `t_release` (s) is the
// release on the controller's clock. Throws std::invalid_argument for a plan without knots.
JumpReference JumpReferenceFromPlan(const Plan& plan, double t_release, double gravity);

class JumpMpc {
 public:
  // The QP of a horizon of h knots has at most h · qp::MpcQp::kNu variables (12 forces per
  // knot) and h · kRowsPerKnot rows (per knot and foot: 4 friction rows, 1 normal-force row).
  static constexpr int kRowsPerKnot = 5 * qp::MpcQp::kFeet;
  struct Diagnostics {
    int horizon = 0;
    double dt = 0.0;  // s
    qp::QpInfo qp;
    Srbm3d::State x0 = Srbm3d::State::Zero();  // measured SRBM state
    Eigen::Vector3d rate_offset = Eigen::Vector3d::Zero();        // d, rad/s (W)
    bool held = false;  // the forces of an earlier solve (Compute's resolve_period)
  };

  // Throws std::invalid_argument for parameters outside their documented ranges.
  // `command_latency` (s, ≥ 0): how long after Compute its torques act (the loop latency).
  // `solver`: the QP solver (qp/qp_solver.h); null: qp::DenseQpSolver sized for the horizon,
  // the real-time one. A given solver must take horizon · kNu variables and horizon ·
  // kRowsPerKnot rows.
  JumpMpc(const JumpMpcParams& params, const RobotParams& robot, const WorldParams& world,
          double command_latency = 0.0, std::unique_ptr<qp::QpSolver> solver = nullptr);

  // Torques for the tick at time t (s). Throws std::invalid_argument for an invalid reference.
  // t: the measurement's time; the command acts from t + command_latency.
  // resolve_period > 0 (s; an MPC run at a lower rate than the loop, e.g. LandParams::
  // squat_mpc_period): less than this after the last QP solve, no QP; that solve's forces
  // for the knot that holds t + command_latency, mapped to torques at this state as step 5
  // (last().held). It solves anyway if there is no such solve: none yet (or ForgetSolve), a
  // gap in the ticks, another set of feet in contact, or t past its horizon. 0: every tick.
  JointCommand Compute(const RobotState& state, const JumpReference& reference, double t,
                       double resolve_period = 0.0);
  // The next Compute solves its QP (a new reference).
  void ForgetSolve() { solved_.valid = false; }

  const Diagnostics& last() const { return last_; }
  const qp::QpSolver& solver() const { return *solver_; }
  const JumpMpcParams& params() const { return p_; }

  // Dynamic horizon of step 2 for T = t_t − t (s): the knot count and dt (s).
  static void DynamicHorizon(double time_to_takeoff, int max_horizon, double dt_min, int* horizon,
                             double* dt);
  // Exact zero-order hold of the SRBM (step 3; valid since A³ = 0).
  static void DiscretizeSrbm(const Srbm3d::StateMatrix& A, const Srbm3d::InputMatrix& B, double dt,
                             Srbm3d::StateMatrix* Ad, Srbm3d::InputMatrix* Bd);
  // The measured SRBM state of step 1.
  Srbm3d::State MeasuredState(const RobotState& state) const;

 private:
  void Remember(double t_meas, const Srbm3d::Input& u);
  // Step 5: the torques of forces u (W) at `state` (feet foot_W, rate offset d, time t).
  JointCommand Torques(const RobotState& state, const Eigen::Matrix3d& R_WB,
                       const Srbm3d::FootVectors& foot_W, const qp::MpcQp::InputVector& u,
                       const JumpReference& reference, const Eigen::Vector3d& d, double t) const;
  // The reference at τ with its angles bent by the trunk-rate offset (step 3).
  Srbm3d::State BentReference(const JumpReference& reference, double tau,
                              const Eigen::Vector3d& rate_offset) const;
  // Joint torques of one stance leg's own dynamics along the reference at t (step 5).
  Eigen::Vector3d LegFeedforward(int leg, const RobotState& state, const Eigen::Vector3d& foot_W,
                                 const JumpReference& reference,
                                 const Eigen::Vector3d& rate_offset, double t) const;
  // The SRBM at state x (yaw, lever arms to the feet) with the trunk-rate offset (step 3).
  void ContinuousModel(const Srbm3d::FootVectors& foot_W, const Srbm3d::State& x,
                       const Eigen::Vector3d& rate_offset, Srbm3d::StateMatrix* A,
                       Srbm3d::InputMatrix* B) const;

  JumpMpcParams p_;
  double latency_;  // s
  double gravity_;
  LegKinematics kin_;
  Srbm3d model_;
  qp::MpcQp::Weights weights_;
  qp::MpcQp mpc_;
  std::unique_ptr<qp::QpSolver> solver_;
  Diagnostics last_;
  double last_t_meas_ = -1e9;  // s, the previous call's measurement time
  // Commands sent within the last latency (time sent, forces), oldest first.
  static constexpr int kHistory = 64;
  std::array<std::pair<double, Srbm3d::Input>, kHistory> history_{};
  int history_size_ = 0;
  // The last QP solution's timing (its first knot starts at t, s), for Compute's
  // resolve_period; valid until a failed solve, a gap in the ticks or ForgetSolve.
  struct Solved {
    bool valid = false;
    double t = 0.0, dt = 0.0;
    int horizon = 0;
    std::array<bool, kNumLegs> contact{};
  };
  Solved solved_;
};

}  // namespace bbq
