#include "bbq/control/jump_mpc.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "bbq/control/base_state.h"

namespace bbq {
namespace {

JumpMpcParams Checked(const JumpMpcParams& p) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("JumpMpc: " + what); };
  if (p.horizon < 1 || p.horizon > 16)
    fail("horizon " + std::to_string(p.horizon) + " not in [1, 16]");
  if (!(p.dt_min > 0.0)) fail("dt_min " + std::to_string(p.dt_min) + " s must be > 0");
  if (!(p.friction > 0.0)) fail("friction must be > 0");
  if (!(p.force_max > 0.0)) fail("force_max must be > 0 N");
  if (!(p.terminal_scale >= 1.0)) fail("terminal_scale must be >= 1 (Q_p >= Q)");
  if (!(p.force_weight > 0.0)) fail("force_weight must be > 0 (strictly convex QP)");
  for (const auto* a : {&p.q_angle, &p.q_position, &p.q_angular_velocity, &p.q_velocity})
    for (double w : *a)
      if (!(w >= 0.0)) fail("state weights must be >= 0");
  return p;
}

qp::MpcQp::Weights MakeWeights(const JumpMpcParams& p) {
  qp::MpcQp::Weights w;
  for (int i = 0; i < 3; ++i) {
    w.Q(Srbm3d::kTheta + i) = p.q_angle[i];
    w.Q(Srbm3d::kPos + i) = p.q_position[i];
    w.Q(Srbm3d::kOmega + i) = p.q_angular_velocity[i];
    w.Q(Srbm3d::kVel + i) = p.q_velocity[i];
  }
  w.Q(Srbm3d::kGravity) = 0.0;  // a constant state: nothing to track
  w.Q_terminal = p.terminal_scale * w.Q;
  w.W.setConstant(p.force_weight);
  return w;
}

}  // namespace

void JumpReference::Validate() const {
  if (t.empty() || t.size() != x.size()) {
    throw std::invalid_argument("JumpReference: " + std::to_string(t.size()) + " times and " +
                                std::to_string(x.size()) + " states (need the same, >= 1)");
  }
  for (size_t k = 1; k < t.size(); ++k) {
    if (!(t[k] > t[k - 1])) {
      throw std::invalid_argument("JumpReference: times must increase (index " + std::to_string(k) +
                                  ")");
    }
  }
}

Srbm3d::State JumpReference::At(double time) const {
  if (time <= t.front()) return x.front();
  if (time >= t.back()) return x.back();
  const size_t k = size_t(std::upper_bound(t.begin(), t.end(), time) - t.begin());  // t[k] > time
  const double s = (time - t[k - 1]) / (t[k] - t[k - 1]);
  return x[k - 1] + s * (x[k] - x[k - 1]);
}

Srbm3d::State JumpReference::Extrapolated(double time) const {
  if (time <= t.back() || t.size() < 2) return At(time);
  const size_t n = t.size() - 1;
  return x[n] + ((time - t[n]) / (t[n] - t[n - 1])) * (x[n] - x[n - 1]);
}

