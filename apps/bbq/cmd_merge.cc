// bbq merge --out DIR SHARD_DIR...
// Combines the folders of `bbq batch --shard K/N` runs (README "Batch") into DIR/results.csv
// and DIR/summary.json, the same bytes as one unsharded batch over the same case file and
// config (system/batch_results.h), and DIR/throughput.json (the shards' episodes and CPU added,
// their wall times listed). The shards must be complete runs (each has its results.csv) of
// the same case set, config and output mode (their manifest.json digests), one of each
// K = 1..N: anything else is a usage error naming the folders. Nothing is written before
// every check has passed; DIR may not be one of the shard folders. Exit status 0 if every row
// of the case set ran and succeeded, 1 if not, else as main.cc.
#include <algorithm>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/bbq/commands.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/run_folder.h"
#include "bbq/io/text_file.h"
#include "bbq/io/validate.h"
#include "bbq/system/batch_results.h"

namespace bbq::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

struct MergeOptions {
  std::string out;
  std::vector<std::string> shards;
};

struct Shard {
  std::string dir;
  json manifest, throughput;
  std::vector<ResultRow> rows;
  int k = 0, n = 0;
};

long long LineOf(const ResultRow& row, const std::string& dir) {
  const auto it = row.find("line");
  if (it == row.end()) throw UsageError(dir + "/results.csv: a row without a line number");
  return ParseInteger(it->second, dir + "/results.csv: line", 1, std::numeric_limits<int>::max());
}

