#include "bbq/plan/event_constraint.h"

#include <algorithm>
#include <cmath>

#include "bbq/model/ball.h"
#include "bbq/plan/block_derivatives.h"

namespace bbq {
namespace {

constexpr int kNx = VariableLayout::kNx, kNg = VariableLayout::kNg;
constexpr double kDiscMin = 1e-6;  // (m/s)², floor of the clearance row's discriminant

void Gather(const VariableLayout& l, const double* w, double* local) {
  std::copy(w + l.X(l.knots - 1), w + l.X(l.knots - 1) + kNx, local);
  std::copy(w + l.G(0), w + l.G(0) + kNg, local + kNx);
}

}  // namespace

void EventConstraint::Variables(const VariableLayout& l, int* vars) {
  for (int j = 0; j < kNx; ++j) vars[j] = l.X(l.knots - 1) + j;
  for (int j = 0; j < kNg; ++j) vars[kNx + j] = l.G(j);
}

template <class T>
void EventConstraint::Rows(const ConstraintInputs& in, const T* local, T* out) {
  using L = VariableLayout;
  const BallModel& b = in.data.ball;
  const JumpRequest& request = in.request;
  const double g = b.gravity;
  const T* q = local;  // take-off state
  const T& t_t = local[kNx + L::kTt];
  const T& t_h = local[kNx + L::kTh];
  const T& l_h = local[kNx + L::kLh];
  const T& theta_h = local[kNx + L::kThetaH];
  const T& tau_e = local[kNx + L::kTauE];
  const T dur = t_h - t_t;

  T q_hit[6];
  PlanarFlight(q, dur, g, q_hit);
  q_hit[2] = theta_h;  // tied to the flight by kHitPitch

  const double p0[2] = {request.ball_x, request.ball_z};
  const double v0[2] = {request.ball_vx, request.ball_vz};
  T p_ball[2], v_ball[2];
  BallisticState(p0, v0, g, t_h, p_ball, v_ball);

  T off_x, off_z;
  BallCentreOffset(b, theta_h, l_h, &off_x, &off_z);
  out[kBallX] = p_ball[0] - q_hit[0] - off_x;
  out[kBallZ] = p_ball[1] - q_hit[1] - off_z;
  out[kHitPitch] = theta_h - q[2] - q[5] * dur;

  T v_out[2], approach;
  CollideBall(b, q_hit, l_h, v_ball, v_out, &approach);
  const double z_land = request.target_z + b.radius;
  out[kLandZ] = p_ball[1] + v_out[1] * tau_e - 0.5 * g * tau_e * tau_e - z_land;
  out[kLandX] = p_ball[0] + v_out[0] * tau_e - request.target_x;
  out[kDescend] = v_out[1] - g * tau_e;
  out[kApproach] = approach;
  out[kHitAboveTakeoff] = q[4] * dur - 0.5 * g * dur * dur;
  out[kFlightTime] = dur;

  // Clearance rows (header): the rest CoM x against the ball's descent through z_c.
  using std::sqrt;
  const PlannerParams& pp = in.data.params;
  const T vx_abs = Value(q[3]) < 0.0 ? -q[3] : q[3];
  const T x_rest = q[0] + q[3] * (q[4] * (2.0 / g) + pp.landing_slide_time) +
                   pp.landing_slide_gain * q[3] * vx_abs;
  const double z_c = in.data.rest_top + b.radius;
  T disc = v_out[1] * v_out[1] + 2.0 * g * (p_ball[1] - z_c);
  if (Value(disc) < kDiscMin) disc = T(kDiscMin);  // never reaches z_c: held at the apex
  const T tau_c = (v_out[1] + sqrt(disc)) * (1.0 / g);
  out[kClearDescent] = x_rest - (p_ball[0] + v_out[0] * tau_c);
  out[kClearTarget] = x_rest - request.target_x;
}

void EventConstraint::Values(const ConstraintInputs& in, const double* w, double* g) {
  double local[kVars];
  Gather(in.layout, w, local);
  Rows(in, local, g);
}

void EventConstraint::JacobianValues(const ConstraintInputs& in, const double* w, double* values) {
  const auto rows = [&in](const auto* a, auto* b) { Rows(in, a, b); };
  double local[kVars];
  Gather(in.layout, w, local);
  BlockJacobian<kVars, kRows>(rows, local, values);
}

void EventConstraint::Hessian(const ConstraintInputs& in, const double* w, const double* lambda,
                              double* hess) {
  const auto rows = [&in](const auto* a, auto* b) { Rows(in, a, b); };
  double local[kVars];
  Gather(in.layout, w, local);
  BlockHessian<kVars, kRows>(rows, local, lambda, hess);
}

void EventConstraint::Bounds(const ConstraintInputs& in, double* lo, double* hi) {
  const PlannerParams& p = in.data.params;
  for (int i = kBallX; i <= kLandX; ++i) lo[i] = hi[i] = 0.0;
  lo[kDescend] = -kUnbounded;
  hi[kDescend] = -in.data.descend_speed_min;
  lo[kApproach] = -kUnbounded;
  hi[kApproach] = -p.approach_speed_min;
  lo[kHitAboveTakeoff] = 0.0;
  hi[kHitAboveTakeoff] = kUnbounded;
  lo[kFlightTime] = p.flight_min;
  hi[kFlightTime] = p.flight_max;
  const double r = in.data.ball.radius, margin = p.clearance_margin;
  for (int i = kClearDescent; i <= kClearTarget; ++i) {
    switch (in.clearance) {
      case Clearance::kNone:
        lo[i] = -kClearanceLoose;
        hi[i] = kUnbounded;
        break;
      case Clearance::kAhead:
        lo[i] = in.data.trunk_rear + r + margin;
        hi[i] = kUnbounded;
        break;
      case Clearance::kBehind:
        lo[i] = -kUnbounded;
        hi[i] = -(in.data.trunk_front + r + margin);
        break;
    }
  }
}

}  // namespace bbq
