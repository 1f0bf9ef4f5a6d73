// bbq compare --out DIR LABEL=BATCH_DIR...
// Batches side by side (e.g. the same cases with re-planning on and off): from each
// BATCH_DIR/results.csv (a `bbq batch` or `bbq merge` folder) the landing errors and landing
// points, written as
//   DIR/compare.json        per batch: cases, landed, within 5 cm and 10 cm (fractions of ALL
//                           cases: a case that did not land is not within), upright (count),
//                           landing error median / p90 / max over the landed cases, failures
//                           by cause
//   DIR/landings.png        landing points relative to their targets (Δx, Δy), 5 and 10 cm
//                           circles, one colour per batch
//   DIR/landing_errors.png  the empirical distribution (CDF) of the landing error per batch
// A label is the plot's legend: 1–32 characters of [A-Za-z0-9 _.+-] (it goes into a gnuplot
// script, so nothing else). The landing point of a row is (landing_x, landing_y) and its target
// (target_x, target_y); a results.csv without target_y (before lateral targets) has y = 0.
// Exit status 0, or the codes of io/errors.h.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "apps/bbq/commands.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/errors.h"
#include "bbq/io/plot.h"
#include "bbq/io/run_folder.h"
#include "bbq/io/text_file.h"
#include "bbq/io/validate.h"
#include "bbq/system/batch_results.h"

