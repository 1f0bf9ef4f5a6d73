// bbq sim --ball X,Z[,VX,VZ] --target X[,Z[,Y]] [--ball-y Y[,VY]] [--latency-ms L] [--seed S]
//         [--out DIR] [--video] [--duration S] [--config FILE]
// bbq sim --from-result RESULTS.csv --id ID [--out DIR] [--video] [--duration S] [--config FILE]
// One simulated closed-loop episode (DESIGN.md §7); the ball is released at sim.release_time.
// With --from-result the episode is the one recorded in the row `ID` of a results.csv of
// `bbq batch` (system/result_row.h): its request, latency_ms and seed, and its randomised truth
// (the rand_* values, used as recorded, not sampled again; none: the nominal model), so with
// the batch's --config it is the same episode, summary for summary (--ball, --ball-y,
// --target, --latency-ms and --seed are then refused: the row gives them).
// Writes DIR/log.csv and DIR/summary.json (and DIR/video.mp4, DIR/strip.png with --video),
// prints the summary's headline and the simulation speed. Every file is written atomically;
// a re-run into DIR first removes the files of an earlier run (io/run_folder.h). Exit status
// 0 if the episode is a success, 1 if not, else as main.cc.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/episode_plots.h"
#include "bbq/io/errors.h"
#include "bbq/io/process.h"
#include "bbq/io/run_folder.h"
#include "bbq/sim/renderer.h"
#include "bbq/sim/simulation.h"
#include "bbq/system/closed_loop.h"
#include "bbq/system/config.h"
#include "bbq/system/episode.h"
#include "bbq/system/result_row.h"
#include "bbq/system/setups.h"

