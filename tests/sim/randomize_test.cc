// Randomised episodes in the simulation (sim/simulation.h, sim/randomize.h): each factor of a
// truth changes what it says in the MuJoCo model or the loop, the controllers keep the nominal
// model, the summary records the truth, and `bbq sim --from-result` re-runs a recorded row to
// the same summary and log.
#include "bbq/sim/randomize.h"

#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "../bbq_cli.h"
#include "bbq/sim/mujoco_handles.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/batch_results.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/episode.h"
#include "bbq/system/result_row.h"
#include "bbq/system/setups.h"
#include "episode_test_config.h"

namespace bbq {
namespace {

namespace fs = std::filesystem;

// A truth with every factor away from the nominal value.
EpisodeTruth OffNominalTruth() {
  EpisodeTruth t;
  t.mass_scale = 1.08;
  t.trunk_com_dx_m = 0.015;
  t.inertia_scale = 0.85;
  t.motor_strength_scale = 0.9;
  t.joint_damping_scale = 1.7;
  t.joint_friction_scale = 0.6;
  t.foot_friction = 0.45;
  t.latency_ms = 5.0;
  t.latency_jitter_ms = 0.0;
  t.joint_noise_scale = 2.0;
  t.imu_noise_scale = 0.5;
  t.ball_restitution = 0.76;
  t.ball_mass_kg = 0.0585;
  t.ball_radius_m = 0.0341;
  t.release_dp_m = {0.01, -0.02, 0.03};
  t.release_dv_mps = {0.1, 0.2, -0.3};
  return t;
}

double TotalRobotMass(const mjModel* m) {
  return m->body_subtreemass[mj_name2id(m, mjOBJ_BODY, "trunk")];
}

TEST(Randomize, EveryFactorChangesTheMujocoModelAndNothingElse) {
  const Config c = LoadConfigOrDefault("");
  const EpisodeTruth t = OffNominalTruth();
  Simulation nominal(SimSetupOf(c)), sim(SimSetupOf(c), t);
  const mjModel* m0 = nominal.handles().m;
  const mjModel* m = sim.handles().m;
  EXPECT_FALSE(nominal.truth().has_value());
  ASSERT_TRUE(sim.truth().has_value());
  EXPECT_EQ(sim.truth()->Named(), t.Named());
  EXPECT_EQ(sim.setup().config_text, DumpConfig(c));  // the controllers' config is nominal
  EXPECT_NEAR(TotalRobotMass(m), t.mass_scale * TotalRobotMass(m0), 1e-12);
  EXPECT_NEAR(TotalRobotMass(m0), c.robot.mass, 0.01);
  const int trunk = mj_name2id(m, mjOBJ_BODY, "trunk");
  EXPECT_NEAR(m->body_ipos[3 * trunk] - m0->body_ipos[3 * trunk], t.trunk_com_dx_m, 1e-15);
  EXPECT_EQ(m->body_ipos[3 * trunk + 2], m0->body_ipos[3 * trunk + 2]);
  for (int b = 1; b < m->nbody; ++b) {
    if (m->body_rootid[b] != trunk) continue;
    for (int k = 0; k < 3; ++k)
      EXPECT_NEAR(m->body_inertia[3 * b + k],
                  t.mass_scale * t.inertia_scale * m0->body_inertia[3 * b + k], 1e-15);
  }
  for (int k = 0; k < kNumJoints; ++k) {
    EXPECT_DOUBLE_EQ(m->actuator_gear[6 * k], t.motor_strength_scale);
    EXPECT_DOUBLE_EQ(m0->actuator_gear[6 * k], 1.0);
    const int dof = m->jnt_dofadr[m->actuator_trnid[2 * k]];
    EXPECT_DOUBLE_EQ(m->dof_damping[dof], t.joint_damping_scale * c.sim.joint_damping);
    EXPECT_EQ(m->dof_frictionloss[dof], 0.0);
  }
  for (const char* g : {"FR_foot", "FL_foot", "RR_foot", "RL_foot", "floor"}) {
    const int id = mj_name2id(m, mjOBJ_GEOM, g);
    EXPECT_EQ(m->geom_friction[3 * id], t.foot_friction) << g;
    EXPECT_EQ(m0->geom_friction[3 * id], c.world.friction) << g;
  }
  EXPECT_EQ(m->geom_friction[3 * mj_name2id(m, mjOBJ_GEOM, "trunk")], c.world.friction);
  const int ball = mj_name2id(m, mjOBJ_BODY, "ball");
  const int ball_geom = mj_name2id(m, mjOBJ_GEOM, "ball");
  EXPECT_EQ(m->body_mass[ball], t.ball_mass_kg);
  EXPECT_EQ(m->geom_size[3 * ball_geom], t.ball_radius_m);
  EXPECT_NEAR(m->body_inertia[3 * ball], 2.0 / 3.0 * t.ball_mass_kg * std::pow(t.ball_radius_m, 2),
              1e-15);
  const int pair = mj_name2id(m, mjOBJ_PAIR, "ball_trunk");
  EXPECT_DOUBLE_EQ(m->pair_solref[mjNREF * pair + 1],
                   DampingRatioForRestitution(t.ball_restitution));
  EXPECT_EQ(m->pair_solref[mjNREF * pair], c.sim.ball_trunk_solref[0]);
  EXPECT_EQ(m0->pair_solref[mjNREF * pair + 1], c.sim.ball_trunk_solref[1]);
}

// The model's inertias scale by inertia_scale, the whole robot's (what the planner knows as
// robot.inertia_*) by less: printed for the config's comment.
TEST(Randomize, WholeRobotInertiaChangesLessThanTheBodies) {
  const Config c = LoadConfigOrDefault("");
  EpisodeTruth t;
  t.inertia_scale = 1.2;
  t.foot_friction = c.world.friction;
  Simulation nominal(SimSetupOf(c)), sim(SimSetupOf(c), t);
  RobotState s0 = nominal.TrueState(), s1 = sim.TrueState();
  const double ratio = s1.Ic_W(1, 1) / s0.Ic_W(1, 1);
  std::printf("inertia_scale 1.2: whole-robot Iyy x %.4f (crouched start pose)\n", ratio);
  EXPECT_GT(ratio, 1.01);
  EXPECT_LT(ratio, 1.2);
}

// Motor strength and joint friction act in the loop: one physics step per tick, so the tick's
// one step shows the torque MuJoCo applied.
TEST(Randomize, MotorStrengthAndJointFrictionActAsScaled) {
  Config c = LoadConfigOrDefault("");
  c.sim.control_dt = c.sim.timestep;
  c.sim.motor_speed_limit = false;
  const EpisodeTruth t = OffNominalTruth();
  Simulation sim(SimSetupOf(c), t);
  auto f = [](const RobotState&) {
    JointCommand cmd;
    cmd.tau.setConstant(2.0);
    return cmd;
  };
  FunctionController<decltype(f)> ctl(f, "const");
  const TickInfo first = sim.Tick(ctl);  // the command acts t.latency_ms later
  EXPECT_EQ(first.tau_applied, Vector12d::Zero());
  TickInfo info;
  for (int k = 0; k < 20; ++k) info = sim.Tick(ctl);
  const mjData* d = sim.handles().d;
  const mjModel* m = sim.handles().m;
  for (int k = 0; k < kNumJoints; ++k) {
    const int dof = m->jnt_dofadr[m->actuator_trnid[2 * k]];
    EXPECT_NEAR(info.tau_applied[k], t.motor_strength_scale * 2.0, 1e-12);
    EXPECT_NEAR(d->qfrc_actuator[dof], t.motor_strength_scale * 2.0, 1e-12) << k;
  }
  // Friction: the harness torque for a given joint speed, before the step.
  mjData* dd = sim.handles().d;
  const int dof0 = m->jnt_dofadr[m->actuator_trnid[0]];
  dd->qvel[dof0] = 0.02;
  sim.Tick(ctl);
  EXPECT_NEAR(
      dd->qfrc_applied[dof0],
      -t.joint_friction_scale * c.sim.joint_friction * std::tanh(0.02 / c.sim.joint_friction_speed),
      1e-12);
}

// The latency queue: each command carries its tick's number; the active one shows the delay.
std::vector<int> ActiveDelays(const Config& c, const EpisodeTruth& t, int ticks) {
  Simulation sim(SimSetupOf(c), t);
  int k = 0;
  auto f = [&k](const RobotState&) {
    JointCommand cmd;
    cmd.tau.setConstant(0.001 * (++k));  // command k (1-based) of tick k - 1
    return cmd;
  };
  FunctionController<decltype(f)> ctl(f, "count");
  std::vector<int> delays;  // ticks between a command and the tick it is active at the end of
  for (int i = 0; i < ticks; ++i) {
    const TickInfo info = sim.Tick(ctl);
    const int active = static_cast<int>(std::lround(info.tau_applied[0] / 0.001));
    if (active > 0) delays.push_back(i - (active - 1));
  }
  return delays;
}

TEST(Randomize, LatencyAndPerTickJitterDelayTheCommands) {
  Config c = LoadConfigOrDefault("");
  c.sim.motor_speed_limit = false;
  c.sim.latency_ms = 0.0;  // nominal: what the truth replaces
  EpisodeTruth t;
  t.foot_friction = c.world.friction;
  t.latency_ms = 5.0;
  // Ticks of 1 ms, two 0.5 ms steps: a command of tick i (t = i ms) is active from the step at
  // i + 5 ms, so at the end of tick i + 5 (its second step, i + 5.5 ms) and not of tick i + 4.
  const std::vector<int> fixed = ActiveDelays(c, t, 100);
  ASSERT_GT(fixed.size(), 80u);
  for (int d : fixed) EXPECT_EQ(d, 5);
  t.latency_jitter_ms = 3.0;
  const std::vector<int> jittered = ActiveDelays(c, t, 300);
  ASSERT_GT(jittered.size(), 250u);
  const auto [lo, hi] = std::minmax_element(jittered.begin(), jittered.end());
  EXPECT_GE(*lo, 5);
  EXPECT_LE(*hi, 8);
  EXPECT_LT(*lo, *hi);  // the delay varies from tick to tick
  // The same seed draws the same jitter; another seed other jitter.
  EXPECT_EQ(ActiveDelays(c, t, 300), jittered);
  c.sim.seed += 1;
  EXPECT_NE(ActiveDelays(c, t, 300), jittered);
}

// Measurement noise scales and the nominal model of the measurement's centroidal fields.
TEST(Randomize, ControllersMeasureWithTheNominalModelAndScaledNoise) {
  Config c = LoadConfigOrDefault("");
  c.sim.noise_joint_pos = 0.001;
  c.sim.noise_gyro = 0.004;
  EpisodeTruth t = OffNominalTruth();
  t.latency_ms = 0.0;
  Simulation sim(SimSetupOf(c), t);
  std::vector<double> dq, dw;
  double com_shift = 0.0;
  auto f = [&](const RobotState& s) {
    const RobotState truth = sim.TrueState();  // the same instant (before the physics)
    for (int k = 0; k < kNumJoints; ++k) dq.push_back(s.q[k] - truth.q[k]);
    for (int k = 0; k < 3; ++k) dw.push_back(s.w_B[k] - truth.w_B[k]);
    // The same measured state through the nominal and the true model.
    RobotState nominal_view = truth;
    sim.FillCentroidal(&nominal_view);
    com_shift = truth.com_W.x() - nominal_view.com_W.x();
    return JointCommand{};
  };
  FunctionController<decltype(f)> ctl(f, "probe");
  for (int i = 0; i < 300; ++i) sim.Tick(ctl);
  auto rms = [](const std::vector<double>& v) {
    double s = 0;
    for (double x : v) s += x * x;
    return std::sqrt(s / v.size());
  };
  EXPECT_NEAR(rms(dq), t.joint_noise_scale * c.sim.noise_joint_pos,
              0.05 * t.joint_noise_scale * c.sim.noise_joint_pos);
  EXPECT_NEAR(rms(dw), t.imu_noise_scale * c.sim.noise_gyro,
              0.08 * t.imu_noise_scale * c.sim.noise_gyro);
  // The true CoM is ahead of the nominal one by the trunk's share of the shift (about half).
  const double trunk_share = 12.229 * t.mass_scale / (t.mass_scale * c.robot.mass);
  EXPECT_NEAR(com_shift, trunk_share * t.trunk_com_dx_m, 0.1 * trunk_share * t.trunk_com_dx_m);
  // Without a truth the two views agree exactly.
  Simulation plain(SimSetupOf(c));
  RobotState s = plain.TrueState();
  const Eigen::Vector3d com = s.com_W;
  plain.FillCentroidal(&s);
  EXPECT_EQ(s.com_W, com);
}

TEST(Randomize, ReleaseStateIsOffsetByTheTruth) {
  const Config c = LoadConfigOrDefault("");
  const EpisodeTruth t = OffNominalTruth();
  Simulation sim(SimSetupOf(c), t);
  BallRelease r;
  r.time = 0.0;  // released at once
  r.p_W = {0.2, 0.0, 1.6};
  r.v_W = {0.5, 0.0, -1.0};
  sim.Reset(r);
  const BallState b = sim.Ball();
  for (int k = 0; k < 3; ++k) {
    EXPECT_DOUBLE_EQ(b.p_W[k], r.p_W[k] + t.release_dp_m[k]);
    EXPECT_DOUBLE_EQ(b.v_W[k], r.v_W[k] + t.release_dv_mps[k]);
  }
}

// Drop test on the simulation's own model: the ball thrown down onto the trunk of the floating
// robot (gravity off, so only the impact acts) from `gap` above it, the normal restitution
// measured relative to the trunk. The 0.5 ms step makes a single bounce depend on the phase of
// the first contact step (up to +0.03 here, tests/sim/contact_calibration_test.cc); the gaps
// below spread that phase evenly over a step. The mean over them is the law's e (the one
// sim.ball_trunk_solref was calibrated with) plus a bias that grows with the damping: +0.012
// at e = 0.75 and +0.005 at 0.85 on this floating robot (+0.006 and 0 on the calibration's
// fixed box), small beside the range's width.
double MeasuredRestitution(const Simulation& sim, double speed, double gap) {
  mjModel* m = mj_copyModel(nullptr, sim.handles().m);
  m->opt.gravity[2] = 0.0;
  mjData* d = mj_makeData(m);
  mju_copy(d->qpos, sim.handles().d->qpos, m->nq);
  mju_zero(d->qvel, m->nv);
  mj_forward(m, d);
  const int trunk_geom = mj_name2id(m, mjOBJ_GEOM, "trunk");
  const int ball_geom = mj_name2id(m, mjOBJ_GEOM, "ball");
  const int ball_joint = mj_name2id(m, mjOBJ_JOINT, "ball");
  const int qb = m->jnt_qposadr[ball_joint], vb = m->jnt_dofadr[ball_joint];
  const double top = d->geom_xpos[3 * trunk_geom + 2] + m->geom_size[3 * trunk_geom + 2];
  const double r = m->geom_size[3 * ball_geom];
  d->qpos[qb] = d->xipos[3 * mj_name2id(m, mjOBJ_BODY, "trunk")];  // above the trunk's CoM
  d->qpos[qb + 1] = 0.0;
  d->qpos[qb + 2] = top + r + gap;
  d->qvel[vb + 2] = -speed;
  bool touched = false;
  for (int k = 0; k < 20000; ++k) {
    mj_step(m, d);
    bool contact = false;
    for (int i = 0; i < d->ncon; ++i)
      contact |= (d->contact[i].geom1 == ball_geom || d->contact[i].geom2 == ball_geom);
    touched |= contact;
    if (touched && !contact) break;
  }
  const double e = (d->qvel[vb + 2] - d->qvel[2]) / speed;  // relative to the trunk, after/before
  mj_deleteData(d);
  mj_deleteModel(m);
  return e;
}

TEST(Randomize, BallRestitutionByADropTest) {
  const Config c = LoadConfigOrDefault("");
  std::vector<double> means;
  for (double e : {0.75, 0.85}) {
    EpisodeTruth t = OffNominalTruth();
    t.ball_restitution = e;
    Simulation sim(SimSetupOf(c), t);
    double sum = 0.0;
    int n = 0;
    for (double speed : {2.0, 3.5, 5.0}) {
      constexpr int kPhases = 8;
      for (int k = 0; k < kPhases; ++k) {
        const double gap = 0.002 + speed * c.sim.timestep * k / kPhases;
        const double measured = MeasuredRestitution(sim, speed, gap);
        EXPECT_NEAR(measured, e, 0.035) << speed << " m/s, gap " << gap;
        sum += measured;
        ++n;
      }
    }
    std::printf("truth e %.3f: mean measured e %.4f over %d bounces\n", e, sum / n, n);
    EXPECT_NEAR(sum / n, e, 0.015);
    means.push_back(sum / n);
  }
  EXPECT_NEAR(means[1] - means[0], 0.1, 0.015);  // the truth's e moves the bounce
}

// A sampled truth: what SampleEpisodeTruth gives for the config's seed.
TEST(Randomize, EnabledConfigSamplesTheTruthOfItsSeed) {
  Config c = LoadConfigOrDefault("");
  EXPECT_FALSE(Simulation(SimSetupOf(c)).truth().has_value());
  c.randomize.enabled = true;
  c.sim.seed = 77;
  const Simulation sim(SimSetupOf(c));
  ASSERT_TRUE(sim.truth().has_value());
  EXPECT_EQ(sim.truth()->Named(), SampleEpisodeTruth(c.randomize, 77).Named());
  c.sim.seed = 78;
  EXPECT_NE(Simulation(SimSetupOf(c)).truth()->Named(), sim.truth()->Named());
}

// Times differ from run to run; everything else of a summary must not.
void EraseTimes(nlohmann::json& j) {
  if (j.is_object()) {
    for (const char* k : {"wall_time_s", "realtime_factor", "cpu_time_s", "realtime_factor_cpu",
                          "solve_ms", "cpu_ms"})
      j.erase(k);
    for (auto& [key, value] : j.items()) EraseTimes(value);
  } else if (j.is_array()) {
    for (auto& value : j) EraseTimes(value);
  }
}

// The exact re-run: an episode with every factor randomised, its row written as results.csv
// has it, then `bbq sim --from-result` on that row: the same summary and the same log.
TEST(Randomize, FromResultRerunsTheRecordedEpisodeExactly) {
  const fs::path dir = testing::FreshDir("bbq_test_from_result");
  // The test config (fixed planning latency: the same episode in every build) as a file.
  const std::string yaml =
      "planner:\n  max_cpu_s: 600\ncontrol:\n  phases:\n    planning_latency: fixed\n"
      "randomize:\n  enabled: true\n  release_position_sigma_m: 0.002\n"
      "  release_velocity_sigma_mps: 0.01\n";
  std::ofstream(dir / "mc.yaml") << yaml;
  Config c = LoadConfigOrDefault((dir / "mc.yaml").string());
  ASSERT_EQ(DumpConfig(c), [] {
    Config e = testing::EpisodeTestConfig();
    e.randomize.enabled = true;
    e.randomize.release_position_sigma_m = 0.002;
    e.randomize.release_velocity_sigma_mps = 0.01;
    return DumpConfig(e);
  }());
  c.sim.latency_ms = 8.0;
  c.sim.seed = 4242;
  EpisodeSpec spec;
  spec.ball_xz = {0.0, 1.56};
  spec.target_xz = {1.0, 0.0};
  Simulation sim(SimSetupOf(c));
  std::ostringstream log;
  nlohmann::json summary = RunClosedLoopEpisode(c, sim, spec, &log, {});
  ASSERT_TRUE(summary["randomized"].is_object());
  EXPECT_EQ(summary["randomized"].size(), 20u);
  EXPECT_EQ(summary["randomized"]["latency_ms"].get<double>(), sim.truth()->latency_ms);
  EXPECT_EQ(summary["latency_ms"].get<double>(), 8.0);          // nominal, in the summary
  EXPECT_EQ(summary["command_latency"].get<double>(), 8.0e-3);  // the controllers' latency
  EXPECT_NE(summary["randomized"]["release_dx_m"].get<double>(), 0.0);
  ASSERT_EQ(summary["plan_status"], "solved") << summary["plan_message"];

  // The results row as bbq batch writes it (system/batch_results.h), below another row without a
  // truth: fixed columns first, then the rand_ columns.
  Case mc7;
  mc7.id = "mc7";
  mc7.line = 3;
  mc7.request.ball_x = spec.ball_xz.x();
  mc7.request.ball_z = spec.ball_xz.y();
  mc7.request.target_x = spec.target_xz.x();
  mc7.request.target_z = spec.target_xz.y();
  Case other = mc7;
  other.id = "other";
  other.line = 2;
  other.latency_ms = 0.0;  // a row with its own latency and seed, and no truth
  other.seed = 1;
  const std::string csv =
      ResultsCsv({CaseResultRow(other, {{"success", false}}), CaseResultRow(mc7, summary)});
  const std::string header = csv.substr(0, csv.find('\n'));
  size_t rand_columns = 0;
  for (size_t at = header.find(",rand_"); at != std::string::npos;
       at = header.find(",rand_", at + 1))
    ++rand_columns;
  ASSERT_EQ(rand_columns, 20u);
  std::ofstream(dir / "results.csv") << csv;

  const auto r =
      testing::RunBbq({"sim", "--from-result", (dir / "results.csv").string(), "--id", "mc7",
                       "--out", (dir / "rerun").string(), "--config", (dir / "mc.yaml").string()},
                      dir / "scratch");
  ASSERT_TRUE(r.status == 0 || r.status == 1) << r.err;
  nlohmann::json again = nlohmann::json::parse(testing::ReadAll(dir / "rerun" / "summary.json"));
  EraseTimes(summary);
  EraseTimes(again);
  EXPECT_EQ(again, summary) << "diff: " << nlohmann::json::diff(summary, again).dump();
  EXPECT_TRUE(testing::ReadAll(dir / "rerun" / "log.csv") == log.str()) << "the log differs";
  EXPECT_EQ(r.status, summary["success"].get<bool>() ? 0 : 1);

  // A recorded truth is used as is: another config seed or range changes nothing of it.
  const RecordedEpisode e = ReadRecordedEpisode((dir / "results.csv").string(), "mc7");
  EXPECT_EQ(e.truth->Named(), sim.truth()->Named());
  // The row of an episode without randomisation re-runs the nominal model.
  const RecordedEpisode plain = ReadRecordedEpisode((dir / "results.csv").string(), "other");
  EXPECT_FALSE(plain.truth.has_value());
  // --from-result gives the request: --ball with it is refused, --id is needed.
  const auto both = testing::RunBbq({"sim", "--from-result", (dir / "results.csv").string(), "--id",
                                     "mc7", "--ball", "0,1.56", "--out", (dir / "x").string()},
                                    dir / "scratch");
  EXPECT_EQ(both.status, 2);
  EXPECT_NE(both.err.find("--ball with --from-result"), std::string::npos) << both.err;
  const auto no_id = testing::RunBbq(
      {"sim", "--from-result", (dir / "results.csv").string(), "--out", (dir / "x").string()},
      dir / "scratch");
  EXPECT_EQ(no_id.status, 2);
  EXPECT_NE(no_id.err.find("needs --id"), std::string::npos) << no_id.err;
  const auto missing = testing::RunBbq(
      {"sim", "--from-result", (dir / "results.csv").string(), "--id", "nope"}, dir / "scratch");
  EXPECT_EQ(missing.status, 2);
  EXPECT_NE(missing.err.find("no row with id 'nope'"), std::string::npos) << missing.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace bbq