JumpReference JumpReferenceFromPlan(const Plan& plan, double t_release, double gravity) {
  if (plan.t.empty() || plan.t.size() != plan.states.size()) {
    throw std::invalid_argument("JumpReferenceFromPlan: plan has " + std::to_string(plan.t.size()) +
                                " knot times and " + std::to_string(plan.states.size()) +
                                " states");
  }
  JumpReference ref;
  ref.t_takeoff = t_release + plan.t_takeoff;
  if (plan.lateral_moves)
    ref.stance_lateral_shift = std::abs(plan.lateral.takeoff_y - plan.lateral.y0);
  // The hit roll (plan.h hit_roll; 0 for a ball and target in the sagittal plane): the roll
  // reference rises as φ_h S(σ), S = 3σ² − 2σ³, σ = (t − t_0)/(t_t − t_0) over the stance, so
  // it leaves the crouch and reaches take-off at rest (roll rate 0: the roll at the hit is the
  // take-off's). The terminal cost's lateral term ∇y · (x_h − x_ref,h) thus drives the
  // first-order lateral landing, ∇y · x_h, to lateral_landing_gain φ_h = the wanted shift.
  const double roll = plan.hit_roll;
  const double t0 = plan.t.front(), span = plan.t_takeoff - plan.t.front();
  for (size_t k = 0; k < plan.t.size(); ++k) {
    const Vector6d& s = plan.states[k];  // [x, z, θ, ẋ, ż, θ̇]
    Srbm3d::State x = Srbm3d::State::Zero();
    if (roll != 0.0 && span > 0.0) {
      const double sigma = std::clamp((plan.t[k] - t0) / span, 0.0, 1.0);
      x(Srbm3d::kTheta + 0) = roll * sigma * sigma * (3.0 - 2.0 * sigma);
      x(Srbm3d::kOmega + 0) = roll * 6.0 * sigma * (1.0 - sigma) / span;
    }
    x(Srbm3d::kTheta + 1) = s(2);
    x(Srbm3d::kPos + 0) = s(0);
    x(Srbm3d::kPos + 2) = s(1);
    if (plan.lateral_moves)  // the sideways motion (model/lateral_motion.h) from t_j
      plan.lateral.AtStance(plan.t[k] - plan.t_jump, s(1), s(4), &x(Srbm3d::kPos + 1),
                            &x(Srbm3d::kVel + 1));
    x(Srbm3d::kOmega + 1) = s(5);
    x(Srbm3d::kVel + 0) = s(3);
    x(Srbm3d::kVel + 2) = s(4);
    x(Srbm3d::kGravity) = gravity;
    ref.t.push_back(t_release + plan.t[k]);
    ref.x.push_back(x);
  }
  const Vector6d& g = plan.landing_gradient;  // [x, z, θ, ẋ, ż, θ̇]
  ref.landing_gradient(Srbm3d::kPos + 0) = g(0);
  ref.landing_gradient(Srbm3d::kPos + 2) = g(1);
  ref.landing_gradient(Srbm3d::kTheta + 1) = g(2);
  ref.landing_gradient(Srbm3d::kVel + 0) = g(3);
  ref.landing_gradient(Srbm3d::kVel + 2) = g(4);
  ref.landing_gradient(Srbm3d::kOmega + 1) = g(5);
  ref.lateral_landing_gradient(Srbm3d::kTheta + 0) = plan.lateral_landing_gain;
  ref.lateral_landing_gradient(Srbm3d::kOmega + 0) =
      plan.lateral_landing_gain * (plan.t_hit - plan.t_takeoff);
  ref.Validate();
  return ref;
}

JumpMpc::JumpMpc(const JumpMpcParams& params, const RobotParams& robot, const WorldParams& world,
                 double command_latency, std::unique_ptr<qp::QpSolver> solver)
    : p_(Checked(params)),
      latency_(command_latency >= 0.0 ? command_latency
                                      : throw std::invalid_argument("JumpMpc: latency < 0")),
      gravity_(world.gravity),
      kin_(robot),
      model_(robot, robot.mass),
      weights_(MakeWeights(p_)),
      mpc_(p_.horizon),
      solver_(solver ? std::move(solver)
                     : std::make_unique<qp::DenseQpSolver>(qp::MpcQp::kNu * p_.horizon,
                                                           kRowsPerKnot * p_.horizon)) {}

void JumpMpc::ContinuousModel(const Srbm3d::FootVectors& foot_W, const Srbm3d::State& x,
                              const Eigen::Vector3d& rate_offset, Srbm3d::StateMatrix* A,
                              Srbm3d::InputMatrix* B) const {
  Srbm3d::FootVectors r_W;
  for (int i = 0; i < kNumLegs; ++i) r_W[i] = foot_W[i] - x.segment<3>(Srbm3d::kPos);
  model_.Continuous(x(Srbm3d::kTheta + 2), r_W, A, B);
  if (gravity_ > 0.0)
    A->block<3, 1>(Srbm3d::kTheta, Srbm3d::kGravity) =
        A->block<3, 3>(Srbm3d::kTheta, Srbm3d::kOmega) * (rate_offset / gravity_);
}

Srbm3d::State JumpMpc::BentReference(const JumpReference& reference, double tau,
                                     const Eigen::Vector3d& rate_offset) const {
  Srbm3d::State xr = reference.Extrapolated(tau);
  const double left = std::max(0.0, reference.t_takeoff - tau);  // ∫_τ^{t_t} d ds = d (t_t − τ)
  xr.segment<3>(Srbm3d::kTheta) -=
      Srbm3d::RotZ(xr(Srbm3d::kTheta + 2)).transpose() * (rate_offset * left);
  return xr;
}

