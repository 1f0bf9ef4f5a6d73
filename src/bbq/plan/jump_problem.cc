#include "bbq/plan/jump_problem.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

namespace bbq {

JumpProblem::JumpProblem(const JumpProblemData& data)
    : data_(data), t_jump_(data.params.t_jump), N_(data.params.knots) {
  layout_.knots = N_;
  n_ = layout_.size();
  // Rows: per interval its dynamics then its friction rows, then the reach rows per knot, then
  // the events.
  constexpr int kIntervalRows = DynamicsConstraint::kRows + FrictionConstraint::kRows;
  int row = 0;
  dynamics_rows_ = {row, kIntervalRows, DynamicsConstraint::kRows,
                    DynamicsConstraint::stages(layout_)};
  friction_rows_ = {row + DynamicsConstraint::kRows, kIntervalRows, FrictionConstraint::kRows,
                    FrictionConstraint::stages(layout_)};
  row += dynamics_rows_.count() + friction_rows_.count();
  reach_rows_ = {row, ReachConstraint::kRows, ReachConstraint::kRows,
                 ReachConstraint::stages(layout_)};
  row += reach_rows_.count();
  event_rows_ = {row, EventConstraint::kRows, EventConstraint::kRows,
                 EventConstraint::stages(layout_)};
  row += event_rows_.count();
  m_ = row;

  // Jacobian structure, in the order JacobianValues writes it: each piece's entries per stage.
  auto jac = [this](const RowBlock& rows, int s) {
    return [this, &rows, s](int i, int c) {
      jac_rows_.push_back(rows.row(s, i));
      jac_cols_.push_back(c);
    };
  };
  for (int k = 0; k < dynamics_rows_.stages; ++k) {
    DynamicsConstraint::JacobianStructure(layout_, k, jac(dynamics_rows_, k));
    FrictionConstraint::JacobianStructure(layout_, k, jac(friction_rows_, k));
  }
  for (int s = 0; s < reach_rows_.stages; ++s)
    ReachConstraint::JacobianStructure(layout_, s, jac(reach_rows_, s));
  EventConstraint::JacobianStructure(layout_, jac(event_rows_, 0));

  // Hessian structure: unique lower-triangle entries; each piece's dense block over its local
  // variables keeps its slot indices. (Friction is linear: no block.) The blocks' order,
  // dynamics, events, reach, then the cost, fixes the entries' order.
  std::map<std::pair<int, int>, int> slot;
  auto index = [&](int a, int b) {
    const std::pair<int, int> key(std::max(a, b), std::min(a, b));
    auto it = slot.find(key);
    if (it != slot.end()) return it->second;
    const int id = static_cast<int>(hess_rows_.size());
    slot.emplace(key, id);
    hess_rows_.push_back(key.first);
    hess_cols_.push_back(key.second);
    return id;
  };
  auto block = [&](const int* vars, int nv, std::vector<int>* slots) {
    for (int i = 0; i < nv; ++i)
      for (int j = 0; j <= i; ++j) slots->push_back(index(vars[i], vars[j]));
  };
  for (int k = 0; k < dynamics_rows_.stages; ++k) {
    int vars[DynamicsConstraint::kVars];
    DynamicsConstraint::Variables(layout_, k, vars);
    block(vars, DynamicsConstraint::kVars, &hess_dyn_);
  }
  {
    int vars[EventConstraint::kVars];
    EventConstraint::Variables(layout_, vars);
    block(vars, EventConstraint::kVars, &hess_event_);
  }
  for (int s = 0; s < reach_rows_.stages; ++s) {
    int vars[ReachConstraint::kVars];
    ReachConstraint::Variables(layout_, s, vars);
    block(vars, ReachConstraint::kVars, &hess_reach_);
  }
  for (int k = 0; k + 1 < N_; ++k)
    for (int j = 0; j < kNu; ++j) hess_cost_.push_back(index(U(k) + j, U(k) + j));
}

void JumpProblem::SetRequest(const JumpRequest& request) {
  request_ = request;
  t_jump_ = std::isnan(request.t_jump) ? data_.params.t_jump : request.t_jump;
}

double JumpProblem::stance_lo() const {
  const double lo = data_.params.stance_min - request_.stance_done;
  return request_.stance_done > 0.0 ? std::max(lo, kStanceLeftMin) : lo;
}

double JumpProblem::stance_hi() const {
  const double hi = data_.params.stance_max - request_.stance_done;
  return request_.stance_done > 0.0 ? std::max(hi, kStanceLeftMin) : hi;
}

const char* ToString(Clearance c) {
  switch (c) {
    case Clearance::kNone: return "none";
    case Clearance::kAhead: return "ahead";
    case Clearance::kBehind: return "behind";
  }
  return "?";
}

JumpProblem::ClearanceCheck JumpProblem::CheckClearance(const double* w) const {
  using E = EventConstraint;
  double out[E::kRows];
  E::Values(inputs(), w, out);
  const double r = data_.ball.radius, m = data_.params.clearance_margin;
  ClearanceCheck c;
  c.applies = request_.target_z < data_.rest_top + m;  // lands below z_c + margin
  c.rest_x = out[E::kClearTarget] + request_.target_x;
  c.descent_x = c.rest_x - out[E::kClearDescent];
  const double lo = std::min(out[E::kClearDescent], out[E::kClearTarget]);
  const double hi = std::max(out[E::kClearDescent], out[E::kClearTarget]);
  c.ahead = lo - (data_.trunk_rear + r + m);
  c.behind = -hi - (data_.trunk_front + r + m);
  return c;
}

void JumpProblem::Bounds(double* w_lo, double* w_hi, double* g_lo, double* g_hi) const {
  const PlannerParams& p = data_.params;
  const double mu = data_.friction;
  std::fill(w_lo, w_lo + n_, -kUnbounded);
  std::fill(w_hi, w_hi + n_, kUnbounded);
  for (int k = 0; k < N_; ++k) {
    w_lo[X(k) + 1] = 0.05;  // CoM above the ground
    if (k + 1 < N_) {
      for (int leg = 0; leg < 2; ++leg) {
        w_lo[U(k) + 2 * leg] = -mu * p.force_z_max;
        w_hi[U(k) + 2 * leg] = mu * p.force_z_max;
        w_lo[U(k) + 2 * leg + 1] = p.force_z_min;
        w_hi[U(k) + 2 * leg + 1] = p.force_z_max;
      }
    }
  }
  for (int i = 0; i < kNx; ++i) w_lo[X(0) + i] = w_hi[X(0) + i] = data_.initial_state[i];
  const int xt = X(N_ - 1);
  w_lo[xt + 2] = -p.takeoff_pitch_max;
  w_hi[xt + 2] = p.takeoff_pitch_max;
  w_lo[xt + 3] = -p.takeoff_vx_max;
  w_hi[xt + 3] = p.takeoff_vx_max;
  w_lo[xt + 4] = p.takeoff_vz_min;
  w_hi[xt + 4] = p.takeoff_vz_max;
  w_lo[xt + 5] = -p.takeoff_pitch_rate_max;
  w_hi[xt + 5] = p.takeoff_pitch_rate_max;
  const double s_lo = stance_lo(), s_hi = stance_hi();
  w_lo[G(kTt)] = t_jump_ + s_lo;
  w_hi[G(kTt)] = t_jump_ + s_hi;
  w_lo[G(kTh)] = t_jump_ + s_lo + p.flight_min;
  w_hi[G(kTh)] = t_jump_ + s_hi + p.flight_max;
  w_lo[G(kLh)] = -data_.hit_l_max;
  w_hi[G(kLh)] = data_.hit_l_max;
  w_lo[G(kThetaH)] = -p.hit_pitch_max;
  w_hi[G(kThetaH)] = p.hit_pitch_max;
  w_lo[G(kTauE)] = 0.02;
  w_hi[G(kTauE)] = 10.0;

  const ConstraintInputs in = inputs();
  for (int k = 0; k < dynamics_rows_.stages; ++k) {
    const int rd = dynamics_rows_.row(k), rf = friction_rows_.row(k);
    DynamicsConstraint::Bounds(g_lo + rd, g_hi + rd);
    FrictionConstraint::Bounds(g_lo + rf, g_hi + rf);
  }
  for (int s = 0; s < reach_rows_.stages; ++s) {
    const int r = reach_rows_.row(s);
    ReachConstraint::Bounds(in, g_lo + r, g_hi + r);
  }
  EventConstraint::Bounds(in, g_lo + event_row(), g_hi + event_row());
}

double JumpProblem::Cost(const double* w) const {
  double c = 0.0;
  for (int k = 0; k + 1 < N_; ++k)
    for (int j = 0; j < kNu; ++j) c += w[U(k) + j] * w[U(k) + j];
  return data_.params.cost_scale * c;
}

void JumpProblem::CostGradient(const double* w, double* grad) const {
  std::fill(grad, grad + n_, 0.0);
  for (int k = 0; k + 1 < N_; ++k)
    for (int j = 0; j < kNu; ++j) grad[U(k) + j] = 2.0 * data_.params.cost_scale * w[U(k) + j];
}

void JumpProblem::Constraints(const double* w, double* g) const {
  const ConstraintInputs in = inputs();
  for (int k = 0; k < dynamics_rows_.stages; ++k) {
    DynamicsConstraint::Values(in, w, k, g + dynamics_rows_.row(k));
    FrictionConstraint::Values(in, w, k, g + friction_rows_.row(k));
  }
  for (int s = 0; s < reach_rows_.stages; ++s)
    ReachConstraint::Values(in, w, s, g + reach_rows_.row(s));
  EventConstraint::Values(in, w, g + event_row());
}

void JumpProblem::JacobianValues(const double* w, double* values) const {
  // Each piece's entries per stage, in the constructor's order.
  const ConstraintInputs in = inputs();
  double* v = values;
  for (int k = 0; k < dynamics_rows_.stages; ++k) {
    DynamicsConstraint::JacobianValues(in, w, k, v);
    v += DynamicsConstraint::kJacobianNnz;
    FrictionConstraint::JacobianValues(in, v);
    v += FrictionConstraint::kJacobianNnz;
  }
  for (int s = 0; s < reach_rows_.stages; ++s) {
    ReachConstraint::JacobianValues(in, w, s, v);
    v += ReachConstraint::kJacobianNnz;
  }
  EventConstraint::JacobianValues(in, w, v);
}

namespace {

// values[slots[i]] += the lower triangle of the dense nv × nv block hess (row-major), the
// slots consumed from *slot on.
void AddLower(const double* hess, int nv, const std::vector<int>& slots, int* slot,
              double* values) {
  int s = *slot;
  for (int i = 0; i < nv; ++i)
    for (int j = 0; j <= i; ++j) values[slots[s++]] += hess[i * nv + j];
  *slot = s;
}

}  // namespace

void JumpProblem::HessianValues(const double* w, double sigma, const double* lambda,
                                double* values) const {
  const ConstraintInputs in = inputs();
  std::fill(values, values + hessian_nnz(), 0.0);
  constexpr int kMaxVars =
      std::max({DynamicsConstraint::kVars, EventConstraint::kVars, ReachConstraint::kVars});
  double hess[kMaxVars * kMaxVars];
  int s = 0;
  for (int k = 0; k < dynamics_rows_.stages; ++k) {
    DynamicsConstraint::Hessian(in, w, k, lambda + dynamics_rows_.row(k), hess);
    AddLower(hess, DynamicsConstraint::kVars, hess_dyn_, &s, values);
  }
  s = 0;
  EventConstraint::Hessian(in, w, lambda + event_row(), hess);
  AddLower(hess, EventConstraint::kVars, hess_event_, &s, values);
  s = 0;
  for (int st = 0; st < reach_rows_.stages; ++st) {
    ReachConstraint::Hessian(in, w, st, lambda + reach_rows_.row(st), hess);
    AddLower(hess, ReachConstraint::kVars, hess_reach_, &s, values);
  }
  for (int i = 0; i < static_cast<int>(hess_cost_.size()); ++i)
    values[hess_cost_[i]] += sigma * 2.0 * data_.params.cost_scale;
}

void JumpProblem::PaperGuess(double* w) const {
  std::fill(w, w + n_, 0.0);
  constexpr double kPaperForce = 175.0;  // N per leg pair (paper §V-C-1)
  for (int k = 0; k < N_; ++k) {
    std::copy(data_.initial_state, data_.initial_state + kNx, w + X(k));
    if (k + 1 < N_) w[U(k) + 1] = w[U(k) + 3] = kPaperForce;
  }
  // From the configured t_j: t_t = 0.2 s, t_h = 0.4 s; shifted with the request's t_j, the
  // take-off kept within the stance left.
  const double shift = t_jump_ - data_.params.t_jump;
  w[G(kTt)] = std::clamp(0.2 + shift, t_jump_ + stance_lo(), t_jump_ + stance_hi());
  w[G(kTh)] = 0.4 + shift + (w[G(kTt)] - (0.2 + shift));
  w[G(kLh)] = 0.0;
  w[G(kThetaH)] = 0.0;
  w[G(kTauE)] = 0.5;
}

void JumpProblem::GeometricGuess(double* w) const {
  // A vertical jump that meets the ball: stance of 0.2 s pushing to take-off speed vz, then
  // the hit where the rising trunk top meets the falling ball. Crude, but every constraint's
  // sign structure is right, which is what the retry needs.
  const PlannerParams& p = data_.params;
  const double g = data_.ball.gravity;
  const double* x0 = data_.initial_state;
  const double stance = std::clamp(0.2, stance_lo(), stance_hi());
  const double vz = std::clamp(1.5, p.takeoff_vz_min, p.takeoff_vz_max);
  const double t_t = t_jump_ + stance;
  const double z_t = x0[1] + 0.5 * vz * stance;
  const double reach = data_.ball.contact_height + data_.ball.radius;
  double t_h = t_t + std::max(p.flight_min, 0.1);
  for (double t = t_t + p.flight_min; t < t_t + p.flight_max; t += 1e-3) {
    const double d = t - t_t;
    const double zb = request_.ball_z + request_.ball_vz * t - 0.5 * g * t * t;
    if (zb - reach <= z_t + vz * d - 0.5 * g * d * d) {
      t_h = t;
      break;
    }
  }
  std::fill(w, w + n_, 0.0);
  const double az = vz / stance;
  const double fz = 0.5 * data_.robot.mass * (g + az);
  for (int k = 0; k < N_; ++k) {
    const double s = static_cast<double>(k) / (N_ - 1);
    double* x = w + X(k);
    std::copy(x0, x0 + kNx, x);
    x[1] = x0[1] + 0.5 * az * (s * stance) * (s * stance);
    x[4] = az * s * stance;
    if (k + 1 < N_) w[U(k) + 1] = w[U(k) + 3] = fz;
  }
  const double d = t_h - t_t;
  const double vz_ball = request_.ball_vz - g * t_h;
  const double vz_after = -data_.ball.restitution * (vz_ball - (vz - g * d)) + (vz - g * d);
  const double z_hit = request_.ball_z + request_.ball_vz * t_h - 0.5 * g * t_h * t_h;
  const double z_land = request_.target_z + data_.ball.radius;
  const double tau = LandingTime(z_hit, vz_after, z_land, g);
  w[G(kTt)] = t_t;
  w[G(kTh)] = t_h;
  w[G(kTauE)] = std::isfinite(tau) ? tau : 0.5;
}

double JumpProblem::MaxViolation(const double* w) const {
  std::vector<double> lo(n_), hi(n_), glo(m_), ghi(m_), g(m_);
  Bounds(lo.data(), hi.data(), glo.data(), ghi.data());
  Constraints(w, g.data());
  double viol = 0.0;
  for (int i = 0; i < n_; ++i) viol = std::max({viol, lo[i] - w[i], w[i] - hi[i]});
  for (int i = 0; i < m_; ++i) viol = std::max({viol, glo[i] - g[i], g[i] - ghi[i]});
  if (!std::isfinite(viol)) return std::numeric_limits<double>::infinity();
  return viol;
}

}  // namespace bbq