int RunMerge(const MergeOptions& o) {
  const std::string verb = "bbq merge";
  if (o.shards.empty()) throw UsageError(verb + ": no shard folders given");
  std::vector<Shard> shards;
  for (const std::string& dir : o.shards) {
    Shard s;
    s.dir = dir;
    const fs::path d(dir);
    std::error_code ec;
    if (!fs::is_directory(d, ec)) throw IoError(dir + ": not a folder (a shard's --out)");
    if (!fs::exists(d / "manifest.json", ec))
      throw UsageError(dir + ": no manifest.json: not the folder of a bbq batch");
    s.manifest = ReadJsonObject((d / "manifest.json").string(), "batch manifest");
    const json& sh = s.manifest.contains("shard") ? s.manifest["shard"] : json();
    if (!sh.is_array() || sh.size() != 2 || !sh[0].is_number_integer() ||
        !sh[1].is_number_integer() || !s.manifest.contains("config_digest") ||
        !s.manifest.contains("cases_digest"))
      throw UsageError((d / "manifest.json").string() + ": not a bbq batch manifest");
    s.k = sh[0].get<int>();
    s.n = sh[1].get<int>();
    if (!fs::exists(d / "results.csv", ec))
      throw UsageError(dir + ": shard " + std::to_string(s.k) + "/" + std::to_string(s.n) +
                       " is not complete (no results.csv); run it again to finish it");
    s.rows = ParseResultsCsv(ReadTextFile((d / "results.csv").string(), "results file"),
                             (d / "results.csv").string());
    if (s.manifest.contains("shard_rows") && s.manifest["shard_rows"].is_number_unsigned() &&
        s.manifest["shard_rows"].get<size_t>() != s.rows.size())
      throw UsageError(dir + ": results.csv has " + std::to_string(s.rows.size()) +
                       " rows, its manifest says " + s.manifest["shard_rows"].dump());
    if (fs::exists(d / "throughput.json", ec)) {
      try {
        s.throughput = json::parse(ReadTextFile((d / "throughput.json").string(), "throughput"));
      } catch (const json::exception&) {  // informational only
      }
    }
    shards.push_back(std::move(s));
  }
  // One case set, one config, one mode; shards 1..N once each.
  const Shard& first = shards[0];
  for (const Shard& s : shards) {
    for (const char* key : {"format", "config_digest", "cases_digest", "rows", "logs", "plots"})
      if (s.manifest.value(key, json()) != first.manifest.value(key, json()))
        throw UsageError(s.dir + " and " + first.dir +
                         " are not shards of the same batch: " + std::string(key) + " differs (" +
                         (std::string(key) == "config_digest" ? "another config"
                          : std::string(key) == "cases_digest"
                              ? "another case file"
                              : s.manifest.value(key, json()).dump()) +
                         ")");
    if (s.n != first.n)
      throw UsageError(s.dir + " is a shard of " + std::to_string(s.n) + ", " + first.dir + " of " +
                       std::to_string(first.n));
  }
  std::map<int, std::string> seen;
  for (const Shard& s : shards) {
    if (s.k < 1 || s.k > s.n)
      throw UsageError(s.dir + ": shard " + std::to_string(s.k) + "/" + std::to_string(s.n) +
                       " is out of range");
    if (seen.count(s.k))
      throw UsageError(s.dir + " and " + seen[s.k] + " are both shard " + std::to_string(s.k) +
                       "/" + std::to_string(s.n));
    seen[s.k] = s.dir;
  }
  std::string missing;
  for (int k = 1; k <= first.n; ++k)
    if (!seen.count(k))
      missing += (missing.empty() ? "" : ", ") + std::to_string(k) + "/" + std::to_string(first.n);
  if (!missing.empty()) throw UsageError(verb + ": missing shard(s) " + missing);

  // The rows in case-file order (by line); each row of the case set once.
  std::vector<std::pair<long long, const ResultRow*>> order;
  std::map<long long, std::string> line_dir;
  for (const Shard& s : shards)
    for (const ResultRow& r : s.rows) {
      const long long line = LineOf(r, s.dir);
      if (line_dir.count(line))
        throw UsageError(verb + ": line " + std::to_string(line) + " of the case file is in " +
                         s.dir + " and in " + line_dir[line]);
      line_dir[line] = s.dir;
      order.emplace_back(line, &r);
    }
  const size_t expected = first.manifest.value("rows", size_t{0});
  if (order.size() != expected)
    throw UsageError(verb + ": the shards hold " + std::to_string(order.size()) +
                     " rows, the case set has " + std::to_string(expected));
  std::sort(order.begin(), order.end(),
            [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<ResultRow> rows;
  for (const auto& [line, r] : order) rows.push_back(*r);

  // The output: never a shard's own folder.
  const fs::path out(o.out);
  std::vector<fs::path> inputs;
  for (const Shard& s : shards) {
    std::error_code ec;
    if (fs::exists(out, ec) && fs::equivalent(out, s.dir, ec))
      throw UsageError(o.out + " is the shard folder " + s.dir + "; merge into another folder");
    for (const char* f : {"results.csv", "manifest.json", "summary.json", "throughput.json"})
      inputs.push_back(fs::path(s.dir) / f);
  }
  PrepareRunFolder(out, BatchFileNames(), inputs);
  WriteFileAtomic(out / "results.csv", ResultsCsv(rows));
  const nlohmann::ordered_json summary = SummarizeResults(rows);
  WriteFileAtomic(out / "summary.json",
                  summary.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  double episodes = 0, cpu = 0, wall_max = 0;
  nlohmann::ordered_json walls = nlohmann::ordered_json::object();
  for (const Shard& s : shards) {
    const json& t = s.throughput;
    if (!t.is_object()) continue;
    episodes += t.value("episodes", 0.0);
    cpu += t.value("episode_cpu_s", 0.0);
    const double w = t.value("wall_s", 0.0);
    wall_max = std::max(wall_max, w);
    walls[std::to_string(s.k)] = w;
  }
  const nlohmann::ordered_json throughput = {
      {"shards", first.n},
      {"episodes", episodes},
      {"episode_cpu_s", cpu},
      {"cpu_per_episode_s", episodes > 0 ? json(cpu / episodes) : json(nullptr)},
      {"shard_wall_s", walls},
      {"wall_s_longest_shard", wall_max},
      {"definitions",
       "the shards' throughput.json added up (episodes run in their last run, episode CPU); "
       "shard_wall_s: each shard's wall time by K"}};
  WriteFileAtomic(out / "throughput.json",
                  throughput.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  std::string text = SummaryText(summary);
  for (size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1))
    text.insert(at + 1, verb + ": ");
  std::printf("%s: %d shards, %s\n", verb.c_str(), first.n, text.c_str());
  std::printf("%s: wrote %s/results.csv, %s/summary.json, %s/throughput.json\n", verb.c_str(),
              o.out.c_str(), o.out.c_str(), o.out.c_str());
  return EveryRowSucceeded(summary) ? kExitOk : kExitFailed;
}

}  // namespace

void RegisterMerge(CLI::App& app) {
  auto o = std::make_shared<MergeOptions>();
  CLI::App* cmd =
      app.add_subcommand("merge", "combine the folders of `bbq batch --shard K/N` runs into one");
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("shards", o->shards, "the shard folders (each a `bbq batch --shard` --out)")
      ->required()
      ->type_name("SHARD_DIR...");
  Verbs().push_back({cmd, [o] { return RunMerge(*o); }});
}

}  // namespace bbq::app