Eigen::Vector3d JumpMpc::LegFeedforward(int leg, const RobotState& state,
                                        const Eigen::Vector3d& foot_W,
                                        const JumpReference& reference,
                                        const Eigen::Vector3d& rate_offset, double t) const {
  // The trunk at τ relative to now (t): p_WB + Δc(τ), R_WB R_y(Δθ(τ)) along the bent reference.
  constexpr double kStep = 5e-3;  // s, of the central differences
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  const Srbm3d::State x_now = BentReference(reference, t, rate_offset);
  Eigen::Vector3d p_WB[3];
  Eigen::Matrix3d R[3];
  Eigen::Vector3d q[3];  // leg joints at t − δ, t, t + δ, foot fixed
  const Eigen::Vector3d foot_centre = foot_W + Eigen::Vector3d(0.0, 0.0, kin_.robot().foot_radius);
  for (int s = 0; s < 3; ++s) {
    const Srbm3d::State xr = BentReference(reference, t + (s - 1) * kStep, rate_offset);
    const double dtheta = xr(Srbm3d::kTheta + 1) - x_now(Srbm3d::kTheta + 1);
    R[s] = R_WB * Eigen::AngleAxisd(dtheta, Eigen::Vector3d::UnitY()).toRotationMatrix();
    p_WB[s] = state.p_WB + xr.segment<3>(Srbm3d::kPos) - x_now.segment<3>(Srbm3d::kPos);
    if (!kin_.InverseKinematics(leg, R[s].transpose() * (foot_centre - p_WB[s]), &q[s]))
      return Eigen::Vector3d::Zero();  // out of reach along the reference: no feedforward
  }
  const double inv_d2 = 1.0 / (kStep * kStep);
  const Eigen::Vector3d ddq = (q[2] - 2.0 * q[1] + q[0]) * inv_d2;
  const Eigen::Vector3d dq = (q[2] - q[0]) * (0.5 / kStep);
  const RobotParams& rp = kin_.robot();
  const double rotor[3] = {rp.armature_hip_thigh, rp.armature_hip_thigh, rp.armature_calf};
  Eigen::Vector3d tau;
  for (int j = 0; j < 3; ++j) {
    tau[j] = (p_.rotor_feedforward ? rotor[j] * ddq[j] : 0.0) + p_.joint_damping * dq[j];
    if (p_.joint_friction_speed > 0.0)
      tau[j] += p_.joint_friction * std::tanh(dq[j] / p_.joint_friction_speed);
  }
  if (!p_.link_feedforward) return tau;
  // Thigh and calf as point masses: τ += J_cᵀ R_WBᵀ m (a_c + g ẑ), a_c their world
  // acceleration along the reference (the leg carries them; the GRF need not).
  for (int link = 1; link <= 2; ++link) {
    const double m = link == 1 ? rp.thigh_mass : rp.calf_mass;
    const Eigen::Vector3d c = link == 1 ? Eigen::Vector3d(rp.thigh_com_x, 0.0, rp.thigh_com_z)
                                        : Eigen::Vector3d(rp.calf_com_x, 0.0, rp.calf_com_z);
    Eigen::Vector3d p_c[3];
    Eigen::Matrix3d J_c;
    for (int s = 0; s < 3; ++s)
      p_c[s] = p_WB[s] + R[s] * kin_.LinkPoint(leg, link, q[s], c, s == 1 ? &J_c : nullptr);
    const Eigen::Vector3d a_c = (p_c[2] - 2.0 * p_c[1] + p_c[0]) * inv_d2;
    tau += J_c.transpose() * (R_WB.transpose() * (m * (a_c + Eigen::Vector3d(0, 0, gravity_))));
  }
  return tau;
}

void JumpMpc::Remember(double t_meas, const Srbm3d::Input& u) {
  // Keep the commands of the last `latency` (and one more): drop the oldest when full.
  int first = 0;
  while (first < history_size_ && history_[first].first < t_meas - latency_ - 1e-3) ++first;
  if (history_size_ - first == kHistory) ++first;
  for (int k = first; k < history_size_; ++k) history_[k - first] = history_[k];
  history_size_ -= first;
  history_[history_size_++] = {t_meas, u};
}

