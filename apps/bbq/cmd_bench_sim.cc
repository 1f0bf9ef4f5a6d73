// bbq bench sim [--ball X,Z[,VX,VZ]] [--target X[,Z]] [--latency-ms L] [--seconds S]
//               [--repeats R] [--config FILE]
// The simulation's speed as ratios measured in one process on this machine (issue #12
// "Simulation speed"; every figure is thread CPU time, so the load of a shared machine does
// not enter):
//   - bare stepping (sim/speed.h, MeasureBareStepping): mj_step of the configured scene with
//     zero control for S simulated seconds, as `mujoco-testspeed models/aliengo/scene.xml`: the
//     yardstick;
//   - one closed-loop episode in Monte-Carlo mode (no log, no plots; default: Table I's case
//     ball 0.25,1.56 -> target 1.0 at 8 ms), with sim.start stand_up and saved: CPU per
//     simulated second and its ratio to the bare stepping (target <= 1.3), the tick's split
//     (Simulation::TickProfile: physics, measurement, controller, the episode's bookkeeping) and
//     the loop's own overhead as a share of the physics (target <= 30 %), and the whole case
//     (Simulation construction + episode);
//   - the saved start's landing against the full episode's (they must agree).
// Each figure is the least of R repeats (the least disturbed by other processes). Prints only;
// exit status 0 once it ran.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <memory>
#include <optional>
#include <string>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "bbq/io/errors.h"
#include "bbq/model/cpu_clock.h"
#include "bbq/sim/simulation.h"
#include "bbq/sim/speed.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/setups.h"

namespace bbq::app {
namespace {

struct BenchSimFlags {
  std::string ball = "0.25,1.56", target = "1.0", config;
  std::optional<std::string> latency_ms, seconds, repeats;
};

std::string CpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0 && line.find(':') != std::string::npos)
      return line.substr(line.find(':') + 2);
  return "unknown";
}

// One episode's figures (the least CPU of the repeats).
struct EpisodeRun {
  double case_cpu_s = std::numeric_limits<double>::infinity();  // construction + episode
  double episode_cpu_s = 0.0, sim_time_s = 0.0, simulated_s = 0.0;
  Simulation::TickProfile profile;
  nlohmann::json summary;
};

EpisodeRun RunOnce(const Config& config, const EpisodeSpec& spec, SavedStarts* starts) {
  EpisodeRun r;
  const double cpu0 = ThreadCpuSeconds();
  Simulation sim(SimSetupOf(config));
  sim.SetTargetMarker({spec.target_xz.x(), 0.0, spec.target_xz.y()});
  sim.EnableProfile(true);
  r.summary = RunClosedLoopEpisode(config, sim, spec, nullptr, {}, nullptr, starts);
  r.case_cpu_s = ThreadCpuSeconds() - cpu0;
  r.episode_cpu_s = r.summary["cpu_time_s"].get<double>();
  r.sim_time_s = r.summary["sim_time"].get<double>();
  r.profile = sim.Profile();
  r.simulated_s = r.profile.steps * config.sim.timestep;
  return r;
}

void Report(const char* name, const EpisodeRun& e, const SteppingCost& bare) {
  const double per_s = e.episode_cpu_s / e.simulated_s;
  const Simulation::TickProfile& p = e.profile;
  const double rest = e.episode_cpu_s - p.physics_s - p.measure_s - p.control_s;
  std::printf(
      "episode, start %s: %.3f s simulated (to t = %.3f s) in %.3f s CPU = %.1f ms CPU per "
      "simulated s = %.2fx the bare stepping (target <= 1.3x)\n",
      name, e.simulated_s, e.sim_time_s, e.episode_cpu_s, 1e3 * per_s,
      per_s / bare.CpuPerSimSecond());
  std::printf(
      "  physics %.1f ms/s (%.1f us per step, %.1f contacts, %.1f constraints), measurement "
      "%.1f, controller %.1f, episode bookkeeping %.1f ms/s: loop overhead %.0f %% of the "
      "physics (target <= 30 %%)\n",
      1e3 * p.physics_s / e.simulated_s, 1e6 * p.physics_s / std::max<long>(p.steps, 1),
      p.contacts / std::max<long>(p.steps, 1), p.constraints / std::max<long>(p.steps, 1),
      1e3 * p.measure_s / e.simulated_s, 1e3 * p.control_s / e.simulated_s,
      1e3 * rest / e.simulated_s, 100.0 * (e.episode_cpu_s - p.physics_s) / p.physics_s);
  std::printf("  whole case (Simulation construction + episode): %.3f s CPU\n", e.case_cpu_s);
}

