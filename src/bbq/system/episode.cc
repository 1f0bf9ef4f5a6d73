#include "bbq/system/episode.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>

#include "bbq/model/cpu_clock.h"
#include "bbq/system/ball_judge.h"
#include "bbq/system/config.h"
#include "bbq/system/failure_cause.h"

namespace bbq {

Eigen::Vector3d RollPitchYaw(const Eigen::Quaterniond& q_WB) {
  const Eigen::Matrix3d R = q_WB.toRotationMatrix();
  return Eigen::Vector3d(std::atan2(R(2, 1), R(2, 2)), std::asin(-std::clamp(R(2, 0), -1.0, 1.0)),
                         std::atan2(R(1, 0), R(0, 0)));
}

namespace {

constexpr double kFloorMargin = 0.005;  // m, ball centre within this of r: on the floor

std::string JointName(int k) {
  return std::string(kLegNames[k / 3]) + "_" + kJointNames[k % 3];
}

void WriteHeader(std::ostream& os, bool ball_sensor) {
  os << "t,phase,base_x,base_y,base_z,base_roll,base_pitch,base_yaw,base_vx,base_vy,base_vz,"
        "base_wx,base_wy,base_wz,com_x,com_y,com_z,vcom_x,vcom_y,vcom_z,L_x,L_y,L_z,Ic_yy,ball_x,"
        "ball_y,ball_z,ball_vx,ball_vy,ball_vz";
  for (const char* pre : {"q_", "dq_", "tau_", "tau_cmd_"})
    for (int k = 0; k < kNumJoints; ++k) os << "," << pre << JointName(k);
  for (int i = 0; i < kNumLegs; ++i)
    for (const char* ax : {"x", "y", "z"}) os << ",grf_" << kLegNames[i] << "_" << ax;
  for (int i = 0; i < kNumLegs; ++i) os << ",contact_" << kLegNames[i];
  os << ",ball_trunk_contact,ball_robot_contact";
  if (ball_sensor)
    os << ",meas_count,meas_t_capture,meas_x,meas_y,meas_z,est_valid,est_trusted,est_x,est_y,"
          "est_z,est_vx,est_vy,est_vz,est_sx,est_sy,est_sz,est_svx,est_svy,est_svz";
  os << "\n";
}

// Fast CSV row building (std::to_chars, 7 significant digits): ostream formatting of ~110
// numbers per tick would cost more than the physics.
class Row {
 public:
  void Num(double x) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof(buf), x, std::chars_format::general, 7);
    s_.push_back(',');
    s_.append(buf, res.ptr);
  }
  void First(double t) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof(buf), t, std::chars_format::fixed, 4);
    s_.append(buf, res.ptr);
  }
  void Text(std::string_view v) {
    s_.push_back(',');
    s_.append(v);
  }
  void End() { s_.push_back('\n'); }
  std::string& str() { return s_; }

 private:
  std::string s_;
};

}  // namespace

SavedStarts& SavedStarts::Process() {
  static SavedStarts cache;
  return cache;
}

std::shared_ptr<const SavedStart> SavedStarts::Find(const std::string& key) {
  std::lock_guard<std::mutex> lock(mutex_);
  const auto it = starts_.find(key);
  if (it == starts_.end()) {
    ++misses_;
    return nullptr;
  }
  ++hits_;
  return it->second;
}

void SavedStarts::Insert(const std::string& key, std::shared_ptr<const SavedStart> start) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (starts_.size() < kCapacity) starts_.emplace(key, std::move(start));
}

long SavedStarts::hits() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return hits_;
}

long SavedStarts::misses() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return misses_;
}

size_t SavedStarts::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return starts_.size();
}

void SavedStarts::Clear() {
  std::lock_guard<std::mutex> lock(mutex_);
  starts_.clear();
  hits_ = misses_ = 0;
}

BallRelease CaseRelease(const EpisodeSpec& spec, double time) {
  BallRelease release;
  release.time = time;
  release.p_W = Eigen::Vector3d(spec.ball_xz.x(), spec.ball_y, spec.ball_xz.y());
  release.v_W = Eigen::Vector3d(spec.ball_v_xz.x(), spec.ball_vy, spec.ball_v_xz.y());
  return release;
}

BallRelease CaseRelease(const Config& config, const EpisodeSpec& spec) {
  return CaseRelease(spec, config.sim.release_time);
}

std::string SavedStartKey(const Simulation& sim) {
  return sim.setup().config_text + "\nmodel " + std::to_string(sim.ModelDigest());
}

void CheckSimulationOf(const Config& config, const Simulation& sim) {
  if (sim.setup().config_text != DumpConfig(config))
    throw std::logic_error(
        "the simulation was not built from the episode's configuration (SimSetupOf(config))");
}