void JumpMpc::DynamicHorizon(double time_to_takeoff, int max_horizon, double dt_min, int* horizon,
                             double* dt) {
  const double T = time_to_takeoff;
  if (!(T >= dt_min)) {  // also NaN
    *horizon = 1;
    *dt = T > 1e-3 ? T : 1e-3;
    return;
  }
  int h = max_horizon;
  if (T / h < dt_min) h = std::max(1, int(std::floor(T / dt_min)));
  *horizon = h;
  *dt = T / h;
}

void JumpMpc::DiscretizeSrbm(const Srbm3d::StateMatrix& A, const Srbm3d::InputMatrix& B, double dt,
                             Srbm3d::StateMatrix* Ad, Srbm3d::InputMatrix* Bd) {
  const Srbm3d::StateMatrix A2 = A * A;
  *Ad = Srbm3d::StateMatrix::Identity() + dt * A + (0.5 * dt * dt) * A2;
  *Bd = dt * B + (0.5 * dt * dt) * (A * B);
}

Srbm3d::State JumpMpc::MeasuredState(const RobotState& state) const {
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  Srbm3d::State x;
  x.segment<3>(Srbm3d::kTheta) = EulerZyx(R_WB);
  x(Srbm3d::kGravity) = gravity_;
  if (state.has_centroidal) {
    x.segment<3>(Srbm3d::kPos) = state.com_W;
    x.segment<3>(Srbm3d::kOmega) = state.Ic_W.ldlt().solve(state.L_W);
    x.segment<3>(Srbm3d::kVel) = state.vcom_W;
    return x;
  }
  const Eigen::Vector3d c_B(p_.com_offset[0], p_.com_offset[1], p_.com_offset[2]);
  x.segment<3>(Srbm3d::kPos) = state.p_WB + R_WB * c_B;
  x.segment<3>(Srbm3d::kOmega) = R_WB * state.w_B;
  x.segment<3>(Srbm3d::kVel) = state.v_WB + R_WB * state.w_B.cross(c_B);
  return x;
}