namespace bbq::app {
namespace {

struct SimArgs {
  std::string ball, ball_y, target, out = "out/sim", config, from_result, id;
  // Numeric flags as given (args.h): checked against the config key each one sets.
  std::optional<std::string> latency_ms, seed, duration;
  bool video = false;
};

int RunSim(const SimArgs& a) {
  Config config = LoadVerbConfig(a.config);
  ApplyOption(config, a.duration, "sim.duration", "bbq sim", "--duration");
  JumpRequest r;
  std::optional<EpisodeTruth> truth;  // from a results row; else the config decides
  if (!a.from_result.empty()) {
    for (const auto& [given, flag] : {std::pair{!a.ball.empty(), "--ball"},
                                      {!a.ball_y.empty(), "--ball-y"},
                                      {!a.target.empty(), "--target"},
                                      {a.latency_ms.has_value(), "--latency-ms"},
                                      {a.seed.has_value(), "--seed"}})
      if (given)
        throw UsageError(std::string("bbq sim: ") + flag +
                         " with --from-result: the row gives the request, latency and seed");
    if (a.id.empty()) throw UsageError("bbq sim: --from-result needs --id ID (the row's id)");
    const RecordedEpisode e = ReadRecordedEpisode(a.from_result, a.id);
    r = e.request;
    config.sim.latency_ms = e.latency_ms;
    config.sim.seed = e.seed;
    config.randomize.enabled = false;  // the recorded truth, or none: never a new sample
    truth = e.truth;
  } else {
    if (!a.id.empty()) throw UsageError("bbq sim: --id goes with --from-result");
    if (a.ball.empty() || a.target.empty())
      throw UsageError("bbq sim: --ball and --target are required (or --from-result with --id)");
    ApplyOption(config, a.latency_ms, "sim.latency_ms", "bbq sim", "--latency-ms");
    ApplyOption(config, a.seed, "sim.seed", "bbq sim", "--seed");
    r = ParseRequest("bbq sim", a.ball, a.target, a.ball_y);
  }
  EpisodeSpec spec;
  spec.ball_xz = Eigen::Vector2d(r.ball_x, r.ball_z);
  spec.ball_v_xz = Eigen::Vector2d(r.ball_vx, r.ball_vz);
  spec.target_xz = Eigen::Vector2d(r.target_x, r.target_z);
  spec.ball_y = r.ball_y;
  spec.ball_vy = r.ball_vy;
  spec.target_y = r.target_y;
  // The one check of every entry point (plan/planner.h), before anything is written.
  if (const std::string bad = ValidateRequest(r, MakePlannerSetup(config)); !bad.empty())
    throw UsageError("invalid request: " + bad);

  namespace fs = std::filesystem;
  const fs::path dir(a.out);
  Simulation sim = truth ? Simulation(SimSetupOf(config), *truth) : Simulation(SimSetupOf(config));
  sim.SetTargetMarker(Eigen::Vector3d(spec.target_xz.x(), spec.target_y, spec.target_xz.y()));
  std::unique_ptr<Renderer> renderer;
  if (a.video)
    renderer = std::make_unique<Renderer>(sim, config.sim.video_width, config.sim.video_height);

  // Nothing in DIR is touched before the request, the config and the renderer are good.
  PrepareRunFolder(dir, EpisodeFileNames(), {a.config, DefaultConfigPath(), a.from_result});
  AtomicFile log(dir / "log.csv");

  EpisodeHooks hooks;
  const bool tty = isatty(fileno(stderr));
  hooks.on_progress = [tty](double t, double duration, double rtf) {
    if (tty)
      std::fprintf(stderr, "\rbbq sim: t = %5.2f / %.2f s  (%.1fx real time)", t, duration, rtf);
  };
  std::unique_ptr<VideoWriter> video;
  std::vector<std::pair<double, Image>> keep;  // candidate strip frames (time, image)
  double render_ms_total = 0.0;
  int frames = 0;
  if (a.video) {
    const int w = config.sim.video_width, h = config.sim.video_height;
    video = std::make_unique<VideoWriter>((dir / "video.mp4").string(), w, h, config.sim.video_fps);
    hooks.frame_period = 1.0 / config.sim.video_fps;
    CameraView view;
    view.lookat_x = 0.5 * (0.0 + std::max(spec.target_xz.x(), spec.ball_xz.x()));
    view.lookat_z = 0.55;
    view.distance = std::max(2.0, 1.2 + 1.2 * std::abs(spec.target_xz.x()));
    hooks.on_frame = [&, view](const Simulation& s) {
      const auto t0 = std::chrono::steady_clock::now();
      Image img = renderer->Render(s, view);
      render_ms_total +=
          std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
      ++frames;
      video->Write(img);
      // Keep every third frame from shortly before the release for the strip.
      if (s.time() >= config.sim.release_time - 0.1 && frames % 3 == 0)
        keep.emplace_back(s.time(), std::move(img));
    };
  }

  Plan plan;
  nlohmann::json summary = RunClosedLoopEpisode(config, sim, spec, &log.stream(), hooks, &plan);
  log.Commit();
  // The plots are optional (a warning if gnuplot is missing or fails); a file bbq cannot
  // write is an error.
  try {
    RenderEpisodePlots(a.out, &plan, config.sim.release_time);
  } catch (const StartError& e) {
    std::fprintf(stderr, "bbq sim: warning: no plots: %s\n", e.what());
  } catch (const IoError&) {
    throw;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bbq sim: warning: no plots: %s\n", e.what());
  }
  if (tty) std::fprintf(stderr, "\n");
  if (a.video) {
    video->Close();
    // The strip: strip_frames frames evenly spaced over the kept ones (release to end).
    std::vector<Image> strip;
    const int n = std::min<int>(config.sim.strip_frames, static_cast<int>(keep.size()));
    for (int i = 0; i < n; ++i) {
      const size_t k =
          n == 1 ? 0 : static_cast<size_t>(std::lround(double(i) * (keep.size() - 1) / (n - 1)));
      strip.push_back(keep[k].second);
    }
    if (!strip.empty()) WriteStripPng((dir / "strip.png").string(), strip);
    summary["video"] = {{"mp4", (dir / "video.mp4").string()},
                        {"strip_png", (dir / "strip.png").string()},
                        {"frames", frames},
                        {"render_ms_per_frame", frames ? render_ms_total / frames : 0.0}};
  }
  WriteFileAtomic(dir / "summary.json",
                  summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");

  std::printf("bbq sim: release at %.3f s, hit: %s", summary["release_time"].get<double>(),
              summary["hit"].get<bool>() ? "yes" : "no");
  if (summary["hit"].get<bool>()) std::printf(" (t_hit %.3f s)", summary["t_hit"].get<double>());
  if (!summary["landing"].is_null())
    std::printf(", landing x = %.3f m (target %.3f m, error %.3f m)",
                summary["landing"][0].get<double>(), spec.target_xz.x(),
                summary["landing_error_m"].get<double>());
  std::printf(", upright: %s, success: %s\n", summary["upright_at_end"].get<bool>() ? "yes" : "no",
              summary["success"].get<bool>() ? "yes" : "no");
  if (!summary.value("jumped", false) && summary.value("no_jump_reason", std::string()) != "")
    std::printf("bbq sim: no jump: %s\n", summary["no_jump_reason"].get<std::string>().c_str());
  if (summary.contains("error") && summary["error"].is_string())
    std::printf("bbq sim: error: %s\n", summary["error"].get<std::string>().c_str());
  std::printf(
      "bbq sim: %.2f s simulated in %.2f s wall, %.2f s CPU: %.1fx real time (%.1fx per "
      "CPU second, one core)%s\n",
      summary["sim_time"].get<double>(), summary["wall_time_s"].get<double>(),
      summary["cpu_time_s"].get<double>(), summary["realtime_factor"].get<double>(),
      summary["realtime_factor_cpu"].get<double>(), a.video ? ", with rendering" : "");
  if (a.video)
    std::printf("bbq sim: %d frames, %.1f ms per %dx%d frame; %s/video.mp4, %s/strip.png\n", frames,
                summary["video"]["render_ms_per_frame"].get<double>(), config.sim.video_width,
                config.sim.video_height, a.out.c_str(), a.out.c_str());
  if (!summary["mujoco_warnings"].get<std::string>().empty())
    std::printf("bbq sim: MuJoCo warnings: %s\n",
                summary["mujoco_warnings"].get<std::string>().c_str());
  std::printf("bbq sim: wrote %s/log.csv, %s/summary.json\n", a.out.c_str(), a.out.c_str());
  return summary.value("success", false) ? kExitOk : kExitFailed;
}

}  // namespace

void RegisterSim(CLI::App& app) {
  auto a = std::make_shared<SimArgs>();
  CLI::App* cmd = app.add_subcommand("sim", "simulate one episode in MuJoCo (log, summary, video)");
  cmd->add_option("--ball", a->ball,
                  "ball release state X,Z[,VX,VZ] (m, m/s); required without --from-result");
  cmd->add_option("--target", a->target,
                  "desired landing point X[,Z[,Y]] (m); required without --from-result");
  cmd->add_option("--ball-y", a->ball_y,
                  "the ball's lateral release position and speed Y[,VY] (m, m/s; default 0: in "
                  "the robot's sagittal plane)");
  cmd->add_option("--from-result", a->from_result,
                  "re-run the episode of row --id of this results.csv (bbq batch): its request, "
                  "latency, seed and randomised values as recorded")
      ->type_name("RESULTS.csv");
  cmd->add_option("--id", a->id, "the case id of the row to re-run (with --from-result)");
  cmd->add_option("--latency-ms", a->latency_ms,
                  "loop latency " + ConfigRange("sim.latency_ms").Describe() + " (default: config)")
      ->type_name("MS");
  cmd->add_option("--seed", a->seed,
                  "sensor-noise seed, " + ConfigRange("sim.seed").Describe() + " (default: config)")
      ->type_name("INT");
  cmd->add_option("--out", a->out, "output directory (default: out/sim)");
  cmd->add_flag("--video", a->video, "render DIR/video.mp4 and DIR/strip.png (OSMesa + ffmpeg)");
  cmd->add_option("--duration", a->duration,
                  "longest episode (simulated time) " + ConfigRange("sim.duration").Describe() +
                      " (default: config)")
      ->type_name("S");
  cmd->add_option("--config", a->config, "YAML file loaded on top of config/default.yaml");
  Verbs().push_back({cmd, [a] { return RunSim(*a); }});
}

}  // namespace bbq::app