namespace bbq::app {
namespace {

namespace fs = std::filesystem;

struct CompareOptions {
  std::string out;
  std::vector<std::string> batches;  // LABEL=DIR
};

struct Batch {
  std::string label, dir;
  std::vector<ResultRow> rows;
};

// A cell as a number, or NaN when empty; `what` names it in a refusal.
double Cell(const ResultRow& row, const std::string& column, const std::string& what) {
  const auto it = row.find(column);
  if (it == row.end() || it->second.empty()) return std::nan("");
  return ParseReal(it->second, what + ": " + column, -1e6, 1e6, "");
}

bool Flag(const ResultRow& row, const std::string& column) {
  const auto it = row.find(column);
  return it != row.end() && it->second == "1";
}

Batch ReadBatch(const std::string& spec) {
  const size_t eq = spec.find('=');
  if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
    throw UsageError("bbq compare: '" + spec + "' is not LABEL=BATCH_DIR");
  Batch b;
  b.label = spec.substr(0, eq);
  b.dir = spec.substr(eq + 1);
  const bool label_ok =
      b.label.size() <= 32 && std::all_of(b.label.begin(), b.label.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == ' ' || c == '_' ||
               c == '.' || c == '+' || c == '-';
      });
  if (!label_ok)
    throw UsageError("bbq compare: label '" + b.label +
                     "' is invalid; allowed: 1-32 characters of A-Z a-z 0-9 space _ . + -");
  const fs::path csv = fs::path(b.dir) / "results.csv";
  b.rows = ParseResultsCsv(ReadTextFile(csv.string(), "results"), csv.string());
  return b;
}

int RunCompare(const CompareOptions& o) {
  if (o.batches.empty()) throw UsageError("bbq compare: no LABEL=BATCH_DIR given");
  std::vector<Batch> batches;
  for (const std::string& spec : o.batches) batches.push_back(ReadBatch(spec));
  std::vector<fs::path> inputs;
  for (const Batch& b : batches) inputs.push_back(fs::path(b.dir) / "results.csv");
  const fs::path out(o.out);
  PrepareRunFolder(out, {"compare.json", "landings.png", "landings.gp", "landing_errors.png",
                         "landing_errors.gp"},
                   inputs);
  // Plot data files: one per batch and plot, named by the batch's position (never its label).
  for (const fs::path& p : fs::directory_iterator(out))
    if (p.filename().string().rfind("compare_b", 0) == 0 && p.extension() == ".dat")
      fs::remove(p);

  nlohmann::ordered_json json = nlohmann::ordered_json::array();
  std::vector<PlotData> points, cdfs;
  std::string plot_points, plot_cdf;
  for (size_t i = 0; i < batches.size(); ++i) {
    const Batch& b = batches[i];
    std::vector<double> errors;
    PlotData pts{"compare_b" + std::to_string(i) + "_points", {"dx_m", "dy_m"}, {}};
    size_t cases = 0, upright = 0, within5 = 0, within10 = 0;
    std::map<std::string, int> causes;
    for (const ResultRow& row : b.rows) {
      const auto cause = row.find("failure_cause");
      if (cause == row.end() || cause->second.empty()) continue;  // a skipped row
      ++cases;
      if (cause->second != "none") ++causes[cause->second];
      if (Flag(row, "upright_at_end")) ++upright;
      const std::string what = b.dir + "/results.csv";
      const double e = Cell(row, "landing_error_m", what);
      if (!std::isfinite(e)) continue;
      errors.push_back(e);
      within5 += e <= 0.05;
      within10 += e <= 0.10;
      const double ty = Cell(row, "target_y", what);
      pts.rows.push_back({Cell(row, "landing_x", what) - Cell(row, "target_x", what),
                          Cell(row, "landing_y", what) - (std::isfinite(ty) ? ty : 0.0)});
    }
    std::sort(errors.begin(), errors.end());
    PlotData cdf{"compare_b" + std::to_string(i) + "_cdf", {"error_cm", "fraction"}, {}};
    for (size_t k = 0; k < errors.size(); ++k)
      cdf.rows.push_back({100.0 * errors[k], static_cast<double>(k + 1) / cases});
    const auto frac = [&](size_t n) {
      return cases ? nlohmann::ordered_json(static_cast<double>(n) / cases)
                   : nlohmann::ordered_json(nullptr);
    };
    const auto q = [&](double p) {
      return errors.empty() ? nlohmann::ordered_json(nullptr)
                            : nlohmann::ordered_json(Quantile(errors, p));
    };
    nlohmann::ordered_json c = nlohmann::ordered_json::object();
    for (const auto& [name, n] : causes) c[name] = n;
    json.push_back({{"label", b.label},
                    {"dir", b.dir},
                    {"cases", cases},
                    {"landed", errors.size()},
                    {"within_5cm", frac(within5)},
                    {"within_10cm", frac(within10)},
                    {"upright", upright},
                    {"landing_error_m",
                     {{"median", q(0.5)}, {"p90", q(0.9)}, {"max", q(1.0)}}},
                    {"failure_causes", c}});
    std::printf("bbq compare: %-24s %zu cases, %.1f %% within 5 cm, %.1f %% within 10 cm, "
                "median %.1f cm, p90 %.1f cm, %zu upright\n",
                b.label.c_str(), cases, cases ? 100.0 * within5 / cases : 0.0,
                cases ? 100.0 * within10 / cases : 0.0,
                errors.empty() ? NAN : 100.0 * Quantile(errors, 0.5),
                errors.empty() ? NAN : 100.0 * Quantile(errors, 0.9), upright);
    const std::string sep = i ? ", \\\n     " : "plot ";
    plot_points += sep + "'" + pts.name + ".dat' using ($1*100):($2*100) with points pt 7 ps 0.6 "
                   "title '" + b.label + "' noenhanced";  // a label's _ is not a subscript
    plot_cdf += sep + "'" + cdf.name + ".dat' using 1:2 with steps lw 2 title '" + b.label +
                "' noenhanced";
    points.push_back(std::move(pts));
    cdfs.push_back(std::move(cdf));
  }
  WriteFileAtomic(out / "compare.json", json.dump(2) + "\n");
  RenderPlot(out.string(), "landings",
             "set terminal pngcairo size 800,760\nset output 'landings.png'\n"
             "set title 'landing points around the target'\nset size ratio -1\n"
             "set xlabel 'x - target x (cm)'\nset ylabel 'y - target y (cm)'\n"
             "set xrange [-20:20]\nset yrange [-20:20]\nset grid\nset key top left\n"
             "set object 1 circle at 0,0 size 5 fs empty border lc rgb 'gray40'\n"
             "set object 2 circle at 0,0 size 10 fs empty border lc rgb 'gray70'\n" +
                 plot_points + "\n",
             points);
  RenderPlot(out.string(), "landing_errors",
             "set terminal pngcairo size 900,560\nset output 'landing_errors.png'\n"
             "set title 'landing error: fraction of all cases within'\n"
             "set xlabel 'landing error (cm)'\nset ylabel 'fraction of cases'\n"
             "set xrange [0:20]\nset yrange [0:1]\nset grid\nset key bottom right\n"
             "set arrow from 5, graph 0 to 5, graph 1 nohead dt 2 lc rgb 'gray40'\n"
             "set arrow from 10, graph 0 to 10, graph 1 nohead dt 2 lc rgb 'gray40'\n" +
                 plot_cdf + "\n",
             cdfs);
  std::printf("bbq compare: wrote %s/compare.json, landings.png, landing_errors.png\n",
              o.out.c_str());
  return kExitOk;
}

}  // namespace

void RegisterCompare(CLI::App& app) {
  auto o = std::make_shared<CompareOptions>();
  CLI::App* cmd = app.add_subcommand(
      "compare", "batches side by side: landing points, error distributions, within 5/10 cm");
  cmd->add_option("--out", o->out, "output directory")->required();
  cmd->add_option("batches", o->batches, "LABEL=BATCH_DIR of each batch (its results.csv)")
      ->required()
      ->type_name("LABEL=DIR...");
  Verbs().push_back({cmd, [o] { return RunCompare(*o); }});
}

}  // namespace bbq::app
