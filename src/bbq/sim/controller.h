// What the simulation harness runs: any controller with
//   JointCommand Compute(const RobotState&)   and   std::string_view Phase() const
// (the phase name goes into the log). Controllers are plain objects of control/ and know
// nothing of MuJoCo; the harness takes them through this small interface, so the jump, flight,
// land controllers and the phase machine plug in without any change in sim/.
#pragma once

#include <any>
#include <concepts>
#include <optional>
#include <string_view>
#include <utility>

#include "bbq/control/robot_state.h"
#include "bbq/estimate/ball_estimator.h"

namespace bbq {

// What the log shows of a controller's ball estimate (the log's est_ columns, system/episode.h).
struct LoggedBallEstimate {
  BallEstimate ball;     // the free flight's state predicted to the time asked, with P
  bool trusted = false;  // the controller plans on it (from the tick it first trusted the ball)
};

class Controller {
 public:
  virtual ~Controller() = default;
  virtual JointCommand Compute(const RobotState& state) = 0;
  virtual std::string_view Phase() const = 0;
  // Saved starts (sim.start: saved, system/episode.h): the controller's state before the ball's
  // release, as a value a fresh controller built from the same config takes back (empty: this
  // controller cannot save it, and episodes always start with the stand-up). Called only
  // before the release.
  virtual std::any SavePreRelease() const { return {}; }
  virtual void RestorePreRelease(const std::any& /*state*/) {}
  // The controller's estimate of the ball at time t (s, the simulation clock), for the log:
  // empty without one (a controller told the ball, or no free-flight estimate yet or any
  // more). Called only when a log is written, after Compute, at each tick's end (t does not
  // go back between detections: the controller may follow its estimate from the last call).
  virtual std::optional<LoggedBallEstimate> BallEstimateAt(double /*t*/) { return {}; }
};

// Any type with the two members above.
template <class C>
concept ControllerLike = requires(C& c, const C& cc, const RobotState& s) {
  { c.Compute(s) } -> std::convertible_to<JointCommand>;
  { cc.Phase() } -> std::convertible_to<std::string_view>;
};

// Adapts a ControllerLike object (held by reference; it must outlive the adapter).
template <ControllerLike C>
class ControllerRef final : public Controller {
 public:
  explicit ControllerRef(C& c) : c_(c) {}
  JointCommand Compute(const RobotState& state) override { return c_.Compute(state); }
  std::string_view Phase() const override { return c_.Phase(); }

 private:
  C& c_;
};

// Adapts a callable JointCommand(const RobotState&) with a fixed phase name.
template <class F>
requires std::invocable<F&, const RobotState&>
class FunctionController final : public Controller {
 public:
  FunctionController(F f, std::string_view phase) : f_(std::move(f)), phase_(phase) {}
  JointCommand Compute(const RobotState& state) override { return f_(state); }
  std::string_view Phase() const override { return phase_; }

 private:
  F f_;
  std::string_view phase_;
};

}  // namespace bbq
