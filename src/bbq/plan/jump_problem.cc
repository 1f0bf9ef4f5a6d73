#include "bbq/plan/jump_problem.h"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>

#include "bbq/model/jet.h"

namespace bbq {
namespace {

constexpr double kInf = 1e20;  // IPOPT's default nlp_upper_bound_inf is 1e19
constexpr int kDynVars = JumpProblem::kNx + JumpProblem::kNu + 1;  // X_k, U_k, t_t
constexpr int kEventVars = JumpProblem::kNx + JumpProblem::kNg;    // X_{N−1}, globals
constexpr int kReachVars = 6;
constexpr int kReachRows = 4;
constexpr double kDiscMin = 1e-6;  // (m/s)², floor of the clearance row's discriminant

// Dense derivatives of a small block out = f(in) through Jets (model/jet.h).
template <int NV, int NR, class F>
void BlockJacobian(const F& f, const double* in, double* jac) {
  using J = Jet<NV, false>;
  J jin[NV], jout[NR];
  for (int i = 0; i < NV; ++i) jin[i] = J::Variable(in[i], i);
  f(jin, jout);
  for (int r = 0; r < NR; ++r)
    for (int i = 0; i < NV; ++i) jac[r * NV + i] = jout[r].g[i];
}

template <int NV, int NR, class F>
void BlockHessian(const F& f, const double* in, const double* lambda, double* hess) {
  using J = Jet<NV, true>;
  J jin[NV], jout[NR];
  for (int i = 0; i < NV; ++i) jin[i] = J::Variable(in[i], i);
  f(jin, jout);
  std::fill(hess, hess + NV * NV, 0.0);
  for (int r = 0; r < NR; ++r) {
    if (lambda[r] == 0.0) continue;
    for (int i = 0; i < NV * NV; ++i) hess[i] += lambda[r] * jout[r].h[i];
  }
}

}  // namespace

JumpProblem::JumpProblem(const JumpProblemData& data)
    : data_(data), t_jump_(data.params.t_jump), N_(data.params.knots) {
  n_ = (N_ - 1) * (kNx + kNu) + kNx + kNg;
  reach_row_ = 10 * (N_ - 1);
  event_row_ = reach_row_ + kReachRows * (N_ - 1);
  m_ = event_row_ + kEventRows;

  // Jacobian structure, in the order JacobianValues writes it.
  auto jac = [this](int r, int c) {
    jac_rows_.push_back(r);
    jac_cols_.push_back(c);
  };
  for (int k = 0; k + 1 < N_; ++k) {
    const int r0 = 10 * k;
    for (int i = 0; i < kNx; ++i) {
      for (int j = 0; j < kNx + kNu; ++j) jac(r0 + i, X(k) + j);  // X_k, U_k contiguous
      jac(r0 + i, G(kTt));
      jac(r0 + i, X(k + 1) + i);
    }
    for (int leg = 0; leg < 2; ++leg) {
      jac(r0 + 6 + 2 * leg, U(k) + 2 * leg);
      jac(r0 + 6 + 2 * leg, U(k) + 2 * leg + 1);
      jac(r0 + 7 + 2 * leg, U(k) + 2 * leg);
      jac(r0 + 7 + 2 * leg, U(k) + 2 * leg + 1);
    }
  }
  for (int k = 1; k < N_; ++k)
    for (int i = 0; i < kReachRows; ++i)
      for (int j = 0; j < kReachVars; ++j) jac(reach_row_ + kReachRows * (k - 1) + i, X(k) + j);
  for (int i = 0; i < kEventRows; ++i) {
    for (int j = 0; j < kNx; ++j) jac(event_row_ + i, X(N_ - 1) + j);
    for (int j = 0; j < kNg; ++j) jac(event_row_ + i, G(j));
  }

  // Hessian structure: unique lower-triangle entries, each block keeps its slot indices.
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
  for (int k = 0; k + 1 < N_; ++k) {
    int vars[kDynVars];
    for (int j = 0; j < kNx + kNu; ++j) vars[j] = X(k) + j;
    vars[kNx + kNu] = G(kTt);
    for (int i = 0; i < kDynVars; ++i)
      for (int j = 0; j <= i; ++j) hess_dyn_.push_back(index(vars[i], vars[j]));
  }
  {
    int vars[kEventVars];
    for (int j = 0; j < kNx; ++j) vars[j] = X(N_ - 1) + j;
    for (int j = 0; j < kNg; ++j) vars[kNx + j] = G(j);
    for (int i = 0; i < kEventVars; ++i)
      for (int j = 0; j <= i; ++j) hess_event_.push_back(index(vars[i], vars[j]));
  }
  for (int k = 1; k < N_; ++k)
    for (int i = 0; i < kReachVars; ++i)
      for (int j = 0; j <= i; ++j) hess_reach_.push_back(index(X(k) + i, X(k) + j));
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

template <class T>
void JumpProblem::DynamicsBlock(const T* in, T* out) const {
  const T dt = (in[kNx + kNu] - t_jump_) * (1.0 / (N_ - 1));
  PlanarStep<T, T>(data_.robot, in, in + kNx, dt, out);
}

template <class T>
void JumpProblem::EventBlock(const T* in, T* out) const {
  const BallModel& b = data_.ball;
  const double g = b.gravity;
  const T* q = in;  // take-off state
  const T& t_t = in[kNx + kTt];
  const T& t_h = in[kNx + kTh];
  const T& l_h = in[kNx + kLh];
  const T& theta_h = in[kNx + kThetaH];
  const T& tau_e = in[kNx + kTauE];
  const T dur = t_h - t_t;

  T q_hit[6];
  PlanarFlight(q, dur, g, q_hit);
  q_hit[2] = theta_h;  // tied to the flight by row 2

  const double p0[2] = {request_.ball_x, request_.ball_z};
  const double v0[2] = {request_.ball_vx, request_.ball_vz};
  T p_ball[2], v_ball[2];
  BallisticState(p0, v0, g, t_h, p_ball, v_ball);

  T off_x, off_z;
  BallCentreOffset(b, theta_h, l_h, &off_x, &off_z);
  out[0] = p_ball[0] - q_hit[0] - off_x;
  out[1] = p_ball[1] - q_hit[1] - off_z;
  out[2] = theta_h - q[2] - q[5] * dur;

  T v_out[2], approach;
  CollideBall(b, q_hit, l_h, v_ball, v_out, &approach);
  const double z_land = request_.target_z + b.radius;
  out[3] = p_ball[1] + v_out[1] * tau_e - 0.5 * g * tau_e * tau_e - z_land;
  out[4] = p_ball[0] + v_out[0] * tau_e - request_.target_x;
  out[5] = v_out[1] - g * tau_e;
  out[6] = approach;
  out[7] = q[4] * dur - 0.5 * g * dur * dur;
  out[8] = dur;

  // Clearance rows (header): the rest CoM x against the ball's descent through z_c.
  using std::sqrt;
  const PlannerParams& pp = data_.params;
  const T vx_abs = Value(q[3]) < 0.0 ? -q[3] : q[3];
  const T x_rest = q[0] + q[3] * (q[4] * (2.0 / g) + pp.landing_slide_time) +
                   pp.landing_slide_gain * q[3] * vx_abs;
  const double z_c = data_.rest_top + b.radius;
  T disc = v_out[1] * v_out[1] + 2.0 * g * (p_ball[1] - z_c);
  if (Value(disc) < kDiscMin) disc = T(kDiscMin);  // never reaches z_c: held at the apex
  const T tau_c = (v_out[1] + sqrt(disc)) * (1.0 / g);
  out[9] = x_rest - (p_ball[0] + v_out[0] * tau_c);
  out[10] = x_rest - request_.target_x;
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
  double local[kEventVars], out[kEventRows];
  GatherEvent(w, local);
  EventBlock(local, out);
  const double r = data_.ball.radius, m = data_.params.clearance_margin;
  ClearanceCheck c;
  c.applies = request_.target_z < data_.rest_top + m;  // lands below z_c + margin
  c.rest_x = out[kClearanceRow + 1] + request_.target_x;
  c.descent_x = c.rest_x - out[kClearanceRow];
  const double lo = std::min(out[kClearanceRow], out[kClearanceRow + 1]);
  const double hi = std::max(out[kClearanceRow], out[kClearanceRow + 1]);
  c.ahead = lo - (data_.trunk_rear + r + m);
  c.behind = -hi - (data_.trunk_front + r + m);
  return c;
}

template <class T>
void JumpProblem::ReachBlock(const T* in, T* out) const {
  const PlanarModel& r = data_.robot;
  const double l1 = data_.thigh_length, l2 = data_.calf_length;
  const double omega = data_.params.leg_speed_fraction * data_.calf_speed_limit;
  const double foot_x[2] = {r.foot_front_x, r.foot_rear_x};
  const double hip[2] = {data_.hip_front_x, data_.hip_rear_x};
  for (int leg = 0; leg < 2; ++leg) {
    T hx, hz;
    RotatePlanar<T, double>(in[2], hip[leg], data_.hip_z, &hx, &hz);
    const T dx = foot_x[leg] - in[0] - hx, dz = data_.foot_center_z - in[1] - hz;
    const T len2 = dx * dx + dz * dz;
    // ṗ_hip = v + θ̇ (h_z, −h_x)  (d/dθ of R b, model/planar.h)
    const T s = -(dx * (in[3] + in[5] * hz) + dz * (in[4] - in[5] * hx));
    const T c = (len2 - (l1 * l1 + l2 * l2)) * (1.0 / (2.0 * l1 * l2));
    out[leg] = len2;
    out[2 + leg] = s * s - (omega * omega * l1 * l1 * l2 * l2) * (1.0 - c * c);
  }
}

void JumpProblem::DynamicsHessian(const double* in, const double* lam, double* hess) const {
  // Σ_i lam_i ∇² f_i for f = PlanarStep(X, U, δt(t_t)), in: [x z θ ẋ ż θ̇ | u0..u3 | t_t].
  // Only a_θ is curved in (X, U) (r × f is bilinear in CoM position and force), and t_t enters
  // through δt = c (t_t − t_j), c = 1/(N − 1):
  //   f_p = p + δt v + ½ δt² a(X, U),  f_v = v + δt a(X, U)   (p, v, a per axis x, z, θ).
  const PlanarModel& m = data_.robot;
  constexpr int kT = kNx + kNu, kU = kNx;
  const double c = 1.0 / (N_ - 1), dt = (in[kT] - t_jump_) * c;
  const double* u = in + kU;
  const double inv_m = 1.0 / m.mass, inv_i = 1.0 / m.inertia;
  const double rfx = m.foot_front_x - in[0], rfz = m.foot_front_z - in[1];
  const double rrx = m.foot_rear_x - in[0], rrz = m.foot_rear_z - in[1];
  double a[3];
  PlanarAcceleration(m, in, u, a);
  // ∇a_i over the 11 inputs (zero in θ, rates and t_t).
  double da[3][kDynVars] = {};
  da[0][kU + 0] = da[0][kU + 2] = inv_m;
  da[1][kU + 1] = da[1][kU + 3] = inv_m;
  da[2][0] = (u[1] + u[3]) * inv_i;
  da[2][1] = -(u[0] + u[2]) * inv_i;
  da[2][kU + 0] = rfz * inv_i;
  da[2][kU + 1] = -rfx * inv_i;
  da[2][kU + 2] = rrz * inv_i;
  da[2][kU + 3] = -rrx * inv_i;
  std::fill(hess, hess + kDynVars * kDynVars, 0.0);
  auto add = [hess](int i, int j, double v) {
    hess[i * kDynVars + j] += v;
    if (i != j) hess[j * kDynVars + i] += v;
  };
  double tt = 0.0;
  for (int i = 0; i < 3; ++i) {
    tt += lam[i] * c * c * a[i];
    add(kT, i + 3, lam[i] * c);                          // ∂²(δt v)/∂t ∂v
    const double wt = lam[i] * dt * c + lam[i + 3] * c;  // ∂²/∂t ∂y of ½δt² a, δt a
    for (int y = 0; y < kT; ++y)
      if (da[i][y] != 0.0) add(kT, y, wt * da[i][y]);
  }
  add(kT, kT, tt);
  // ∇²a_θ: ∂²/∂x ∂u_fz = ∂²/∂x ∂u_rz = 1/I, ∂²/∂z ∂u_fx = ∂²/∂z ∂u_rx = −1/I.
  const double wyy = (0.5 * dt * dt * lam[2] + dt * lam[5]) * inv_i;
  add(kU + 1, 0, wyy);
  add(kU + 3, 0, wyy);
  add(kU + 0, 1, -wyy);
  add(kU + 2, 1, -wyy);
}

void JumpProblem::ReachHessian(const double* in, const double* lam, double* hess) const {
  // Σ lam_r ∇² ReachBlock_r over X = [x z θ ẋ ż θ̇], by the chain rule on ReachBlock's
  // intermediates (d = foot − CoM − hip, S = −d · ṗ_hip, C = cos of the knee angle):
  //   ∇²|d|² = 2(∇d_x ∇d_xᵀ + ∇d_z ∇d_zᵀ + d_x ∇²d_x + d_z ∇²d_z),
  //   ∇²(S² − K(1 − C²)) = 2(∇S ∇Sᵀ + S ∇²S) + 2K(∇C ∇Cᵀ + C ∇²C).
  using V = Eigen::Matrix<double, kReachVars, 1>;
  using M = Eigen::Matrix<double, kReachVars, kReachVars>;
  const PlanarModel& r = data_.robot;
  const double l1 = data_.thigh_length, l2 = data_.calf_length;
  const double omega = data_.params.leg_speed_fraction * data_.calf_speed_limit;
  const double K = omega * omega * l1 * l1 * l2 * l2, inv2l = 1.0 / (2.0 * l1 * l2);
  const double foot_x[2] = {r.foot_front_x, r.foot_rear_x};
  const double hip[2] = {data_.hip_front_x, data_.hip_rear_x};
  const double ct = std::cos(in[2]), st = std::sin(in[2]);
  const double vx = in[3], vz = in[4], vt = in[5];
  M H = M::Zero();
  for (int leg = 0; leg < 2; ++leg) {
    // R(θ) (h, h_z); ∂hx/∂θ = hz, ∂hz/∂θ = −hx
    const double hx = ct * hip[leg] + st * data_.hip_z, hz = ct * data_.hip_z - st * hip[leg];
    const double dx = foot_x[leg] - in[0] - hx, dz = data_.foot_center_z - in[1] - hz;
    V gdx = V::Zero(), gdz = V::Zero();
    gdx(0) = -1.0;
    gdx(2) = -hz;
    gdz(1) = -1.0;
    gdz(2) = hx;
    M hdx = M::Zero(), hdz = M::Zero();
    hdx(2, 2) = hx;
    hdz(2, 2) = hz;
    const double len2 = dx * dx + dz * dz;
    const V glen = 2.0 * (dx * gdx + dz * gdz);
    const M hlen = 2.0 * (gdx * gdx.transpose() + gdz * gdz.transpose() + dx * hdx + dz * hdz);
    // S = −(dx A + dz B), A = ẋ + θ̇ hz, B = ż − θ̇ hx.
    const double A = vx + vt * hz, B = vz - vt * hx;
    V gA = V::Zero(), gB = V::Zero();
    gA(3) = 1.0;
    gA(5) = hz;
    gA(2) = -vt * hx;
    gB(4) = 1.0;
    gB(5) = -hx;
    gB(2) = -vt * hz;
    M hA = M::Zero(), hB = M::Zero();
    hA(2, 5) = hA(5, 2) = -hx;
    hA(2, 2) = -vt * hz;
    hB(2, 5) = hB(5, 2) = -hz;
    hB(2, 2) = vt * hx;
    const double S = -(dx * A + dz * B);
    const V gS = -(A * gdx + dx * gA + B * gdz + dz * gB);
    const M hS = -(gdx * gA.transpose() + gA * gdx.transpose() + A * hdx + dx * hA +
                   gdz * gB.transpose() + gB * gdz.transpose() + B * hdz + dz * hB);
    const double C = (len2 - (l1 * l1 + l2 * l2)) * inv2l;
    const V gC = inv2l * glen;
    const M hC = inv2l * hlen;
    H += lam[leg] * hlen;
    H += lam[2 + leg] *
         (2.0 * (gS * gS.transpose() + S * hS) + 2.0 * K * (gC * gC.transpose() + C * hC));
  }
  using RowMajorM = Eigen::Matrix<double, kReachVars, kReachVars, Eigen::RowMajor>;
  Eigen::Map<RowMajorM> out(hess);
  out = H;
}

void JumpProblem::GatherDynamics(const double* w, int k, double* local) const {
  std::copy(w + X(k), w + X(k) + kNx + kNu, local);
  local[kNx + kNu] = w[G(kTt)];
}

void JumpProblem::GatherEvent(const double* w, double* local) const {
  std::copy(w + X(N_ - 1), w + X(N_ - 1) + kNx, local);
  std::copy(w + G(0), w + G(0) + kNg, local + kNx);
}

void JumpProblem::Bounds(double* w_lo, double* w_hi, double* g_lo, double* g_hi) const {
  const PlannerParams& p = data_.params;
  const double mu = data_.friction;
  std::fill(w_lo, w_lo + n_, -kInf);
  std::fill(w_hi, w_hi + n_, kInf);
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

  for (int k = 0; k + 1 < N_; ++k) {
    for (int i = 0; i < kNx; ++i) g_lo[10 * k + i] = g_hi[10 * k + i] = 0.0;
    for (int i = 6; i < 10; ++i) {
      g_lo[10 * k + i] = -kInf;
      g_hi[10 * k + i] = 0.0;
    }
  }
  for (int k = 1; k < N_; ++k) {
    const int r = reach_row_ + kReachRows * (k - 1);
    for (int leg = 0; leg < 2; ++leg) {
      g_lo[r + leg] = data_.leg_length_min * data_.leg_length_min;
      g_hi[r + leg] = data_.leg_length_max * data_.leg_length_max;
      g_lo[r + 2 + leg] = -kInf;
      g_hi[r + 2 + leg] = 0.0;
    }
  }
  const int e = event_row_;
  for (int i = 0; i < 5; ++i) g_lo[e + i] = g_hi[e + i] = 0.0;
  g_lo[e + 5] = -kInf;
  g_hi[e + 5] = -data_.descend_speed_min;
  g_lo[e + 6] = -kInf;
  g_hi[e + 6] = -p.approach_speed_min;
  g_lo[e + 7] = 0.0;
  g_hi[e + 7] = kInf;
  g_lo[e + 8] = p.flight_min;
  g_hi[e + 8] = p.flight_max;
  const double r = data_.ball.radius, margin = p.clearance_margin;
  for (int i = kClearanceRow; i < kEventRows; ++i) {
    switch (clearance_) {
      case Clearance::kNone:
        g_lo[e + i] = -kClearanceLoose;
        g_hi[e + i] = kInf;
        break;
      case Clearance::kAhead:
        g_lo[e + i] = data_.trunk_rear + r + margin;
        g_hi[e + i] = kInf;
        break;
      case Clearance::kBehind:
        g_lo[e + i] = -kInf;
        g_hi[e + i] = -(data_.trunk_front + r + margin);
        break;
    }
  }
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
  const double mu = data_.friction;
  double local[kEventVars > kDynVars ? kEventVars : kDynVars], out[kEventRows];
  for (int k = 0; k + 1 < N_; ++k) {
    GatherDynamics(w, k, local);
    DynamicsBlock(local, out);
    for (int i = 0; i < kNx; ++i) g[10 * k + i] = w[X(k + 1) + i] - out[i];
    for (int leg = 0; leg < 2; ++leg) {
      const double fx = w[U(k) + 2 * leg], fz = w[U(k) + 2 * leg + 1];
      g[10 * k + 6 + 2 * leg] = fx - mu * fz;
      g[10 * k + 7 + 2 * leg] = -fx - mu * fz;
    }
  }
  for (int k = 1; k < N_; ++k) ReachBlock(w + X(k), g + reach_row_ + kReachRows * (k - 1));
  GatherEvent(w, local);
  EventBlock(local, g + event_row_);
}

void JumpProblem::JacobianValues(const double* w, double* values) const {
  const double mu = data_.friction;
  const auto dyn = [this](const auto* a, auto* b) { DynamicsBlock(a, b); };
  const auto event = [this](const auto* a, auto* b) { EventBlock(a, b); };
  const auto reach = [this](const auto* a, auto* b) { ReachBlock(a, b); };
  double local[kEventVars], jac[kEventRows * kEventVars];
  int v = 0;
  for (int k = 0; k + 1 < N_; ++k) {
    GatherDynamics(w, k, local);
    BlockJacobian<kDynVars, kNx>(dyn, local, jac);
    for (int i = 0; i < kNx; ++i) {
      for (int j = 0; j < kDynVars; ++j) values[v++] = -jac[i * kDynVars + j];
      values[v++] = 1.0;
    }
    for (int leg = 0; leg < 2; ++leg) {
      values[v++] = 1.0;
      values[v++] = -mu;
      values[v++] = -1.0;
      values[v++] = -mu;
    }
  }
  for (int k = 1; k < N_; ++k) {
    BlockJacobian<kReachVars, kReachRows>(reach, w + X(k), jac);
    for (int i = 0; i < kReachRows * kReachVars; ++i) values[v++] = jac[i];
  }
  GatherEvent(w, local);
  BlockJacobian<kEventVars, kEventRows>(event, local, jac);
  for (int i = 0; i < kEventRows * kEventVars; ++i) values[v++] = jac[i];
}

void JumpProblem::HessianValues(const double* w, double sigma, const double* lambda,
                                double* values) const {
  const auto event = [this](const auto* a, auto* b) { EventBlock(a, b); };
  std::fill(values, values + hessian_nnz(), 0.0);
  double local[kEventVars], hess[kEventVars * kEventVars], lam[kEventRows];
  int s = 0;
  for (int k = 0; k + 1 < N_; ++k) {
    GatherDynamics(w, k, local);
    for (int i = 0; i < kNx; ++i) lam[i] = -lambda[10 * k + i];  // rows are X_{k+1} − f
    DynamicsHessian(local, lam, hess);
    for (int i = 0; i < kDynVars; ++i)
      for (int j = 0; j <= i; ++j) values[hess_dyn_[s++]] += hess[i * kDynVars + j];
  }
  GatherEvent(w, local);
  BlockHessian<kEventVars, kEventRows>(event, local, lambda + event_row_, hess);
  s = 0;
  for (int i = 0; i < kEventVars; ++i)
    for (int j = 0; j <= i; ++j) values[hess_event_[s++]] += hess[i * kEventVars + j];
  s = 0;
  for (int k = 1; k < N_; ++k) {
    ReachHessian(w + X(k), lambda + reach_row_ + kReachRows * (k - 1), hess);
    for (int i = 0; i < kReachVars; ++i)
      for (int j = 0; j <= i; ++j) values[hess_reach_[s++]] += hess[i * kReachVars + j];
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