JointCommand JumpMpc::Compute(const RobotState& state, const JumpReference& reference,
                              double t_meas, double resolve_period) {
  reference.Validate();
  JointCommand cmd;
  last_ = Diagnostics{};
  const Eigen::Matrix3d R_WB = state.q_WB.toRotationMatrix();
  const Srbm3d::State x_meas = MeasuredState(state);

  // Feet: ground contact points (foot centre minus the foot radius along z), in W.
  Srbm3d::FootVectors foot_W;
  bool any_contact = false;
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d q_leg = state.q.segment<3>(3 * i);
    foot_W[i] = state.p_WB + R_WB * kin_.FootPosition(i, q_leg) -
                Eigen::Vector3d(0.0, 0.0, kin_.robot().foot_radius);
    any_contact |= state.contact[i];
  }
  if (!any_contact) {
    last_.qp.status = qp::QpStatus::kInfeasible;
    return cmd;
  }

  // Trunk-rate offset (step 3): d = ω_trunk − ω now, held over the horizon.
  const Eigen::Vector3d d =
      state.has_centroidal ? Eigen::Vector3d(R_WB * state.w_B - x_meas.segment<3>(Srbm3d::kOmega))
                           : Eigen::Vector3d::Zero();
  const double gap = t_meas - last_t_meas_;
  const bool continuous = gap > 0.0 && gap <= 5e-3;  // else: first tick or a gap in the ticks
  last_t_meas_ = t_meas;
  last_.rate_offset = d;
  if (!continuous) solved_.valid = false;

  // Between re-solves (less than resolve_period after the last): that solve's forces for the
  // knot that holds t (step 5 at this state).
  const double t_act = t_meas + latency_;
  if (solved_.valid && solved_.contact == state.contact && t_act >= solved_.t - 1e-9 &&
      t_act - solved_.t < resolve_period - 1e-9 &&
      t_act < solved_.t + solved_.horizon * solved_.dt) {
    const int k =
        std::min(static_cast<int>((t_act - solved_.t) / solved_.dt + 1e-9), solved_.horizon - 1);
    const qp::MpcQp::InputVector u = mpc_.Force(solver_->solution(), k);
    last_.held = true;
    last_.horizon = solved_.horizon;
    last_.dt = solved_.dt;
    last_.qp.status = qp::QpStatus::kSolved;
    Remember(t_meas, u);
    return Torques(state, R_WB, foot_W, u, reference, d, t_act);
  }

  // Loop latency (step 1b): the command computed now acts from t = t_meas + latency; until then
  // the commands already sent act. x_0 is the measured state rolled over them with the model.
  if (!continuous) history_size_ = 0;
  Srbm3d::State x0 = x_meas;
  const double t = t_meas + latency_;
  if (latency_ > 0.0 && history_size_ > 0) {
    Srbm3d::StateMatrix A;
    Srbm3d::InputMatrix B;
    ContinuousModel(foot_W, x_meas, d, &A, &B);
    for (int k = 0; k < history_size_; ++k) {
      const auto& [t_k, u_k] = history_[k];
      if (t_k < t_meas - latency_ - 1e-9) continue;  // already acted before now
      const double t_next = k + 1 < history_size_ ? history_[k + 1].first : t_meas;
      Srbm3d::StateMatrix Ad;
      Srbm3d::InputMatrix Bd;
      DiscretizeSrbm(A, B, t_next - t_k, &Ad, &Bd);
      x0 = (Ad * x0 + Bd * u_k).eval();
    }
  }
  last_.x0 = x0;
  int h = 0;
  double dt = 0.0;
  DynamicHorizon(reference.t_takeoff - t, p_.horizon, p_.dt_min, &h, &dt);
  last_.horizon = h;
  last_.dt = dt;
  for (int k = 0; k < h; ++k) {
    Srbm3d::StateMatrix A;
    Srbm3d::InputMatrix B;
    ContinuousModel(foot_W, reference.At(t + k * dt), d, &A, &B);
    qp::MpcQp::Knot& knot = mpc_.knot(k);
    DiscretizeSrbm(A, B, dt, &knot.A, &knot.B);
    knot.x_ref = BentReference(reference, t + (k + 1) * dt, d);
    for (int i = 0; i < kNumLegs; ++i) knot.contact[i] = state.contact[i];
  }
  // The landing term applies when the last knot is the take-off (not the 1 ms knot past it).
  const bool ends_at_takeoff = std::abs(t + h * dt - reference.t_takeoff) < 1e-9;
  weights_.terminal_directions.setZero();
  if (ends_at_takeoff) {
    weights_.terminal_directions.col(0) = std::sqrt(p_.landing_weight) * reference.landing_gradient;
    weights_.terminal_directions.col(1) =
        std::sqrt(p_.landing_weight) * reference.lateral_landing_gradient;
  }
  // The roll weight of a jump that moves the trunk sideways (jump_mpc_params.h).
  weights_.Q(Srbm3d::kTheta) =
      p_.q_angle[0] + p_.lateral_roll_weight * reference.stance_lateral_shift;
  weights_.Q_terminal(Srbm3d::kTheta) = p_.terminal_scale * weights_.Q(Srbm3d::kTheta);
  mpc_.Build(x0, h, weights_, p_.friction, p_.force_max);
  last_.qp = solver_->Solve(mpc_.H(), mpc_.g(), mpc_.constraints(), mpc_.lower(), mpc_.upper(),
                            p_.warm_start);
  if (last_.qp.status != qp::QpStatus::kSolved) {
    solved_.valid = false;
    Remember(t_meas, Srbm3d::Input::Zero());
    return cmd;
  }

  solved_ = {true, t, dt, h, state.contact};
  const qp::MpcQp::InputVector u = mpc_.Force(solver_->solution(), 0);
  Remember(t_meas, u);
  return Torques(state, R_WB, foot_W, u, reference, d, t);
}

JointCommand JumpMpc::Torques(const RobotState& state, const Eigen::Matrix3d& R_WB,
                              const Srbm3d::FootVectors& foot_W, const qp::MpcQp::InputVector& u,
                              const JumpReference& reference, const Eigen::Vector3d& d,
                              double t) const {
  JointCommand cmd;
  for (int i = 0; i < kNumLegs; ++i) {
    const Eigen::Vector3d f_W = u.segment<3>(3 * i);
    cmd.grf_W[i] = f_W;
    if (!state.contact[i]) continue;
    const Eigen::Matrix3d J = kin_.FootJacobian(i, state.q.segment<3>(3 * i));
    cmd.tau.segment<3>(3 * i) = -J.transpose() * (R_WB.transpose() * f_W);
    cmd.tau.segment<3>(3 * i) += LegFeedforward(i, state, foot_W[i], reference, d, t);
  }
  return cmd;
}

}  // namespace bbq
