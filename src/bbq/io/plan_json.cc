#include "bbq/io/plan_json.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace bbq {
namespace {

template <class V>
nlohmann::ordered_json Array(const V& v) {
  nlohmann::ordered_json a = nlohmann::ordered_json::array();
  for (int i = 0; i < v.size(); ++i)
    a.push_back(std::isfinite(v[i]) ? nlohmann::ordered_json(v[i]) : nullptr);
  return a;
}

}  // namespace

nlohmann::ordered_json PlanToJson(const Plan& p, bool with_trajectory) {
  nlohmann::ordered_json j;
  j["status"] = ToString(p.status);
  if (!p.message.empty()) j["message"] = p.message;
  j["solver"] = p.solver;
  j["solve_ms"] = p.solve_ms;
  j["cpu_ms"] = p.cpu_ms;
  j["iterations"] = p.iterations;
  j["attempts"] = p.attempts;
  j["work"] = {{"solves", p.work.solves},
               {"ipopt_solves", p.work.ipopt_solves},
               {"fast_iterations", p.work.fast_iterations},
               {"ipopt_iterations", p.work.ipopt_iterations}};
  if (p.solution.empty()) return j;
  j["cost"] = p.cost;
  j["t_jump"] = p.t_jump;
  j["t_takeoff"] = p.t_takeoff;
  j["t_hit"] = p.t_hit;
  j["l_hit"] = p.l_hit;
  j["pitch_hit"] = p.pitch_hit;
  j["takeoff_state"] = Array(p.takeoff_state);
  j["hit_state"] = Array(p.hit_state);
  j["ball_hit_position"] = Array(p.ball_hit_position);
  j["ball_velocity_after_hit"] = Array(p.ball_velocity_after_hit);
  j["predicted_landing"] = Array(p.predicted_landing);
  j["landing_gradient"] = Array(p.landing_gradient);
  j["landing_gradient_failure"] = p.landing_gradient_failure;
  j["lateral_landing_gain"] = p.lateral_landing_gain;
  j["ball_hit_y"] = p.ball_hit_y;
  j["level_landing_y"] = p.level_landing_y;
  j["lateral_shift"] = p.lateral_shift;
  j["hit_roll"] = p.hit_roll;
  if (p.lateral_moves) {  // the trunk's sideways motion (model/lateral_motion.h)
    const LateralMotion& m = p.lateral;
    j["lateral_motion"] = {
        {"start_y", m.y0},          {"start_vy", m.vy0},        {"stance", m.T},
        {"force_ratio", m.kappa},   {"takeoff_y", m.takeoff_y}, {"takeoff_vy", m.takeoff_vy},
        {"wanted_hit_y", m.wanted}, {"aim_hit_y", m.aim},       {"hit_y", m.hit_y},
        {"limited", m.limited}};
  }
  if (p.clearance_applies)  // the ball comes down below the robot's top: where, and the side kept
    j["clearance"] = {{"side", ToString(p.clearance)},
                      {"rest_x", p.rest_x},
                      {"descent_x", p.descent_x},
                      {"kept_m", p.clearance_kept},
                      {"refused", p.clearance_refused}};
  j["check"] = {
      {"max_violation", p.max_violation},
      {"landing_error_m", std::isfinite(p.landing_error) ? nlohmann::ordered_json(p.landing_error)
                                                         : nlohmann::ordered_json(nullptr)},
      {"early_contact", p.early_contact}};
  if (!p.drag_residuals.empty()) {  // air only: a vacuum plan's JSON is unchanged
    j["drag"] = {{"iterations", p.drag_iterations},
                 {"residuals_m", Array(Eigen::Map<const Eigen::VectorXd>(p.drag_residuals.data(),
                                                                         p.drag_residuals.size()))},
                 {"landing_error_m", std::isfinite(p.drag_landing_error)
                                         ? nlohmann::ordered_json(p.drag_landing_error)
                                         : nlohmann::ordered_json(nullptr)},
                 {"target_shift_m", p.drag_target_shift}};
  }
  j["model"] = {{"restitution", p.restitution},
                {"tangential_keep", p.tangential_keep},
                {"ball_radius", p.ball_radius},
                {"contact_height", p.contact_height},
                {"gravity", p.gravity},
                {"friction_coefficient", p.friction},
                {"mass", p.mass},
                {"pitch_inertia", p.inertia},
                {"foot_front", Array(p.foot_front)},
                {"foot_rear", Array(p.foot_rear)}};
  if (with_trajectory) {
    nlohmann::ordered_json states = nlohmann::ordered_json::array(),
                           inputs = nlohmann::ordered_json::array();
    for (const auto& s : p.states) states.push_back(Array(s));
    for (const auto& u : p.inputs) inputs.push_back(Array(u));
    j["trajectory"] = {{"t", p.t}, {"states", states}, {"inputs", inputs}};
  }
  return j;
}

