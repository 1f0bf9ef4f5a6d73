// bbq cases grid   [--per-axis N] [--latency-ms L] [--first-seed S [--same-seed]] --out FILE
// bbq cases random --count N [--seed S] [--latency-ms L] [--first-seed S [--same-seed]] --out FILE
// Writes a case file (CASES.csv, DESIGN.md §7) over the paper's box (system/case_sets.h): its
// 10^4-case grid (`grid`, the planner test's, ids g0000...), or `count` cases drawn uniformly in
// it from `seed` (`random`, ids r000...). Every case gets the loop latency L (default 8 ms,
// the issue #12 grid's) and its own episode seed S, S+1, ... (default 1), which the episode's
// noise and randomised truth are drawn from; --same-seed gives every case seed S. FILE is written
// atomically; its comment lines say how it was made. Exit status 0, else as main.cc.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>

#include "apps/bbq/args.h"
#include "apps/bbq/commands.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/run_folder.h"
#include "bbq/system/case_sets.h"

namespace bbq::app {
namespace {

constexpr int kPerAxisMax = 30;
constexpr long long kMaxCount = 1000000, kMaxSeed = 1000000000;

struct CasesOptions {
  std::string out;
  std::optional<std::string> per_axis, count, seed, latency_ms, first_seed;
  bool same_seed = false;
};

int Write(const std::string& verb, const CasesOptions& o, const std::vector<JumpRequest>& requests,
          const std::string& prefix, std::vector<std::string> comment) {
  const double latency = RealOption(o.latency_ms, 8.0, 0.0, 20.0, verb, "--latency-ms", "ms");
  const long long n = static_cast<long long>(requests.size());
  const long long span = o.same_seed ? 0 : std::max(0LL, n - 1);
  const long long first = IntegerOption(o.first_seed, 1, 0, kMaxSeed - span, verb, "--first-seed");
  char line[160];
  std::snprintf(line, sizeof line, "latency %g ms; episode seeds %lld..%lld", latency, first,
                first + span);
  comment.emplace_back(line);
  std::vector<Case> cases = MakeCases(requests, prefix, latency, first);
  if (o.same_seed)
    for (Case& c : cases) c.seed = static_cast<int>(first);
  const std::filesystem::path out(o.out);
  if (out.empty() || out.filename().empty()) throw UsageError(verb + ": --out must name a file");
  if (out.has_parent_path()) EnsureFolder(out.parent_path());
  WriteFileAtomic(out, FormatCases(cases, comment));
  std::printf("%s: wrote %lld cases to %s\n", verb.c_str(), n, o.out.c_str());
  return kExitOk;
}

}  // namespace

void RegisterCases(CLI::App& app) {
  CLI::App* cases = app.add_subcommand("cases", "write a case file: the paper's grid or random");
  cases->require_subcommand(1);
  auto o = std::make_shared<CasesOptions>();
  auto common = [o](CLI::App* cmd) {
    cmd->add_option("--out", o->out, "CASES.csv to write")->required();
    cmd->add_option("--latency-ms", o->latency_ms,
                    "loop latency of every case, ms in [0, 20] "
                    "(default 8)");
    cmd->add_option("--first-seed", o->first_seed,
                    "episode seed of the first case; the next get +1 (default 1)");
    cmd->add_flag("--same-seed", o->same_seed,
                  "every case gets the first seed (the same sensor noise and stand-up: "
                  "episodes can share a saved start, sim.start: saved)");
  };
  CLI::App* grid = cases->add_subcommand("grid", "the paper's grid, N^4 cases");
  grid->add_option("--per-axis", o->per_axis,
                   "values per axis, an integer in [1, " + std::to_string(kPerAxisMax) +
                       "] (default and paper: 10)")
      ->type_name("N");
  common(grid);
  Verbs().push_back(
      {grid, [o] {
         const std::string verb = "bbq cases grid";
         const int n =
             static_cast<int>(IntegerOption(o->per_axis, 10, 1, kPerAxisMax, verb, "--per-axis"));
         return Write(verb, *o, PaperGrid(n), "g",
                      {"The paper's grid (bbq cases grid --per-axis " + std::to_string(n) +
                       "): ball x 0-0.5 m, z 1.5-2.0 m at rest, target x "
                       "0.5-1.5 m, z 0-0.5 m, endpoints included."});
       }});
  CLI::App* random = cases->add_subcommand("random", "cases uniform in the paper's box");
  random->add_option("--count", o->count, "number of cases, an integer in [1, 1000000]")
      ->required()
      ->type_name("N");
  random->add_option("--seed", o->seed, "seed of the draw (default 1)");
  common(random);
  Verbs().push_back({random, [o] {
                       const std::string verb = "bbq cases random";
                       const long long n =
                           IntegerOption(o->count, 0, 1, kMaxCount, verb, "--count");
                       const long long seed =
                           IntegerOption(o->seed, 1, 0, kMaxSeed, verb, "--seed");
                       return Write(verb, *o, RandomInPaperBox(static_cast<int>(n), seed), "r",
                                    {"Uniform in the paper's box (bbq cases random --count " +
                                     std::to_string(n) + " --seed " + std::to_string(seed) +
                                     "): ball x 0-0.5 m, z 1.5-2.0 m at rest, target x "
                                     "0.5-1.5 m, z 0-0.5 m."});
                     }});
}

}  // namespace bbq::app