nlohmann::json RunEpisode(const Config& c, Simulation& sim, Controller& controller,
                          const EpisodeSpec& spec, std::ostream* log, const EpisodeHooks& hooks,
                          SavedStarts* starts, EpisodeOutcome* outcome_out) {
  CheckSimulationOf(c, sim);
  const SimParams& sp = c.sim;
  // The ball's true radius (a randomised truth's, else the config's) for the landing height.
  const double r = sim.truth() ? sim.truth()->ball_radius_m : c.ball.radius;
  BallRelease release = CaseRelease(c, spec);
  sim.Reset(release);
  const ReleaseMotion& motion = sim.release_motion();
  release.time = motion.told.time;  // the summary's time origin (the header comment)
  const bool ball_sensor = c.ball.sensor != "perfect";
  Row row;
  if (log) WriteHeader(*log, ball_sensor);

  BallJudge judge(spec.target_xz.y() + r);
  std::string hit_geom;
  bool ball_on_floor = false;  // the ball has come down to the floor (nothing more to judge)
  Vector12d peak = Vector12d::Zero();
  Vector12d q_min = Vector12d::Constant(1e9), q_max = Vector12d::Constant(-1e9);
  double next_frame = 0.0, next_progress = 0.25, t_settled = -1.0;
  const auto wall0 = std::chrono::steady_clock::now();
  const double cpu0 = ThreadCpuSeconds();
  auto wall_s = [&] {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  };
  if (hooks.on_frame && hooks.frame_period > 0) {
    hooks.on_frame(sim);
    next_frame = hooks.frame_period;
  }

  // Bounded by a tick count, not only by the simulated clock (a reset of the state would set
  // the clock back): at most duration / control_dt ticks.
  const long max_ticks = static_cast<long>(std::ceil(sp.duration / sp.control_dt - 1e-9));
  // Saved starts (SavedStarts): restore one, or save this run's.
  const bool can_save = !ball_sensor && motion.kind == ReleaseMotion::Kind::kReleaser;
  SavedStarts* cache =
      sp.start == "saved" && can_save ? (starts ? starts : &SavedStarts::Process()) : nullptr;
  const std::string key = cache ? SavedStartKey(sim) : std::string();
  long tick0 = 0;
  bool save_start = cache != nullptr;
  if (cache) {
    if (const std::shared_ptr<const SavedStart> st = cache->Find(key)) {
      sim.Restore(*st->sim, release);
      controller.RestorePreRelease(st->controller);
      tick0 = st->tick;
      peak = st->peak_tau;
      q_min = st->q_min;
      q_max = st->q_max;
      const double t_restored = sim.time();
      while (next_progress <= t_restored + 1e-9) next_progress += 0.25;
      if (hooks.on_frame && hooks.frame_period > 0)
        while (next_frame <= t_restored + 1e-9) next_frame += hooks.frame_period;
      save_start = false;
    }
  }
  std::string fault;
  for (long tick = tick0; tick < max_ticks && sim.time() < sp.duration - 1e-9; ++tick) {
    if (save_start && sim.time() + sp.control_dt > sp.release_time - 1e-9) {
      save_start = false;
      std::any cs = controller.SavePreRelease();
      if (cs.has_value() && !sim.BallReleased())
        cache->Insert(key, std::make_shared<const SavedStart>(
                               SavedStart{sim.Save(), std::move(cs), tick, peak, q_min, q_max}));
    }
    const TickInfo info = sim.Tick(controller);
    if (!info.fault.empty()) {
      fault = info.fault;
      break;
    }
    const double t = sim.time();
    const RobotState s = sim.TrueState(/*centroidal=*/log != nullptr);  // only the log uses it
    const BallState b = sim.Ball();
    for (int k = 0; k < kNumJoints; ++k) {
      peak[k] = std::max(peak[k], std::abs(info.tau_applied[k]));
      q_min[k] = std::min(q_min[k], s.q[k]);
      q_max[k] = std::max(q_max[k], s.q[k]);
    }
    const bool had_hit = judge.hit();
    judge.Update(t, b.p_W, sim.BallReleased(), info.ball_robot_contact);
    if (!had_hit && judge.hit() && info.ball_contact_geom) hit_geom = info.ball_contact_geom;
    if (sim.BallReleased() && b.p_W.z() <= r + kFloorMargin) ball_on_floor = true;

    if (log) {
      const Eigen::Vector3d rpy = RollPitchYaw(s.q_WB);
      const Eigen::Vector3d& com = s.com_W;
      row.First(t);
      row.Text(controller.Phase());
      for (double x : {s.p_WB.x(), s.p_WB.y(), s.p_WB.z(), rpy.x(),      rpy.y(),      rpy.z(),
                       s.v_WB.x(), s.v_WB.y(), s.v_WB.z(), s.w_B.x(),    s.w_B.y(),    s.w_B.z(),
                       com.x(),    com.y(),    com.z(),    s.vcom_W.x(), s.vcom_W.y(), s.vcom_W.z(),
                       s.L_W.x(),  s.L_W.y(),  s.L_W.z(),  s.Ic_W(1, 1), b.p_W.x(),    b.p_W.y(),
                       b.p_W.z(),  b.v_W.x(),  b.v_W.y(),  b.v_W.z()})
        row.Num(x);
      for (int k = 0; k < kNumJoints; ++k) row.Num(s.q[k]);
      for (int k = 0; k < kNumJoints; ++k) row.Num(s.dq[k]);
      for (int k = 0; k < kNumJoints; ++k) row.Num(info.tau_applied[k]);
      for (int k = 0; k < kNumJoints; ++k) row.Num(info.command.tau[k]);
      for (int i = 0; i < kNumLegs; ++i)
        for (int a = 0; a < 3; ++a) row.Num(info.command.grf_W[i][a]);
      for (int i = 0; i < kNumLegs; ++i) row.Text(s.contact[i] ? "1" : "0");
      row.Text(info.ball_trunk_contact ? "1" : "0");
      row.Text(info.ball_robot_contact ? "1" : "0");
      if (ball_sensor) {
        row.Num(info.num_ball);
        if (info.num_ball > 0) {
          const BallMeasurement& m = info.ball[info.num_ball - 1];
          row.Num(m.t_capture);
          for (int a = 0; a < 3; ++a) row.Num(m.p_W[a]);
        } else {
          for (int a = 0; a < 4; ++a) row.Text("");
        }
        if (const std::optional<LoggedBallEstimate> e = controller.BallEstimateAt(t)) {
          row.Text("1");
          row.Text(e->trusted ? "1" : "0");
          for (int a = 0; a < 3; ++a) row.Num(e->ball.p[a]);
          for (int a = 0; a < 3; ++a) row.Num(e->ball.v[a]);
          for (int a = 0; a < 6; ++a) row.Num(std::sqrt(e->ball.P(a, a)));
        } else {
          row.Text("0");
          for (int a = 0; a < 13; ++a) row.Text("");
        }
      }
      row.End();
      if (row.str().size() > (1 << 20)) {
        log->write(row.str().data(), static_cast<std::streamsize>(row.str().size()));
        row.str().clear();
      }
    }
    if (hooks.on_frame && hooks.frame_period > 0 && t >= next_frame - 1e-9) {
      hooks.on_frame(sim);
      next_frame += hooks.frame_period;
    }
    if (hooks.on_progress && t >= next_progress - 1e-9) {
      hooks.on_progress(t, sp.duration, t / std::max(wall_s(), 1e-9));
      next_progress += 0.25;
    }
    // Done: the ball has landed (after the hit; without a hit, once it is down on the floor,
    // as a hit can still come while it falls past a raised target) and the robot has been
    // still for 0.2 s.
    const bool still = s.v_WB.norm() < sp.settle_speed && s.w_B.norm() < 10 * sp.settle_speed;
    const bool judged = judge.landing() && (judge.hit() || ball_on_floor);
    if (judged && still) {
      if (t_settled < 0) t_settled = t;
      if (t - t_settled >= 0.2) break;
    } else {
      t_settled = -1.0;
    }
  }
  if (log) log->write(row.str().data(), static_cast<std::streamsize>(row.str().size()));
  const double wall = wall_s();
  const double cpu = ThreadCpuSeconds() - cpu0;

  const RobotState s_end = sim.TrueState();
  const Eigen::Vector3d rpy_end = RollPitchYaw(s_end.q_WB);
  const bool upright = std::abs(rpy_end.x()) < sp.upright_tilt_max &&
                       std::abs(rpy_end.y()) < sp.upright_tilt_max &&
                       s_end.p_WB.z() > 2 * c.robot.foot_radius + c.robot.trunk_height / 2;

  using nlohmann::json;
  json j;
  j["release_time"] = release.time;
  j["release_state"] = {{"position", {release.p_W.x(), release.p_W.y(), release.p_W.z()}},
                        {"velocity", {release.v_W.x(), release.v_W.y(), release.v_W.z()}}};
  j["target"] = {spec.target_xz.x(), spec.target_xz.y()};
  j["target_y"] = spec.target_y;
  auto state_json = [](const BallRelease& b) {
    return json{{"t", b.time},
                {"p", {b.p_W.x(), b.p_W.y(), b.p_W.z()}},
                {"v", {b.v_W.x(), b.v_W.y(), b.v_W.z()}}};
  };
  j["ball_sensor"] = c.ball.sensor;
  j["ball_release"] = c.ball.release;
  j["release_truth"] = state_json(motion.release);
  if (motion.kind == ReleaseMotion::Kind::kToss)
    j["toss"] = {{"apex_z", motion.apex_z}, {"case_point", state_json(motion.told)}};
  auto after_release = [&](const std::optional<double>& t) {
    return t ? json(*t - release.time) : json(nullptr);
  };
  j["hit"] = judge.hit();
  j["t_hit"] = after_release(judge.t_hit());
  j["hit_geom"] = judge.hit() ? json(hit_geom) : json(nullptr);
  j["t_hit_last_contact"] = after_release(judge.t_hit_last_contact());
  j["second_contact"] = judge.second_contact();
  j["t_second_contact"] = after_release(judge.t_second_contact());
  const std::optional<Crossing> land = judge.landing();
  if (land) {
    j["landing"] = {land->p.x(), land->p.z()};
    j["landing_y"] = land->p.y();
    j["t_landing"] = land->t - release.time;
    // The horizontal distance to the target, along x and across (y).
    j["landing_error_m"] =
        std::hypot(land->p.x() - spec.target_xz.x(), land->p.y() - spec.target_y);
  } else {
    j["landing"] = nullptr;
    j["landing_y"] = nullptr;
    j["t_landing"] = nullptr;
    j["landing_error_m"] = nullptr;
  }
  // No planner/jump controller at this stage: the plan and take-off states are absent.
  j["plan"] = nullptr;
  j["planned_takeoff_state"] = nullptr;
  j["achieved_takeoff_state"] = nullptr;
  j["upright_at_end"] = upright;
  j["final_base"] = {{"position", {s_end.p_WB.x(), s_end.p_WB.y(), s_end.p_WB.z()}},
                     {"rpy", {rpy_end.x(), rpy_end.y(), rpy_end.z()}}};
  json torques = json::object();
  double worst = 0.0;
  for (int k = 0; k < kNumJoints; ++k) {
    const double lim = sim.TorqueLimit(k);
    torques[JointName(k)] = {{"peak", peak[k]}, {"limit", lim}, {"ratio", peak[k] / lim}};
    worst = std::max(worst, peak[k] / lim);
  }
  j["peak_torque"] = torques;
  // Joint range used vs the limits (MuJoCo's limits are soft: an excess over 0.01 rad counts).
  constexpr double kLimitTolerance = 0.01;  // rad
  double excess = 0.0;
  std::string excess_joint;
  json ranges = json::object();
  for (int k = 0; k < kNumJoints; ++k) {
    double lo = 0.0, hi = 0.0;
    json range = {{"min", q_min[k]}, {"max", q_max[k]}};
    if (sim.PositionLimits(k, &lo, &hi)) {
      range["lower"] = lo;
      range["upper"] = hi;
      const double e = std::max(lo - q_min[k], q_max[k] - hi);
      if (e > excess) excess = e, excess_joint = JointName(k);
    }
    ranges[JointName(k)] = range;
  }
  j["joint_range"] = ranges;
  j["joint_limit_excess_rad"] = excess;  // largest excursion beyond a limit (0: none)
  j["joints_within_limits"] = excess <= kLimitTolerance;
  if (!excess_joint.empty()) j["joint_limit_worst"] = excess_joint;
  j["peak_torque_ratio_max"] = worst;
  j["mujoco_warnings"] = sim.WarningText();
  // A fault ends the episode at once (Simulation's header comment): the episode failed.
  j["error"] = fault.empty() ? json(nullptr) : json("simulation stopped: " + fault);
  // Without a planner the episode has no plan to fail (EpisodeOutcome's defaults);
  // RunClosedLoopEpisode judges it again with its plan.
  EpisodeOutcome outcome;
  outcome.simulation_fault = !fault.empty();
  outcome.mujoco_warnings = sim.WarningCount();
  outcome.hit = judge.hit();
  outcome.second_contact = judge.second_contact();
  outcome.upright = upright;
  outcome.joints_within_limits = excess <= kLimitTolerance;
  if (land) outcome.landing_error_m = j["landing_error_m"].get<double>();
  outcome.success_radius = sp.success_radius;
  if (outcome_out) *outcome_out = outcome;
  const FailureCause cause = ClassifyEpisode(outcome);
  j["failure_cause"] = ToString(cause);
  j["success"] = cause == FailureCause::kNone;
  j["sim_time"] = sim.time();
  j["wall_time_s"] = wall;
  j["realtime_factor"] = sim.time() / std::max(wall, 1e-9);
  // CPU time of this thread: the speed on one core, independent of other load on the machine.
  j["cpu_time_s"] = cpu;
  j["realtime_factor_cpu"] = sim.time() / std::max(cpu, 1e-9);
  j["latency_ms"] = sp.latency_ms;
  j["seed"] = sp.seed;
  j["timestep"] = sp.timestep;
  j["control_dt"] = sp.control_dt;
  return j;
}

}  // namespace bbq