std::string PlanSummary(const Plan& p, const JumpRequest& r) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "ball released at (%.3f, %.3f) m with (%.3f, %.3f) m/s; target x = %.3f m, z = %.3f m\n",
      r.ball_x, r.ball_z, r.ball_vx, r.ball_vz, r.target_x, r.target_z);
  o << buf;
  if (r.ball_y != 0.0 || r.ball_vy != 0.0 || r.target_y != 0.0) {
    std::snprintf(buf, sizeof buf, "lateral: ball y = %.3f m with %.3f m/s; target y = %.3f m\n",
                  r.ball_y, r.ball_vy, r.target_y);
    o << buf;
  }
  std::snprintf(buf, sizeof buf, "status: %s  (%s, %.1f ms, %d iterations, %d attempt%s)\n",
                ToString(p.status), p.solver.c_str(), p.solve_ms, p.iterations, p.attempts,
                p.attempts == 1 ? "" : "s");
  o << buf;
  if (!p.message.empty()) o << "  " << p.message << "\n";
  if (p.solution.empty()) return o.str();
  std::snprintf(buf, sizeof buf, "jump %.3f s -> take-off %.3f s -> hit %.3f s\n", p.t_jump,
                p.t_takeoff, p.t_hit);
  o << buf;
  const auto& x = p.takeoff_state;
  std::snprintf(
      buf, sizeof buf,
      "take-off: x %.3f z %.3f m, pitch %.3f rad, vx %.3f vz %.3f m/s, pitch rate %.3f rad/s\n",
      x[0], x[1], x[2], x[3], x[4], x[5]);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "hit: contact %.3f m along the trunk, pitch %.3f rad, ball at (%.3f, %.3f) m, "
                "leaves at (%.3f, %.3f) m/s\n",
                p.l_hit, p.pitch_hit, p.ball_hit_position[0], p.ball_hit_position[1],
                p.ball_velocity_after_hit[0], p.ball_velocity_after_hit[1]);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "predicted landing x = %.4f m (error %.2e m), max violation %.1e\n",
                p.predicted_landing[0], p.landing_error, p.max_violation);
  o << buf;
  if (p.lateral_shift != 0.0 || p.ball_hit_y != 0.0) {
    std::snprintf(buf, sizeof buf,
                  "lateral: ball at y = %.3f m at the hit, a level hit lands it at y = %.3f m; "
                  "shift %.3f m by a hit roll of %.4f rad (%.2f m/rad)\n",
                  p.ball_hit_y, p.level_landing_y, p.lateral_shift, p.hit_roll,
                  p.lateral_landing_gain);
    o << buf;
  }
  if (p.lateral_moves && (p.lateral.hit_y != p.lateral.y0 || p.ball_hit_y != 0.0)) {
    const LateralMotion& m = p.lateral;
    std::snprintf(buf, sizeof buf,
                  "lateral motion: CoM y %.3f -> %.3f m at take-off (%.3f m/s) -> %.3f m at the "
                  "hit (wanted %.3f m%s)\n",
                  m.y0, m.takeoff_y, m.takeoff_vy, m.hit_y, m.wanted, m.limited ? ", limited" : "");
    o << buf;
  }
  if (p.clearance_applies) {
    const char* side = p.clearance_refused          ? "no side keeps clear"
                       : p.clearance != Clearance::kNone ? ToString(p.clearance)
                       : p.clearance_kept >= -1e-6 ? "clear without a side"
                                                    : "crosses the trunk: planner.keep_clear off";
    std::snprintf(buf, sizeof buf,
                  "clearance: the ball descends through the robot's top at x = %.3f m, the robot "
                  "rests at x = %.3f m (%s; %.3f m kept beyond r + margin)\n",
                  p.descent_x, p.rest_x, side, p.clearance_kept);
    o << buf;
  }
  if (!p.drag_residuals.empty()) {
    std::snprintf(buf, sizeof buf,
                  "drag: landing error %.2e m after %d re-plan%s, target shifted %.4f m\n",
                  p.drag_landing_error, p.drag_iterations, p.drag_iterations == 1 ? "" : "s",
                  p.drag_target_shift);
    o << buf;
  }
  return o.str();
}

}  // namespace bbq