int RunBenchSim(const BenchSimFlags& f) {
  const std::string verb = "bbq bench sim";
  Config config = LoadVerbConfig(f.config);
  if (!f.latency_ms) config.sim.latency_ms = 8.0;
  ApplyOption(config, f.latency_ms, "sim.latency_ms", verb, "--latency-ms");
  const double seconds = RealOption(f.seconds, 10.0, 0.1, 600.0, verb, "--seconds", "s");
  const int repeats = static_cast<int>(IntegerOption(f.repeats, 3, 1, 100, verb, "--repeats"));
  const JumpRequest r = ParseRequest(verb, f.ball, f.target);
  EpisodeSpec spec;
  spec.ball_xz = {r.ball_x, r.ball_z};
  spec.ball_v_xz = {r.ball_vx, r.ball_vz};
  spec.target_xz = {r.target_x, r.target_z};

  std::printf("bbq bench sim: %s; MuJoCo %s; scene %s; least thread CPU of %d repeats\n",
              CpuModel().c_str(), MujocoVersion().c_str(), SceneOf(config).c_str(), repeats);
  SteppingCost bare;
  for (int i = 0; i < repeats; ++i) {
    const SteppingCost c = MeasureBareStepping(SimSetupOf(config), seconds);
    if (i == 0 || c.cpu_s < bare.cpu_s) bare = c;
  }
  std::printf(
      "bare stepping (zero control, from qpos0: the robot falls and lies on the floor): %.2f s "
      "simulated, %ld steps in %.3f s CPU = %.1f ms CPU per simulated s (%.1f us per step, "
      "%.1f contacts, %.1f constraints)\n",
      bare.sim_time_s, bare.steps, bare.cpu_s, 1e3 * bare.CpuPerSimSecond(),
      1e6 * bare.cpu_s / bare.steps, bare.mean_contacts, bare.mean_constraints);

  std::printf("case: ball %s -> target %s, latency %g ms, seed %d, Monte-Carlo mode (no log)\n",
              f.ball.c_str(), f.target.c_str(), config.sim.latency_ms, config.sim.seed);
  EpisodeRun full, saved;
  Config full_config = config, saved_config = config;
  full_config.sim.start = "stand_up";
  saved_config.sim.start = "saved";
  SavedStarts starts;
  const EpisodeRun first = RunOnce(saved_config, spec, &starts);  // runs in full, saves
  for (int i = 0; i < repeats; ++i) {
    EpisodeRun a = RunOnce(full_config, spec, nullptr);
    if (a.case_cpu_s < full.case_cpu_s) full = a;
    EpisodeRun b = RunOnce(saved_config, spec, &starts);
    if (b.case_cpu_s < saved.case_cpu_s) saved = b;
  }
  Report("stand_up", full, bare);
  Report("saved", saved, bare);
  auto landing = [](const nlohmann::json& s, int k) {
    return s["landing"].is_array() ? s["landing"][k].get<double>() : std::nan("");
  };
  std::printf(
      "saved start: %ld hits, %ld misses; the whole case costs %.2fx the full one's CPU; "
      "landing x %.9f m vs %.9f m in the full episode (difference %.3g m; first saving run "
      "%.3g m), success %s vs %s\n",
      starts.hits(), starts.misses(), saved.case_cpu_s / full.case_cpu_s, landing(saved.summary, 0),
      landing(full.summary, 0),
      std::hypot(
          landing(saved.summary, 0) - landing(full.summary, 0),
          saved.summary["landing_y"].is_number() && full.summary["landing_y"].is_number()
              ? saved.summary["landing_y"].get<double>() - full.summary["landing_y"].get<double>()
              : std::nan("")),
      std::abs(landing(first.summary, 0) - landing(full.summary, 0)),
      saved.summary["success"].get<bool>() ? "yes" : "no",
      full.summary["success"].get<bool>() ? "yes" : "no");
  return kExitOk;
}

}  // namespace

void RegisterBenchSim(CLI::App* bench) {
  auto f = std::make_shared<BenchSimFlags>();
  CLI::App* cmd =
      bench->add_subcommand("sim", "simulation speed: bare MuJoCo stepping vs an episode");
  cmd->add_option("--ball", f->ball, "ball release state X,Z[,VX,VZ] (default: 0.25,1.56)");
  cmd->add_option("--target", f->target, "landing target X[,Z] (default: 1.0)");
  cmd->add_option("--latency-ms", f->latency_ms, "loop latency, ms (default: 8, Table I)")
      ->type_name("MS");
  cmd->add_option("--seconds", f->seconds,
                  "simulated time of the bare stepping, [0.1, 600] s (default: 10)")
      ->type_name("S");
  cmd->add_option("--repeats", f->repeats, "repeats of each figure, [1, 100] (default: 3)")
      ->type_name("N");
  cmd->add_option("--config", f->config, "YAML file loaded on top of config/default.yaml");
  Verbs().push_back({cmd, [f] { return RunBenchSim(*f); }});
}

}  // namespace bbq::app
