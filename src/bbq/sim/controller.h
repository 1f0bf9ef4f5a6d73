// What the simulation harness runs: any controller with
//   JointCommand Compute(const RobotState&)   and   std::string_view Phase() const
// (the phase name goes into the log). Controllers are plain objects of control/ and know
// nothing of MuJoCo; the harness takes them through this small interface, so the jump, flight,
// land controllers and the phase machine plug in without any change in sim/.
#pragma once

#include <any>
#include <concepts>
#include <string_view>
#include <utility>

#include "bbq/control/robot_state.h"

namespace bbq {

class Controller {
 public:
  virtual ~Controller() = default;
  virtual JointCommand Compute(const RobotState& state) = 0;
  virtual std::string_view Phase() const = 0;
  // Saved starts (sim.start: saved, sim/episode.h): the controller's state before the ball's
  // release, as a value a fresh controller built from the same config takes back (empty: this
  // controller cannot save it, and episodes always start with the stand-up). Called only
  // before the release.
  virtual std::any SavePreRelease() const { return {}; }
  virtual void RestorePreRelease(const std::any& /*state*/) {}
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
