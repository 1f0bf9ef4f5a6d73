// The events of the jump: take-off, the hit, the ball's landing, and the rest pose's
// clearance of the ball's descent. One block of 11 rows over [X_{N−1} (the take-off state),
// t_t, t_h, l_h, θ_h, τ_e]; the hit state is the ballistic flight of X_{N−1} for
// Δ = t_h − t_t (it is not a variable).
//   kBallX, kBallZ   ball centre at t_h = CoM + R(θ_h)[l_h, h + r]            = 0
//   kHitPitch        θ_h − (θ_t + θ̇_t Δ)                                     = 0
//   kLandZ           ball centre height after τ_e − (target_z + r)           = 0
//   kLandX           ball x after τ_e − target_x                             = 0
//   kDescend         v⁺_z − g τ_e (descending at the landing)                ≤ −v_desc
//   kApproach        (v⁻ − v_p)·n (approaching at the hit)                   ≤ −v_approach
//   kHitAboveTakeoff ż_t Δ − ½gΔ² (hit no lower than take-off)              ≥ 0
//   kFlightTime      Δ                                             ∈ [flight_min, flight_max]
//   kClearDescent, kClearTarget: the ball's descent against the robot at rest after its
//                    landing, x_r − x_c and x_r − target_x, with
//                    x_r = x_t + ẋ_t (2 ż_t / g + a) + b ẋ_t |ẋ_t|   (the rest CoM x;
//                      a, b = planner.landing_slide_time, landing_slide_gain)
//                    x_c = p_x + v⁺_x τ_c, τ_c = (v⁺_z + √(v⁺_z² + 2g (p_z − z_c))) / g: the
//                      ball's x where its centre descends through z_c = rest_top + r (the
//                      trunk top of the rest pose; the ball comes down ~0.8 s after the hit,
//                      when the landing's squat has ended). The ball's path from there to the
//                      target is monotonic in x, so both ends on one side of the trunk keep it
//                      clear. Only when the ball lands below z_c + margin (CheckClearance).
//                    Bounds by the clearance side: kAhead both ≥ rear + r + margin (the
//                    trunk's rear end past the ball), kBehind both ≤ −(front + r + margin),
//                    kNone loose (≥ −kClearanceLoose, never active).
// All rows share one evaluation (the ball's state at the hit and after it), so they are one
// piece; derivatives by forward Jets.
#pragma once

#include "bbq/plan/nlp_layout.h"

namespace bbq {

class EventConstraint {
 public:
  static constexpr const char* kName = "events";
  enum Row {
    kBallX = 0,
    kBallZ,
    kHitPitch,
    kLandZ,
    kLandX,
    kDescend,
    kApproach,
    kHitAboveTakeoff,
    kFlightTime,
    kClearDescent,
    kClearTarget,
    kRows
  };
  static constexpr double kClearanceLoose = 100.0;  // m, the clearance rows' bound with kNone
  static constexpr int kVars = VariableLayout::kNx + VariableLayout::kNg;  // X_{N−1}, globals
  static constexpr int kJacobianNnz = kRows * kVars;

  static int stages(const VariableLayout&) { return 1; }
  static void Variables(const VariableLayout& l, int* vars);

  // g: the 11 rows.
  static void Values(const ConstraintInputs& in, const double* w, double* g);
  // Dense, row by row over Variables.
  template <class Emit>
  static void JacobianStructure(const VariableLayout& l, Emit emit) {
    int vars[kVars];
    Variables(l, vars);
    for (int i = 0; i < kRows; ++i)
      for (int j = 0; j < kVars; ++j) emit(i, vars[j]);
  }
  static void JacobianValues(const ConstraintInputs& in, const double* w, double* values);
  // hess (kVars × kVars, row-major) = Σ_r lambda_r ∇² g_r over Variables.
  static void Hessian(const ConstraintInputs& in, const double* w, const double* lambda,
                      double* hess);
  static void Bounds(const ConstraintInputs& in, double* lo, double* hi);

  // The 11 rows at local = [X_{N−1}, t_t, t_h, l_h, θ_h, τ_e].
  template <class T>
  static void Rows(const ConstraintInputs& in, const T* local, T* out);
};

}  // namespace bbq
