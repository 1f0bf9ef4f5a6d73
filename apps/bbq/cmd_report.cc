// bbq report DIR [--out FILE]
// One self-contained HTML page (DIR/report.html by default) that puts the paper's experiments
// and ours side by side (issue #12 §4). DIR is an evaluation folder (scripts/evaluate.sh
// makes one) holding any of:
//   planner/  a `bbq bench planner --out` folder (summary.json, cases.jsonl): success over
//             the grid, the solve-time histogram against the paper's ~60 ms
//   table1/   a `bbq batch` of config/cases/paper_table1.csv (results.csv): landing errors
//             against the paper's 10 cm
//   episode/  a `bbq sim --out` folder (summary.json, trajectory.png, grf.png, video.mp4):
//             Figs. 6-7 for that case and stills taken from the video (ffmpeg)
//   mc/       a Monte-Carlo `bbq batch` (results.csv, summary.json): landing points around
//             the target, the error's cumulative distribution, success against each
//             randomised factor, failures by cause and the command that re-runs each one
// Each section is there when its folder is, and says so plainly when it is missing. The
// inputs are hostile: every number read is checked (plain decimal, finite, in its range); a
// bad row is left out with a note, a bad file makes its section a visible note; nothing
// crashes. Plots are gnuplot SVG inlined in the page, images base64 PNG, CSS and the one
// script inline: the page needs no network. The script records any error (window.onerror,
// console.error, an image or a plot that did not render) into the page itself (element
// #bbq-errors, attribute data-bbq-errors of <body>), so a browser test can read it from the
// DOM. gnuplot and ffmpeg run with an argument vector (io/process.h) in a temporary folder
// beside the output, removed at the end; the page is written atomically. Exit status 0 once
// the page is written (missing sections and notes included), 2 for a bad command line, 3 if
// DIR cannot be read or FILE not written.
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "apps/bbq/commands.h"
#include "bbq/io/atomic_file.h"
#include "bbq/io/csv.h"
#include "bbq/io/errors.h"
#include "bbq/io/plot.h"
#include "bbq/io/process.h"
#include "bbq/io/run_folder.h"
#include "bbq/io/text_file.h"
#include "bbq/io/validate.h"
#include "bbq/system/batch_results.h"
#include "bbq/system/cases.h"
#include "bbq/system/result_row.h"

namespace bbq::app {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The paper's figures (Liao et al., §V): the planner's 10^4-case NLP test, the showcase solve,
// Table I's 10 cm landing circle on the real robot, and the Fig. 6-7 episode's times.
constexpr double kPaperSuccessRate = 0.9984;    // NLP test, cold start
constexpr double kPaperMeanSolveMs = 50.0;      // "average solving time is about 50 ms"
constexpr double kPaperShowcaseSolveMs = 60.0;  // "spent about 60 ms" (Figs. 6-7 case)
constexpr double kPaperMaxSolveMs = 120.0;      // "maximum solve time is under 120 ms"
constexpr double kLandingRadiusM = 0.10;        // Table I: every landing within 10 cm
constexpr double kPaperReleaseS = 0.262, kPaperJumpS = 0.342, kPaperTakeoffS = 0.691;
// Issue #12's goals for the closed loop: the nominal grid, and the Monte Carlo under mismatch.
constexpr double kGridGoal = 0.99, kMonteCarloGoal = 0.95;

// Limits on hostile inputs: a file larger than this, or more rows, is not read in full.
constexpr std::uintmax_t kMaxFileBytes = 512ull << 20;
constexpr size_t kMaxRows = 2'000'000;
constexpr size_t kMaxFactors = 40;
constexpr size_t kMaxListedFailures = 500;
constexpr size_t kMaxListedGridFailures = 50;  // a grid's failures cluster: the maps show where
constexpr std::uintmax_t kMaxImageBytes = 32ull << 20;

// ---------------------------------------------------------------------------------------------
// HTML text.

std::string Html(const std::string& s) {
  std::string o;
  o.reserve(s.size());
  for (unsigned char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\'':
        o += "&#39;";
        break;
      default:
        // Control characters (other than tab and line breaks) are shown as '?'.
        o += (c < 0x20 && c != '\t' && c != '\n' && c != '\r') || c == 0x7f ? '?' : char(c);
    }
  }
  return o;
}

std::string Fmt(const char* f, double a) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a);
  return buf;
}

std::string Base64(const std::string& bytes) {
  static const char* k = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string o;
  o.reserve((bytes.size() + 2) / 3 * 4);
  size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8 |
                       (unsigned char)bytes[i + 2];
    o += k[v >> 18 & 63], o += k[v >> 12 & 63], o += k[v >> 6 & 63], o += k[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16;
    o += k[v >> 18 & 63], o += k[v >> 12 & 63], o += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (unsigned char)bytes[i] << 16 | (unsigned char)bytes[i + 1] << 8;
    o += k[v >> 18 & 63], o += k[v >> 12 & 63], o += k[v >> 6 & 63], o += '=';
  }
  return o;
}

// A command line shown to a person (never run): words outside [A-Za-z0-9/._,=:+-] quoted.
std::string ShellWord(const std::string& w) {
  if (!w.empty() && w.find_first_not_of("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"
                                        "0123456789/._,=:+-") == std::string::npos)
    return w;
  std::string q = "'";
  for (char c : w) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

// A section's notes: what was left out or could not be made, shown in the page and on stderr.
struct Notes {
  std::string section;
  std::vector<std::string> items;
  void Add(const std::string& s) {
    if (items.size() < 50) items.push_back(s);
    if (items.size() == 50) items.push_back("(further notes left out)");
    std::fprintf(stderr, "bbq report: %s: %s\n", section.c_str(), s.c_str());
  }
  std::string ToHtml() const {
    if (items.empty()) return "";
    std::string o = "<div class=\"notes\"><b>Notes</b><ul>";
    for (const auto& s : items) o += "<li>" + Html(s) + "</li>";
    return o + "</ul></div>\n";
  }
};

// ---------------------------------------------------------------------------------------------
// Checked reading. An input file that cannot be used throws BadInput (caught per section and
// shown as its note); a bad value in a row leaves the row out with a note.

class BadInput : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

std::string ReadInput(const fs::path& p, const std::string& what) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) throw BadInput(p.string() + ": no " + what + " (not a file)");
  const auto size = fs::file_size(p, ec);
  if (ec) throw BadInput(p.string() + ": cannot read the " + what + ": " + ec.message());
  if (size > kMaxFileBytes)
    throw BadInput(p.string() + ": the " + what + " is larger than " +
                   std::to_string(kMaxFileBytes >> 20) + " MiB; not read");
  try {
    return ReadTextFile(p.string(), what);
  } catch (const IoError& e) {
    throw BadInput(e.what());
  }
}

json ReadJson(const fs::path& p, const std::string& what) {
  const std::string text = ReadInput(p, what);  // the size limit; BadInput if unreadable
  try {
    return ParseJsonObject(text, p.string(), what);
  } catch (const UsageError& e) {
    throw BadInput(e.what());
  }
}

// A finite number at j[key] in [lo, hi], else nothing.
std::optional<double> JNum(const json& j, const std::string& key, double lo = -1e12,
                           double hi = 1e12) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_number()) return std::nullopt;
  const double v = j[key].get<double>();
  if (!std::isfinite(v) || v < lo || v > hi) return std::nullopt;
  return v;
}
std::optional<std::string> JStr(const json& j, const std::string& key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_string()) return std::nullopt;
  return j[key].get<std::string>();
}
std::optional<bool> JBool(const json& j, const std::string& key) {
  if (!j.is_object() || !j.contains(key) || !j[key].is_boolean()) return std::nullopt;
  return j[key].get<bool>();
}
const json& JObj(const json& j, const std::string& key) {
  static const json kNull;
  return j.is_object() && j.contains(key) && j[key].is_object() ? j[key] : kNull;
}

// A CSV file as io/csv.h reads it (RFC 4180: quoted fields may hold commas, quotes and line
// breaks; LF or CRLF), at most kMaxRows rows.
struct Csv {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  std::vector<size_t> lines;  // the line each row starts on (1-based)
  std::map<std::string, size_t> column;
};

// An unterminated quote is a note (the rows before it are read); no header or a repeated
// column name makes the file unusable.
Csv ParseCsv(const std::string& text, const std::string& name, Notes& notes) {
  CsvRead read = ReadCsv(text, name, kMaxRows + 1);
  if (!read.problem.empty()) notes.Add(read.problem);
  if (read.records.empty()) throw BadInput(name + ": empty (no header row)");
  Csv csv;
  csv.header = std::move(read.records[0].cells);
  for (size_t r = 1; r < read.records.size(); ++r) {
    csv.rows.push_back(std::move(read.records[r].cells));
    csv.lines.push_back(read.records[r].line);
  }
  if (read.truncated)
    notes.Add(name + ": only the first " + std::to_string(kMaxRows) + " rows are read");
  for (size_t c = 0; c < csv.header.size(); ++c)
    if (!csv.column.emplace(csv.header[c], c).second)
      throw BadInput(name + ": column '" + csv.header[c] + "' appears twice in the header");
  return csv;
}

// One row's cells by column name, with checked numbers; the first bad value is kept as the
// reason the row is left out.
class Row {
 public:
  Row(const Csv& csv, size_t r, std::string name)
      : csv_(csv), cells_(csv.rows[r]), line_(csv.lines[r]), name_(std::move(name)) {}
  size_t line() const { return line_; }
  const std::string& problem() const { return problem_; }
  bool Has(const std::string& col) const { return csv_.column.count(col) > 0; }
  std::string Text(const std::string& col) const {
    const auto it = csv_.column.find(col);
    return it != csv_.column.end() && it->second < cells_.size() ? cells_[it->second] : "";
  }
  // The cell as a number in [lo, hi]; empty: nothing (a missing value); bad: nothing and the
  // row's problem is set.
  std::optional<double> Num(const std::string& col, double lo, double hi) {
    const std::string t = Text(col);
    if (t.empty()) return std::nullopt;
    try {
      return ParseNumber(t, name_ + ":" + std::to_string(line_) + ": " + col,
                         NumberRange{lo, hi, "", false});
    } catch (const UsageError& e) {
      if (problem_.empty()) problem_ = e.what();
      return std::nullopt;
    }
  }
  // A required number: missing is a problem too.
  double Need(const std::string& col, double lo, double hi) {
    const auto v = Num(col, lo, hi);
    if (!v && problem_.empty())
      problem_ = name_ + ":" + std::to_string(line_) + ": " + col + " is empty";
    return v.value_or(0.0);
  }
  // 0/1 or true/false.
  bool Bool(const std::string& col) {
    const std::string t = Text(col);
    if (t == "1" || t == "true") return true;
    if (t == "0" || t == "false" || t.empty()) return false;
    if (problem_.empty())
      problem_ = name_ + ":" + std::to_string(line_) + ": " + col + " '" + t +
                 "' is invalid; allowed: 0, 1, true, false";
    return false;
  }

 private:
  const Csv& csv_;
  const std::vector<std::string>& cells_;
  size_t line_;
  std::string name_, problem_;
};

// One row of a batch's results.csv (the contract of helper_common.md).
struct Result {
  std::string id, cause, error;
  size_t line = 0;
  bool success = false;
  double ball_x = 0, ball_z = 0, target_x = 0, target_z = 0;
  double target_y = 0;  // the lateral column (absent in an older results.csv: 0)
  std::optional<double> latency_ms, landing_x, landing_y, error_m, takeoff_pos;
  std::map<std::string, double> rand;
};

struct Results {
  std::vector<Result> rows;
  std::vector<std::string> factors;  // rand_<name> columns with a usable name, in file order
  size_t left_out = 0, skipped = 0;
};

Results ReadResults(const fs::path& path, Notes& notes) {
  const std::string name = path.string();
  const Csv csv = ParseCsv(ReadInput(path, "batch results"), name, notes);
  for (const char* need : {"id", "success", "landing_error_m", "target_x"})
    if (!csv.column.count(need))
      throw BadInput(name + ": no column '" + std::string(need) +
                     "' (expected the results.csv of `bbq batch`)");
  Results res;
  for (const std::string& h : csv.header) {
    if (h.rfind(kRandPrefix, 0) != 0) continue;
    const std::string f = h.substr(kRandPrefix.size());
    const bool ok = !f.empty() && f.size() <= 64 &&
                    f.find_first_not_of(
                        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                        "0123456789_") == std::string::npos;
    if (!ok) {
      notes.Add(name + ": column '" + h + "' is not a factor name ([A-Za-z0-9_], 1-64); left out");
    } else if (res.factors.size() == kMaxFactors) {
      notes.Add(name + ": more than " + std::to_string(kMaxFactors) + " factors; '" + h +
                "' and further ones left out");
      break;
    } else {
      res.factors.push_back(f);
    }
  }
  std::set<std::string> ids;
  for (size_t r = 0; r < csv.rows.size(); ++r) {
    Row row(csv, r, name);
    Result x;
    x.line = row.line();
    x.id = row.Text("id");
    x.cause = row.Text("failure_cause");
    x.error = row.Text("error");
    // An empty failure_cause is a row of the case file the batch skipped (system/batch_results.h):
    // not an episode.
    if (x.cause.empty() && row.Has("failure_cause")) {
      ++res.skipped;
      notes.Add(name + ":" + std::to_string(x.line) + ": a case-file row the batch skipped (" +
                x.error.substr(0, 200) + "); not an episode");
      continue;
    }
    std::string problem = CaseIdProblem(x.id);
    if (!problem.empty()) problem = name + ":" + std::to_string(x.line) + ": id: " + problem;
    if (problem.empty() && !ids.insert(x.id).second)
      problem = name + ":" + std::to_string(x.line) + ": id '" + x.id + "' appears twice";
    x.success = row.Bool("success");
    constexpr double kPos = 1e3;  // m: far beyond any episode
    x.ball_x = row.Num("ball_x", -kPos, kPos).value_or(0.0);
    x.ball_z = row.Num("ball_z", -kPos, kPos).value_or(0.0);
    x.target_x = row.Need("target_x", -kPos, kPos);
    x.target_z = row.Num("target_z", -kPos, kPos).value_or(0.0);
    x.target_y = row.Num("target_y", -kPos, kPos).value_or(0.0);
    x.latency_ms = row.Num("latency_ms", 0.0, 1e3);
    x.landing_x = row.Num("landing_x", -kPos, kPos);
    x.landing_y = row.Num("landing_y", -kPos, kPos);
    x.error_m = row.Num("landing_error_m", 0.0, kPos);
    x.takeoff_pos = row.Num("takeoff_position_error_m", 0.0, kPos);
    for (const std::string& f : res.factors)
      if (const auto v = row.Num(RandColumn(f), -1e9, 1e9)) x.rand[f] = *v;
    if (problem.empty()) problem = row.problem();
    if (problem.empty() && x.success && !x.error_m)
      problem = name + ":" + std::to_string(x.line) + ": a success without a landing error";
    if (!problem.empty()) {
      ++res.left_out;
      notes.Add(problem + "; row left out");
      continue;
    }
    // A cause outside the contract's list is shown as it is (escaped), counted as such.
    if (x.cause.empty()) x.cause = x.success ? "none" : "unknown";
    // "unknown": a summary without a cause (system/batch_results.h), success or not.
    if ((x.success && x.cause != "none" && x.cause != "unknown") ||
        (!x.success && x.cause == "none")) {
      ++res.left_out;
      notes.Add(name + ":" + std::to_string(x.line) + ": success " + (x.success ? "1" : "0") +
                " with failure_cause '" + x.cause + "'; row left out");
      continue;
    }
    res.rows.push_back(std::move(x));
  }
  return res;
}

// ---------------------------------------------------------------------------------------------
// Statistics.

// The batch's own statistics (system/batch_results.h), so the page and summary.json agree.
double Quantile(std::vector<double> v, double p) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  return bbq::Quantile(v, p);
}

// Wilson score interval (95 %) of k successes in n.
std::pair<double, double> Wilson(size_t k, size_t n) {
  if (n == 0) return {0.0, 1.0};
  double lo = 0, hi = 1;
  WilsonInterval(k, n, 1.959963984540054, &lo, &hi);
  return {lo, hi};
}

std::string Pct(double x) {
  return Fmt("%.1f %%", 100.0 * x);
}
std::string Cm(std::optional<double> m) {
  return m ? Fmt("%.1f cm", 100.0 * *m) : "–";
}

// ---------------------------------------------------------------------------------------------
// Plots: gnuplot's svg terminal in a scratch folder, the SVG inlined (its ids prefixed so that
// several plots can share the page).

class Plotter {
 public:
  explicit Plotter(fs::path scratch) : scratch_(std::move(scratch)) {}

  // The <figure> of one plot: `setup` is the gnuplot script after the terminal line (made by
  // code: numbers and fixed words, names checked by the readers), `data` its data files.
  std::string Figure(const std::string& name, int w, int h, const std::string& setup,
                     const std::vector<PlotData>& data, const std::string& caption, Notes& notes) {
    const std::string stem = "p" + std::to_string(++count_);
    const std::string script = "set terminal svg size " + std::to_string(w) + "," +
                               std::to_string(h) +
                               " noenhanced font 'sans,11' background '#ffffff'\n"
                               "set output '" +
                               stem + ".svg'\n" + setup;
    std::string svg;
    try {
      if (!gnuplot_error_.empty()) throw StartError(gnuplot_error_);
      RenderPlot(scratch_.string(), stem, script, data, "svg");
      svg = ReadTextFile((scratch_ / (stem + ".svg")).string(), "plot");
    } catch (const StartError& e) {
      gnuplot_error_ = e.what();  // not installed: one note per plot, no further attempts
      notes.Add("plot '" + caption + "' not made: " + e.what());
      return "<figure class=\"plot missing\" data-plot=\"" + name + "\"><p>plot not made (" +
             Html(e.what()) + ")</p><figcaption>" + Html(caption) + "</figcaption></figure>\n";
    } catch (const std::runtime_error& e) {
      notes.Add("plot '" + caption + "' not made: " + e.what());
      return "<figure class=\"plot missing\" data-plot=\"" + name + "\"><p>plot not made (" +
             Html(e.what()) + ")</p><figcaption>" + Html(caption) + "</figcaption></figure>\n";
    }
    const size_t at = svg.find("<svg");
    if (at == std::string::npos) {
      notes.Add("plot '" + caption + "': gnuplot wrote no SVG");
      return "";
    }
    svg = svg.substr(at);
    // Prefix the ids (gnuplot names them gp..., gnuplot_canvas) and every reference to them.
    const std::string pre = stem + "_";
    for (const char* from : {"id='gp", "id=\"gp", "#gp"}) {
      const std::string f(from);
      const std::string t = f.substr(0, f.size() - 2) + pre + "gp";
      for (size_t p = svg.find(f); p != std::string::npos; p = svg.find(f, p + t.size()))
        svg.replace(p, f.size(), t);
    }
    const std::string canvas = "id=\"gnuplot_canvas\"";
    if (const size_t p = svg.find(canvas); p != std::string::npos)
      svg.replace(p, canvas.size(), "id=\"" + stem + "_canvas\"");
    return "<figure class=\"plot\" data-plot=\"" + name + "\">" + svg + "<figcaption>" +
           Html(caption) + "</figcaption></figure>\n";
  }

 private:
  fs::path scratch_;
  int count_ = 0;
  std::string gnuplot_error_;
};

std::string G(double x) {
  return Fmt("%.9g", x);
}

// ---------------------------------------------------------------------------------------------
// Sections.

struct Context {
  fs::path dir;  // the evaluation folder as given
  fs::path abs;  // the same, absolute (for the commands shown)
  Plotter* plot;
  fs::path scratch;
};

std::string Table(const std::vector<std::string>& head,
                  const std::vector<std::vector<std::string>>& rows, const char* cls = "") {
  std::string o = std::string("<table class=\"") + cls + "\"><thead><tr>";
  for (const auto& h : head) o += "<th>" + h + "</th>";
  o += "</tr></thead><tbody>";
  for (const auto& r : rows) {
    o += "<tr>";
    for (const auto& c : r) o += "<td>" + c + "</td>";
    o += "</tr>";
  }
  return o + "</tbody></table>\n";
}

// One case of a grid: its release point, its target and whether it succeeded.
struct GridCase {
  double bx, bz, tx, tz;
  bool ok;
};

// Success over the grid as two maps: per target (over all release points) and per release
// point (over all targets). Each axis is cut into at most 10 equal bins over its range (a
// grid's values, 10 or fewer per axis, fall one to a bin); a cell is drawn at the mean of its
// cases, coloured by its success share. `what`: "solved" or "success"; `name`: the plots'
// prefix.
std::string SuccessMaps(const Context& cx, const std::string& name,
                        const std::vector<GridCase>& cases, const std::string& what,
                        const std::string& caption_tail, Notes& notes) {
  // The cells of one map: the bin of (x, z) -> sums of x, z, successes and cases.
  auto cells = [&](auto x_of, auto z_of, const std::string& data) {
    auto bins = [&](auto of, double* lo, double* hi) {
      std::set<double> values;
      for (const GridCase& c : cases) values.insert(of(c));
      *lo = *values.begin(), *hi = *values.rbegin();
      return std::min<int>(10, static_cast<int>(values.size()));
    };
    double x0, x1, z0, z1;
    const int nx = bins(x_of, &x0, &x1), nz = bins(z_of, &z0, &z1);
    auto bin = [](double v, double lo, double hi, int n) {
      return hi > lo ? std::clamp(static_cast<int>((v - lo) / (hi - lo) * n), 0, n - 1) : 0;
    };
    std::map<std::pair<int, int>, std::array<double, 4>> sums;
    for (const GridCase& c : cases) {
      auto& s = sums[{bin(x_of(c), x0, x1, nx), bin(z_of(c), z0, z1, nz)}];
      s[0] += x_of(c), s[1] += z_of(c), s[2] += c.ok, s[3] += 1;
    }
    PlotData d{data, {"x", "z", "rate"}, {}};
    for (const auto& [k, s] : sums) d.rows.push_back({s[0] / s[3], s[1] / s[3], 100 * s[2] / s[3]});
    return d;
  };
  if (cases.empty()) return "";
  const PlotData dt = cells([](const GridCase& c) { return c.tx; },
                            [](const GridCase& c) { return c.tz; }, name + "_by_target");
  const PlotData db = cells([](const GridCase& c) { return c.bx; },
                            [](const GridCase& c) { return c.bz; }, name + "_by_release");
  const std::string common =
      "set cbrange [0:100]\nset cblabel '" + what +
      " [%]'\nset palette defined (0 '#d62728', 50 "
      "'#ffdd57', 100 '#2ca02c')\nset grid\nset key off\nset offsets 0.05,0.05,0.05,0.05\n";
  std::string o = "<div class=\"row\">";
  o += cx.plot->Figure(name + "-by-target", 460, 360,
                       common + "set title '" + what +
                           " per target (over all ball positions)'\n"
                           "set xlabel 'target x [m]'\nset ylabel 'target z [m]'\n"
                           "plot '" +
                           dt.name + ".dat' using 1:2:3 with points pt 5 ps 3 lc palette\n",
                       {dt}, "Success over the grid" + caption_tail + ": by desired landing point",
                       notes);
  o += cx.plot->Figure(name + "-by-release", 460, 360,
                       common + "set title '" + what +
                           " per release point (over all targets)'\n"
                           "set xlabel 'ball x [m]'\nset ylabel 'ball z [m]'\n"
                           "plot '" +
                           db.name + ".dat' using 1:2:3 with points pt 5 ps 3 lc palette\n",
                       {db}, "Success over the grid" + caption_tail + ": by ball release point",
                       notes);
  return o + "</div>\n";
}

// planner/: `bbq bench planner --out` (grid mode).
std::string PlannerSection(const Context& cx, Notes& notes) {
  const fs::path d = cx.dir / "planner";
  const json summary = ReadJson(d / "summary.json", "planner bench summary");
  // cases.jsonl: one plan per line; the grid cases carry "ball", "target" and "run".
  const std::string text = ReadInput(d / "cases.jsonl", "planner bench cases");
  struct Case {
    double bx, bz, tx, tz;
    bool solved;
    double ms;
  };
  std::map<std::string, std::vector<Case>> runs;
  std::vector<std::string> run_order;
  size_t line_no = 0, bad = 0;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const json j = json::parse(line, nullptr, false);
    auto pair = [&](const char* key, double* a, double* b) {
      if (!j.is_object() || !j.contains(key) || !j[key].is_array() || j[key].size() != 2 ||
          !j[key][0].is_number() || !j[key][1].is_number())
        return false;
      *a = j[key][0].get<double>(), *b = j[key][1].get<double>();
      return std::isfinite(*a) && std::isfinite(*b) && std::abs(*a) < 1e3 && std::abs(*b) < 1e3;
    };
    Case c{};
    const auto run = JStr(j, "run");
    const auto status = JStr(j, "status");
    const auto ms = JNum(j, "solve_ms", 0.0, 1e7);
    const bool ok = !j.is_discarded() && run && status && run->size() <= 16 &&
                    run->find_first_not_of("abcdefghijklmnopqrstuvwxyz") == std::string::npos &&
                    pair("ball", &c.bx, &c.bz) && pair("target", &c.tx, &c.tz) &&
                    (*status != "solved" || ms);
    if (!ok) {
      if (++bad <= 5)
        notes.Add(d.string() + "/cases.jsonl:" + std::to_string(line_no) +
                  ": not a grid case (run, status, solve_ms, ball, target); left out");
      continue;
    }
    c.solved = *status == "solved" && JStr(j, "solver").value_or(*run) == *run;
    c.ms = ms.value_or(0.0);
    if (!runs.count(*run)) run_order.push_back(*run);
    runs[*run].push_back(c);
  }
  if (bad > 5) notes.Add(std::to_string(bad) + " lines of cases.jsonl left out in all");
  if (runs.empty()) throw BadInput(d.string() + "/cases.jsonl: no grid cases");

  std::string o;
  // The figures side by side: the paper's NLP test and ours, per solver.
  std::vector<std::vector<std::string>> rows;
  rows.push_back({"paper (IPOPT via CasADi, i7-8550U)", "10000", Pct(kPaperSuccessRate),
                  "~" + Fmt("%.0f", kPaperMeanSolveMs) + " ms", "most ~80 ms",
                  "&lt; " + Fmt("%.0f", kPaperMaxSolveMs) + " ms"});
  for (const std::string& r : run_order) {
    const auto& v = runs[r];
    std::vector<double> ms;
    for (const Case& c : v)
      if (c.solved) ms.push_back(c.ms);
    double mean = 0;
    for (double x : ms) mean += x / ms.size();
    const auto ci = Wilson(ms.size(), v.size());
    rows.push_back({"ours: " + Html(r) + ", cold start", std::to_string(v.size()),
                    Pct(double(ms.size()) / v.size()) + " <span class=\"ci\">[" + Pct(ci.first) +
                        ", " + Pct(ci.second) + "]</span>",
                    ms.empty() ? "–" : Fmt("%.2f ms", mean),
                    ms.empty() ? "–" : "median " + Fmt("%.2f ms", Quantile(ms, 0.5)),
                    ms.empty() ? "–" : Fmt("%.2f ms", Quantile(ms, 1.0))});
  }
  o += Table({"planner", "cases", "solved (95 % CI)", "mean solve", "typical", "max"}, rows);
  const json& machine = JObj(summary, "machine");
  if (const auto cpu = JStr(machine, "cpu"))
    o += "<p class=\"small\">our machine: " + Html(*cpu) + ", " +
         (JNum(machine, "cores", 0, 1e6) ? Fmt("%.0f", *JNum(machine, "cores")) : "?") +
         " cores; times are elapsed per solved case (the bench's summary.json has CPU "
         "times).</p>\n";

  // Success over the grid: per target cell (over all ball positions) and per ball cell.
  const std::string first = run_order.front();
  std::vector<GridCase> grid;
  for (const Case& c : runs[first]) grid.push_back({c.bx, c.bz, c.tx, c.tz, c.solved});
  o += SuccessMaps(cx, "planner", grid, "solved", " (" + first + ")", notes);

  // The solve-time histogram, log-spaced bins, with the paper's times marked.
  constexpr int kBinsPerDecade = 10;
  const double l0 = -2.0, l1 = std::log10(300.0);  // 0.01 ms .. 300 ms
  const int bins = static_cast<int>(std::ceil((l1 - l0) * kBinsPerDecade));
  std::vector<std::string> cols = {"bin_ms"};
  for (const auto& r : run_order) cols.push_back(r);
  PlotData dh{"solve_hist", cols, {}};
  std::vector<std::vector<double>> h(run_order.size(), std::vector<double>(bins, 0.0));
  for (size_t s = 0; s < run_order.size(); ++s)
    for (const Case& c : runs[run_order[s]])
      if (c.solved) {
        const int b = static_cast<int>((std::log10(std::max(c.ms, 1e-2)) - l0) * kBinsPerDecade);
        h[s][std::clamp(b, 0, bins - 1)] += 1;
      }
  for (int b = 0; b < bins; ++b) {
    std::vector<double> row = {std::pow(10.0, l0 + (b + 0.5) / kBinsPerDecade)};
    for (const auto& hs : h) row.push_back(hs[b]);
    dh.rows.push_back(row);
  }
  static const char* kColours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  std::string s =
      "set logscale x\nset xrange [0.01:300]\nset xlabel 'solve time per solved case [ms] (log "
      "scale)'\nset ylabel 'cases'\nset grid\nset key top left\n"
      "set style fill transparent solid 0.4 noborder\n"
      "set arrow from " +
      G(kPaperShowcaseSolveMs) + ", graph 0 to " + G(kPaperShowcaseSolveMs) +
      ", graph 1 nohead lw 2 dt 2 lc rgb '#000000'\n"
      "set label 'paper: ~60 ms' at " +
      G(kPaperShowcaseSolveMs) +
      ", graph 0.92 right offset -0.5,0\n"
      "set arrow from " +
      G(kPaperMaxSolveMs) + ", graph 0 to " + G(kPaperMaxSolveMs) +
      ", graph 1 nohead lw 1 dt 3 lc rgb '#555555'\n"
      "set label 'paper max 120 ms' at " +
      G(kPaperMaxSolveMs) + ", graph 0.80 left offset 0.3,0 font ',9'\nplot ";
  for (size_t i = 0; i < run_order.size(); ++i)
    s += std::string(i ? ", " : "") + "'solve_hist.dat' using 1:" + std::to_string(i + 2) +
         " with steps lw 2 lc rgb '" + kColours[i % 4] + "' title 'ours: " + run_order[i] + "'";
  s += "\n";
  o += cx.plot->Figure("planner-solve-time", 900, 420, s, {dh},
                       "Solve time over the grid against the paper's ~60 ms (paper Fig. 5)", notes);
  return o;
}

// Landing-error bars of a set of results, with the 10 cm circle.
std::string ErrorBars(const Context& cx, const std::vector<Result>& rows, const std::string& name,
                      const std::string& caption, Notes& notes) {
  PlotData d{name, {"i", "error_cm", "success"}, {}};
  std::string xt = "set xtics rotate by 30 right font ',9' (";
  for (size_t i = 0; i < rows.size(); ++i) {
    // Ids are checked (CaseIdProblem: [A-Za-z0-9._-]), so safe inside a quoted gnuplot string.
    xt += std::string(i ? ", " : "") + "'" + rows[i].id + "' " + std::to_string(i);
    d.rows.push_back(
        {double(i), rows[i].error_m ? 100.0 * *rows[i].error_m : 0.0, rows[i].success ? 1.0 : 0.0});
  }
  xt += ")\n";
  const std::string s =
      xt +
      "set ylabel 'landing error [cm]'\nset grid ytics\nset key top left\nset yrange [0:*]\n"
      "set xrange [-0.7:" +
      G(rows.size() - 0.3) +
      "]\nset boxwidth 0.7\n"
      "set style fill solid 0.7 border -1\n"
      "plot '" +
      name +
      ".dat' using 1:($3 > 0 ? $2 : 1/0) with boxes lc rgb '#2ca02c' "
      "title 'success', '' using 1:($3 > 0 ? 1/0 : $2) with boxes lc rgb '#d62728' "
      "title 'no success', " +
      G(100 * kLandingRadiusM) +
      " with lines lw 2 dt 2 lc rgb '#000000' title 'paper: within 10 cm'\n";
  return cx.plot->Figure(name, 900, 420, s, {d}, caption, notes);
}

// table1/: the Table I batch.
std::string Table1Section(const Context& cx, Notes& notes) {
  const fs::path d = cx.dir / "table1";
  const Results res = ReadResults(d / "results.csv", notes);
  if (res.rows.empty()) throw BadInput((d / "results.csv").string() + ": no usable rows");
  size_t within = 0, success = 0;
  std::vector<double> errs;
  std::vector<std::vector<std::string>> rows;
  for (const Result& r : res.rows) {
    within += r.error_m && *r.error_m <= kLandingRadiusM;
    success += r.success;
    if (r.error_m) errs.push_back(*r.error_m);
    rows.push_back({Html(r.id), Fmt("%.2f", r.ball_x), Fmt("%.2f", r.ball_z),
                    Fmt("%.2f", r.target_x), r.latency_ms ? Fmt("%.0f", *r.latency_ms) : "–",
                    Cm(r.error_m), Cm(r.takeoff_pos),
                    r.success ? "<span class=\"ok\">yes</span>"
                              : "<span class=\"bad\">no</span> (" + Html(r.cause) + ")"});
  }
  std::string o =
      "<p>The paper's Table I: 7 cases on the real Aliengo, ball released at rest at "
      "z = 1.56 m from x = 0, 0.25, 0.4 m, targets 0.5-2.0 m; every landing within a "
      "10 cm circle around the target (about 8 ms loop latency).</p>\n";
  o += Table({"", "cases", "landed within 10 cm", "median error", "max error"},
             {{"paper (real robot)", "7", "7 of 7", "–", "&lt; 10 cm"},
              {"ours (simulation)", std::to_string(res.rows.size()),
               std::to_string(within) + " of " + std::to_string(res.rows.size()) + " (" +
                   std::to_string(success) + " successes)",
               errs.empty() ? "–" : Cm(Quantile(errs, 0.5)),
               errs.empty() ? "–" : Cm(Quantile(errs, 1.0))}});
  // The paper's layout: one line per (release x, desired x), one column per loop latency.
  std::vector<std::pair<double, double>> keys;
  std::set<double> latencies;
  std::map<std::pair<std::pair<double, double>, double>, const Result*> cell;
  for (const Result& r : res.rows) {
    const std::pair<double, double> key{r.ball_x, r.target_x};
    if (std::find(keys.begin(), keys.end(), key) == keys.end()) keys.push_back(key);
    const double lat = r.latency_ms.value_or(-1.0);
    latencies.insert(lat);
    cell.emplace(std::make_pair(key, lat), &r);
  }
  std::vector<std::string> head = {"released x<sub>b</sub><sup>0</sup> [m]",
                                   "desired x<sub>b</sub><sup>des</sup> [m]",
                                   "paper (real robot, ~8 ms)"};
  for (double lat : latencies)
    head.push_back(lat < 0 ? "ours (config latency)" : "ours, " + Fmt("%.0f", lat) + " ms");
  std::vector<std::vector<std::string>> grid;
  for (const auto& key : keys) {
    std::vector<std::string> line = {Fmt("%.2f", key.first), Fmt("%.2f", key.second),
                                     "within 10 cm"};
    for (double lat : latencies) {
      const auto it = cell.find({key, lat});
      if (it == cell.end()) {
        line.push_back("–");
      } else {
        const Result& r = *it->second;
        const bool in = r.error_m && *r.error_m <= kLandingRadiusM;
        line.push_back(std::string("<span class=\"") + (in ? "ok" : "bad") + "\">" + Cm(r.error_m) +
                       "</span>" + (r.success ? "" : " (" + Html(r.cause) + ")"));
      }
    }
    grid.push_back(line);
  }
  o += Table(head, grid);
  o += ErrorBars(cx, res.rows, "table1-errors",
                 "Table I: landing error per case against the paper's 10 cm", notes);
  o += Table({"id", "ball x [m]", "ball z [m]", "target x [m]", "latency [ms]", "landing error",
              "take-off position error", "success"},
             rows, "small");
  return o;
}

bool IsPng(const std::string& bytes) {
  return bytes.size() > 8 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

std::string ImageFigure(const std::string& name, const std::string& png, const std::string& alt,
                        const std::string& caption) {
  return "<figure class=\"image\" data-plot=\"" + name + "\"><img alt=\"" + Html(alt) +
         "\" src=\"data:image/png;base64," + Base64(png) + "\"><figcaption>" + Html(caption) +
         "</figcaption></figure>\n";
}

// A PNG file of the episode folder, checked, as a figure (or a note).
std::string EmbedPng(const fs::path& p, const std::string& name, const std::string& caption,
                     Notes& notes) {
  std::error_code ec;
  if (!fs::is_regular_file(p, ec)) {
    notes.Add(p.string() + ": not there (" + caption + " not shown)");
    return "<p class=\"missing\">" + Html(caption) + ": " + Html(p.string()) +
           " is not there.</p>\n";
  }
  const auto size = fs::file_size(p, ec);
  std::string bytes;
  if (!ec && size <= kMaxImageBytes) {
    std::ifstream f(p, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  if (!IsPng(bytes)) {
    notes.Add(p.string() + ": not a PNG image (or larger than 32 MiB); not shown");
    return "<p class=\"missing\">" + Html(caption) + ": " + Html(p.string()) +
           " is not a PNG image.</p>\n";
  }
  return ImageFigure(name, bytes, caption, caption);
}

// One frame of `video` at `t` seconds as PNG bytes (ffmpeg to a file in the scratch folder);
// empty if there is none (past the end, not a video). The time limit guards a hostile file.
std::string Still(const Context& cx, const fs::path& video, double t, int k, std::string* why) {
  const fs::path out = cx.scratch / ("still" + std::to_string(k) + ".png");
  const fs::path log = cx.scratch / ("still" + std::to_string(k) + ".log");
  ProcessOptions o;
  o.cwd = cx.scratch.string();
  o.err = Redirect::File(log.string());
  std::unique_ptr<Process> ffmpeg;
  try {  // no ffmpeg: no still (a note), not the end of the report
    ffmpeg = std::make_unique<Process>(
        std::vector<std::string>{"ffmpeg", "-nostdin", "-y", "-loglevel", "error", "-ss",
                                 Fmt("%.3f", t), "-i", fs::absolute(video).string(), "-frames:v",
                                 "1", "-f", "image2", "-c:v", "png", out.string()},
        o);
  } catch (const StartError& e) {
    *why = e.what();
    return "";
  }
  bool timed_out = false;
  const int status = ffmpeg->WaitFor(30.0, &timed_out);
  std::error_code ec;
  std::string bytes;
  if (fs::is_regular_file(out, ec) && fs::file_size(out, ec) <= kMaxImageBytes) {
    std::ifstream f(out, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(f), {});
  }
  if (status != 0 || !IsPng(bytes)) {
    *why = timed_out
               ? "ffmpeg took longer than 30 s"
               : "ffmpeg exit status " + std::to_string(status) + ": " + LogHead(log.string());
    return "";
  }
  return bytes;
}

// episode/: one `bbq sim --out` folder.
std::string EpisodeSection(const Context& cx, Notes& notes) {
  const fs::path d = cx.dir / "episode";
  const json s = ReadJson(d / "summary.json", "episode summary");
  const auto release = JNum(s, "release_time", 0.0, 1e4);
  const auto t_jump = JNum(s, "t_jump", -1e4, 1e4), t_takeoff = JNum(s, "t_takeoff", -1e4, 1e4),
             t_hit = JNum(s, "t_hit", -1e4, 1e4), t_land = JNum(s, "t_landing", -1e4, 1e4);
  const auto err = JNum(s, "landing_error_m", 0.0, 1e3);
  const auto sim_time = JNum(s, "sim_time", 0.0, 1e4);
  double solve_ms = -1;
  if (const auto v = JNum(JObj(s, "plan"), "solve_ms", 0.0, 1e7)) solve_ms = *v;
  std::string request = "?";
  const json& rs = JObj(s, "release_state");
  if (rs.contains("position") && rs["position"].is_array() && rs["position"].size() == 3 &&
      rs["position"][0].is_number() && rs["position"][2].is_number() && s.contains("target") &&
      s["target"].is_array() && s["target"].size() == 2 && s["target"][0].is_number() &&
      s["target"][1].is_number()) {
    const double v[4] = {rs["position"][0].get<double>(), rs["position"][2].get<double>(),
                         s["target"][0].get<double>(), s["target"][1].get<double>()};
    if (std::all_of(v, v + 4, [](double x) { return std::isfinite(x) && std::abs(x) < 1e3; }))
      request = "ball released at (" + Fmt("%.2f", v[0]) + ", " + Fmt("%.2f", v[1]) +
                ") m, target x = " + Fmt("%.2f", v[2]) + " m, z = " + Fmt("%.2f", v[3]) + " m";
  }
  auto ms = [](std::optional<double> t) { return t ? Fmt("%.0f ms", 1e3 * *t) : "–"; };
  const auto success = JBool(s, "success");
  std::string o = "<p>Ours: " + Html(request) +
                  ". The paper's Figs. 6-7: ball at (0, 1.56) m, "
                  "target 2.5 m, on the real robot.</p>\n";
  o += Table(
      {"", "NLP solve", "jump after release", "take-off after release", "hit after release",
       "landing error", "success"},
      {{"paper (real robot)", "~60 ms", Fmt("%.0f ms", 1e3 * (kPaperJumpS - kPaperReleaseS)),
        Fmt("%.0f ms", 1e3 * (kPaperTakeoffS - kPaperReleaseS)), "–", "&lt; 10 cm", "yes"},
       {"ours (simulation)", solve_ms >= 0 ? Fmt("%.2f ms", solve_ms) : "–", ms(t_jump),
        ms(t_takeoff), ms(t_hit), Cm(err),
        success ? (*success ? "<span class=\"ok\">yes</span>" : "<span class=\"bad\">no</span>")
                : "?"}});
  o += EmbedPng(d / "trajectory.png", "episode-fig6",
                "Fig. 6: planned vs achieved CoM, pitch and pitch rate", notes);
  o += EmbedPng(d / "grf.png", "episode-fig7", "Fig. 7: commanded ground reaction forces", notes);

  // Stills at the moments of the episode (video time = simulation time: frames from t = 0).
  const fs::path video = d / "video.mp4";
  std::error_code ec;
  if (!fs::is_regular_file(video, ec)) {
    notes.Add(video.string() + ": not there (no stills; run bbq sim with --video)");
    o += "<p class=\"missing\">No video: " + Html(video.string()) + " is not there.</p>\n";
    return o;
  }
  std::vector<std::pair<std::string, double>> moments;
  if (release) {
    if (t_jump) moments.push_back({"jump", *release + *t_jump});
    if (t_takeoff) moments.push_back({"take-off", *release + *t_takeoff});
    if (t_hit) moments.push_back({"hit", *release + *t_hit});
    if (t_hit)
      moments.push_back(
          {"after the hit", *release + (t_land ? 0.5 * (*t_hit + *t_land) : *t_hit + 0.3)});
  }
  if (moments.size() < 3 && sim_time)
    for (double f : {0.3, 0.5, 0.7, 0.9})
      moments.push_back({Fmt("t = %.2f s", f * *sim_time), f * *sim_time});
  if (moments.empty()) moments = {{"t = 1 s", 1.0}, {"t = 2 s", 2.0}, {"t = 3 s", 3.0}};
  o += "<div class=\"stills\">";
  int k = 0, made = 0;
  for (const auto& [label, t] : moments) {
    std::string why;
    const std::string png = Still(cx, video, std::max(0.0, t), ++k, &why);
    if (png.empty()) {
      notes.Add(video.string() + ": no still at " + Fmt("%.3f s", t) + " (" + label + "): " + why);
      continue;
    }
    ++made;
    o += ImageFigure("episode-still-" + std::to_string(k), png, "still: " + label,
                     label + Fmt(" (%.3f s)", t));
  }
  o += "</div>\n";
  if (made == 0) o += "<p class=\"missing\">No still could be taken from the video.</p>\n";
  return o;
}

// A section of one `bbq batch` folder: what it is measured against and which figures it has.
struct BatchView {
  std::string folder;  // DIR/<folder>; also the prefix of its plots' names
  std::vector<std::vector<std::string>> reference;  // the table's rows above ours (HTML)
  double goal = 0;                                  // the issue's goal for the success share
  bool factors = false;    // success against each randomised factor (rand_* columns)
  bool grid_maps = false;  // success by target and by release point (SuccessMaps)
  size_t max_listed = kMaxListedFailures;  // failures listed with their re-run command
};

// DIR/<folder>: a `bbq batch` folder (results.csv, summary.json; manifest.json and
// throughput.json when there): success with its 95 % interval against the goal, the landing
// error's quantiles, landing points, its cumulative distribution, the view's own figures,
// failures by cause and the command that re-runs each one.
std::string BatchSection(const Context& cx, Notes& notes, const BatchView& v) {
  const fs::path d = cx.dir / v.folder;
  const Results res = ReadResults(d / "results.csv", notes);
  if (res.rows.empty()) throw BadInput((d / "results.csv").string() + ": no usable rows");
  const size_t n = res.rows.size();
  size_t k = 0;
  std::vector<double> errs;
  std::map<std::string, size_t> causes;
  for (const Result& r : res.rows) {
    k += r.success;
    if (r.error_m) errs.push_back(*r.error_m);
    if (!r.success) ++causes[r.cause];
  }
  const auto ci = Wilson(k, n);
  std::string o;
  std::vector<std::vector<std::string>> table = v.reference;
  table.push_back({"ours (simulation)", std::to_string(n),
                   Pct(double(k) / n) + " <span class=\"ci\">[" + Pct(ci.first) + ", " +
                       Pct(ci.second) + "]</span>",
                   std::to_string(errs.size()), errs.empty() ? "–" : Cm(Quantile(errs, 0.5)),
                   errs.empty() ? "–" : Cm(Quantile(errs, 0.9)),
                   errs.empty() ? "–" : Cm(Quantile(errs, 0.99)),
                   errs.empty() ? "–" : Cm(Quantile(errs, 1.0))});
  o += Table({"", "episodes", "success (95 % CI)", "landed", "median error", "p90", "p99", "max"},
             table);
  // The goal: met when the success share reaches it, established when the whole interval does.
  const double share = double(k) / n;
  o += std::string("<p class=\"") + (share >= v.goal ? "ok" : "bad") + "\">Goal (issue #12): ≥ " +
       Pct(v.goal) + " success. Ours: " + Pct(share) + ", " +
       (ci.first >= v.goal   ? "the whole 95 % interval above the goal: met."
        : ci.second < v.goal ? "the whole 95 % interval below the goal: not met."
        : share >= v.goal    ? "met, but the 95 % interval reaches below the goal (more episodes "
                               "would settle it)."
                             : "not met, but the 95 % interval reaches the goal (more episodes "
                               "would settle it).") +
       "</p>\n";
  // What the batch ran (manifest.json) and how fast (throughput.json), when there.
  std::string config_file;
  {
    std::error_code ec;
    std::string line;
    if (fs::is_regular_file(d / "manifest.json", ec)) try {
        const json m = ReadJson(d / "manifest.json", "batch manifest");
        const auto cases_file = JStr(m, "cases_file");
        config_file = JStr(m, "config_file").value_or("");
        line += "cases: <code>" + Html(cases_file.value_or("?")) + "</code>, config: " +
                (config_file.empty() ? std::string("the default")
                                     : "<code>" + Html(config_file) + "</code>");
      } catch (const BadInput& e) {
        notes.Add(e.what());
      }
    if (fs::is_regular_file(d / "throughput.json", ec)) try {
        const json t = ReadJson(d / "throughput.json", "batch throughput");
        const auto rate = JNum(t, "episodes_per_s", 0.0, 1e9);
        const auto jobs = JNum(t, "jobs", 0.0, 1e6);
        const auto eff = JNum(t, "parallel_efficiency", 0.0, 10.0);
        const auto cpu = JNum(t, "cpu_per_simulated_s", 0.0, 1e6);
        if (rate)
          line += std::string(line.empty() ? "" : "; ") + Fmt("%.2f episodes/s", *rate) +
                  (jobs ? Fmt(" with %.0f jobs", *jobs) : "") +
                  (eff ? ", parallel efficiency " + Pct(*eff) : "") +
                  (cpu ? Fmt(", %.3f CPU s per simulated s", *cpu) : "");
      } catch (const BadInput& e) {
        notes.Add(e.what());
      }
    if (!line.empty()) o += "<p class=\"small\">Batch: " + line + ".</p>\n";
  }
  // The batch's own summary.json, checked against the rows.
  try {
    const json sj = ReadJson(d / "summary.json", "batch summary");
    const auto rate = JNum(JObj(sj, "success_rate"), "rate", 0.0, 1.0);
    const auto cases = JNum(sj, "cases", 0.0, 1e12);
    if (!rate || !cases)
      notes.Add((d / "summary.json").string() + ": no success_rate.rate or cases");
    else if (res.left_out == 0 && (*cases != double(n) || std::abs(*rate - double(k) / n) > 1e-9))
      notes.Add("summary.json (" + Fmt("%.0f", *cases) + " cases, " + Pct(*rate) +
                " success) differs from results.csv (" + std::to_string(n) + " cases, " +
                Pct(double(k) / n) + ")");
  } catch (const BadInput& e) {
    notes.Add(e.what());
  }

  o += "<div class=\"row\">";
  // Landing points around the target (target at the origin), the 10 cm circle.
  PlotData dl{v.folder + "_landing", {"dx_cm", "dy_cm", "success"}, {}};
  for (const Result& r : res.rows)
    if (r.landing_x)
      dl.rows.push_back({100.0 * (*r.landing_x - r.target_x),
                         100.0 * (r.landing_y.value_or(0.0) - r.target_y), r.success ? 1.0 : 0.0});
  if (dl.rows.empty()) {
    o += "<p class=\"missing\">No episode landed: no landing points.</p>";
  } else {
    o += cx.plot->Figure(
        v.folder + "-landing", 460, 440,
        "set size ratio -1\nset grid\nset key bmargin center horizontal\n"
        "set xlabel 'landing x - target x [cm]'\nset ylabel 'landing y [cm]'\n"
        "set object 1 circle at 0,0 size " +
            G(100 * kLandingRadiusM) +
            " fc rgb '#000000' lw 2 dt 2 fs empty\n"
            "set xrange [-25:25]\nset yrange [-25:25]\n"
            "plot '" +
            dl.name +
            ".dat' using ($3 > 0 ? $1 : 1/0):2 with points pt 7 ps 0.6 "
            "lc rgb '#2ca02c' title 'success', '' using ($3 > 0 ? 1/0 : $1):2 with points pt 7 "
            "ps 0.6 lc rgb '#d62728' title 'no success', 1/0 with lines lw 2 dt 2 lc rgb "
            "'#000000' title '10 cm (paper)'\n",
        {dl}, "Landing points around the target (points beyond 25 cm off the plot)", notes);
  }
  // The error's cumulative distribution (episodes that did not land never reach it).
  if (!errs.empty()) {
    std::sort(errs.begin(), errs.end());
    PlotData dc{v.folder + "_cdf", {"error_cm", "fraction"}, {}};
    dc.rows.push_back({0.0, 0.0});
    for (size_t i = 0; i < errs.size(); ++i) dc.rows.push_back({100.0 * errs[i], (i + 1.0) / n});
    o += cx.plot->Figure(
        v.folder + "-cdf", 460, 440,
        "set grid\nset key bottom right\nset xlabel 'landing error [cm]'\n"
        "set ylabel 'fraction of all episodes'\nset yrange [0:1.02]\nset xrange [0:*]\n"
        "set arrow from " +
            G(100 * kLandingRadiusM) + ", graph 0 to " + G(100 * kLandingRadiusM) +
            ", graph 1 nohead lw 2 dt 2 lc rgb '#000000'\n"
            "set label '10 cm (paper)' at " +
            G(100 * kLandingRadiusM) +
            ", graph 0.1 left offset 0.5,0\n"
            "plot '" +
            dc.name + ".dat' using 1:2 with steps lw 2 lc rgb '#1f77b4' title 'ours'\n",
        {dc}, "Cumulative distribution of the landing error", notes);
  }
  o += "</div>\n";

  if (v.grid_maps) {
    std::vector<GridCase> grid;
    for (const Result& r : res.rows)
      grid.push_back({r.ball_x, r.ball_z, r.target_x, r.target_z, r.success});
    o += SuccessMaps(cx, v.folder, grid, "success", "", notes);
  }

  // Success against each randomised factor: 5 equal-width bins over its sampled range, with
  // the Wilson interval; the factors ranked by the spread of their binned success.
  struct Factor {
    std::string name;
    double spread = 0, worst = 1;
    std::string figure;
  };
  std::vector<Factor> factors;
  constexpr int kBins = kFactorBins;  // as summary.json bins them (system/batch_results.h)
  for (const std::string& f : v.factors ? res.factors : std::vector<std::string>{}) {
    std::vector<std::pair<double, bool>> samples;
    for (const Result& r : res.rows)
      if (const auto it = r.rand.find(f); it != r.rand.end())
        samples.push_back({it->second, r.success});
    if (samples.size() < 2) continue;
    double lo = samples[0].first, hi = samples[0].first;
    for (const auto& [x, ok] : samples) lo = std::min(lo, x), hi = std::max(hi, x);
    if (!(hi > lo)) continue;  // a constant factor says nothing
    std::vector<size_t> bk(kBins, 0), bn(kBins, 0);
    for (const auto& [x, ok] : samples) {
      const int b = std::clamp(static_cast<int>((x - lo) / (hi - lo) * kBins), 0, kBins - 1);
      bn[b] += 1, bk[b] += ok;
    }
    PlotData pd{"f_" + f, {"centre", "rate", "lo", "hi", "n"}, {}};
    Factor fa;
    fa.name = f;
    double best = 0;
    for (int b = 0; b < kBins; ++b) {
      if (bn[b] == 0) continue;
      const auto w = Wilson(bk[b], bn[b]);
      const double rate = double(bk[b]) / bn[b];
      pd.rows.push_back({lo + (b + 0.5) * (hi - lo) / kBins, 100 * rate, 100 * w.first,
                         100 * w.second, double(bn[b])});
      best = std::max(best, rate), fa.worst = std::min(fa.worst, rate);
    }
    fa.spread = best - fa.worst;
    fa.figure =
        cx.plot->Figure(v.folder + "-factor-" + f, 300, 240,
                        "set title '" + f +
                            "'\nset yrange [0:105]\nset grid\nset key off\n"
                            "set ylabel 'success [%]'\nset xrange [" +
                            G(lo) + ":" + G(hi) +
                            "]\nset xtics font ',8'\n"
                            "plot 'f_" +
                            f +
                            ".dat' using 1:2:3:4 with yerrorbars pt 7 lc rgb '#1f77b4', '' using "
                            "1:2 with lines lc rgb '#1f77b4'\n",
                        {pd}, f, notes);
    factors.push_back(std::move(fa));
  }
  if (!v.factors) {
    // A batch of the nominal model: no factor to show.
  } else if (res.factors.empty()) {
    o += "<p class=\"missing\">No randomised factor in results.csv (no rand_* columns: the "
         "batch ran with the config's randomize section off).</p>\n";
  } else if (factors.empty()) {
    o += "<p class=\"missing\">The randomised factors do not vary over these episodes.</p>\n";
  } else {
    std::stable_sort(factors.begin(), factors.end(),
                     [](const Factor& a, const Factor& b) { return a.spread > b.spread; });
    std::vector<std::vector<std::string>> rows;
    for (const Factor& f : factors) rows.push_back({Html(f.name), Pct(f.spread), Pct(f.worst)});
    o += "<h3>Success against each randomised factor (costliest first)</h3>\n";
    o += Table({"factor", "spread of binned success", "worst bin"}, rows, "small");
    o += "<div class=\"factors\">";
    for (const Factor& f : factors) o += f.figure;
    o += "</div>\n";
  }

  // Failures by cause, and each failure with the command that re-runs it.
  o += "<h3>Failures by cause</h3>\n";
  if (causes.empty()) {
    o += "<p class=\"ok\">No failure.</p>\n";
    return o;
  }
  PlotData dfc{v.folder + "_causes", {"i", "count"}, {}};
  std::string xt = "set xtics rotate by 30 right (";
  int i = 0;
  std::vector<std::vector<std::string>> rows;
  for (const auto& [cause, count] : causes) {
    const auto& known = FailureCauses();  // the batch's list (system/batch_results.h)
    const bool listed = std::find(known.begin(), known.end(), cause) != known.end();
    // Only the contract's words go into the plot's script; another cause is plotted as "other".
    xt += std::string(i ? ", " : "") + "'" + (listed ? cause : std::string("other")) + "' " +
          std::to_string(i);
    dfc.rows.push_back({double(i++), double(count)});
    rows.push_back({Html(cause) + (listed ? "" : " <i>(not a listed cause)</i>"),
                    std::to_string(count), Pct(double(count) / n)});
  }
  xt += ")\n";
  o += Table({"cause", "episodes", "of all"}, rows, "small");
  o += cx.plot->Figure(v.folder + "-causes", 700, 360,
                       xt +
                           "set boxwidth 0.6\nset style fill solid 0.7 border -1\nset grid "
                           "ytics\nset key off\nset ylabel 'episodes'\nset yrange [0:*]\n"
                           "set xrange [-0.7:" +
                           G(i - 0.3) +
                           "]\n"
                           "plot '" +
                           dfc.name + ".dat' using 1:2 with boxes lc rgb '#d62728'\n",
                       {dfc}, "Failures by cause", notes);
  const std::string results = (cx.abs / v.folder / "results.csv").string();
  std::vector<std::vector<std::string>> fr;
  size_t listed = 0, failures = 0;
  for (const Result& r : res.rows) {
    if (r.success) continue;
    if (++failures > v.max_listed) continue;
    ++listed;
    // The contract's re-run (helper_common.md): the row's request, latency, seed and sampled
    // truth as recorded; the batch's config (manifest.json) for everything else.
    const std::string cmd = "bbq sim --from-result " + ShellWord(results) + " --id " +
                            ShellWord(r.id) +
                            (config_file.empty() ? "" : " --config " + ShellWord(config_file)) +
                            " --out " + ShellWord("rerun/" + r.id) + " --video";
    std::string rand;
    for (const auto& [f, x] : r.rand)
      rand += (rand.empty() ? "" : ", ") + f + " = " + Fmt("%.4g", x);
    fr.push_back({Html(r.id), Html(r.cause), Cm(r.error_m),
                  Html(r.error.substr(0, 200)) +
                      (rand.empty() ? "" : "<br><small>" + Html(rand) + "</small>"),
                  "<code class=\"cmd\">" + Html(cmd) + "</code>"});
  }
  o += "<h3>Each failure and the command that re-runs it</h3>\n";
  o += Table({"id", "cause", "landing error", "error / sampled values", "re-run"}, fr,
             "small failures");
  if (failures > listed)
    o += "<p class=\"small\">" + std::to_string(failures - listed) +
         " further failures not listed (see results.csv).</p>\n";
  return o;
}

// mc/: the Monte-Carlo batch, against the paper's Table I and the issue's 95 %.
std::string McSection(const Context& cx, Notes& notes) {
  BatchView v;
  v.folder = "mc";
  v.reference = {{"paper (real robot, Table I)", "7", "7 of 7", "7", "–", "–", "–", "&lt; 10 cm"}};
  v.goal = kMonteCarloGoal;
  v.factors = true;
  return BatchSection(cx, notes, v);
}

// grid/: the closed loop over the paper's grid (nominal model), against the paper's planner
// over the same grid and the issue's 99 %; where it fails over the grid.
std::string GridSection(const Context& cx, Notes& notes) {
  BatchView v;
  v.folder = "grid";
  v.reference = {{"paper: the planner alone over this grid (no closed loop)", "10000",
                  Pct(kPaperSuccessRate) + " solved", "–", "–", "–", "–", "–"}};
  v.goal = kGridGoal;
  v.grid_maps = true;
  v.max_listed = kMaxListedGridFailures;
  return BatchSection(cx, notes, v);
}

// ---------------------------------------------------------------------------------------------
// The page.

const char* kStyle = R"(
body{font-family:sans-serif;max-width:1400px;margin:0 auto;padding:1em 2em;color:#222}
h1{font-size:1.6em}h2{border-bottom:2px solid #ccc;padding-bottom:.2em;margin-top:2em}
table{border-collapse:collapse;margin:.8em 0}th,td{border:1px solid #ccc;padding:.3em .6em;
text-align:left;vertical-align:top}th{background:#f2f2f2}table.small{font-size:.85em}
.ci{color:#666;font-size:.9em}.ok{color:#1a7f1a}.bad{color:#c00}.small{font-size:.85em;color:#555}
.missing{background:#fff4e5;border-left:4px solid #f0a030;padding:.5em 1em}
.notes{background:#fdecea;border-left:4px solid #d62728;padding:.3em 1em;font-size:.9em}
figure{margin:.5em;display:inline-block;vertical-align:top}figure svg,figure img{max-width:100%;
height:auto;display:block}figcaption{font-size:.85em;color:#444;margin-top:.2em}
.row{display:flex;flex-wrap:wrap}.factors{display:flex;flex-wrap:wrap}.factors figure{width:300px}
.stills{display:flex;flex-wrap:wrap}.stills figure{width:320px}
code.cmd{user-select:all;font-size:.85em;background:#f6f6f6;padding:.1em .3em}
#bbq-errors{color:#c00}
)";

// Records every error into the page: uncaught errors, failed resources (capture phase),
// console.error, and after the load every image and plot that did not render.
const char* kScript = R"(
(function(){
  var errors=[];
  function record(m){
    errors.push(String(m));
    var box=document.getElementById('bbq-errors');
    if(box){var li=document.createElement('li');li.textContent=String(m);box.appendChild(li);}
    if(document.body)document.body.setAttribute('data-bbq-errors',String(errors.length));
  }
  window.addEventListener('error',function(e){
    var t=e.target||{};
    record(e.message?('error: '+e.message)
      :('resource failed: '+(t.alt||t.tagName||'?')+' '+String(t.src||'').slice(0,60)));
  },true);
  var ce=console.error;
  console.error=function(){record('console.error: '+Array.prototype.join.call(arguments,' '));
    return ce.apply(console,arguments);};
  window.addEventListener('load',function(){
    var checked=0;
    document.querySelectorAll('figure.image img').forEach(function(img){
      checked++;
      if(!img.complete||img.naturalWidth<8||img.naturalHeight<8)
        record('image not rendered: '+img.alt);
    });
    document.querySelectorAll('figure.plot svg').forEach(function(svg){
      checked++;
      var r=svg.getBoundingClientRect();
      if(r.width<50||r.height<50||svg.querySelectorAll('path').length<3)
        record('plot not rendered: '+svg.parentNode.getAttribute('data-plot'));
    });
    document.body.setAttribute('data-bbq-checked',String(checked));
    document.body.setAttribute('data-bbq-errors',String(errors.length));
    document.body.setAttribute('data-bbq-loaded','1');
  });
})();
)";

struct Section {
  const char* id;
  const char* title;
  const char* folder;
  const char* how;  // how to make the folder
  std::function<std::string(const Context&, Notes&)> build;
};

int RunReport(const std::string& dir_arg, const std::string& out_arg) {
  const fs::path dir(dir_arg);
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw IoError(dir_arg + ": cannot read the evaluation folder: " +
                  (fs::exists(dir, ec) ? "not a folder" : "no such folder"));
  const fs::path out = out_arg.empty() ? dir / "report.html" : fs::path(out_arg);
  if (out.filename().empty() || out.filename() == "." || out.filename() == "..")
    throw UsageError("bbq report: --out '" + out_arg + "' is not a file name");
  // An output that is one of the inputs is refused (io/run_folder.h).
  // The inputs: every file the batch and episode folders hold (their own lists of names).
  std::vector<fs::path> inputs = {dir / "planner/summary.json", dir / "planner/cases.jsonl"};
  for (const char* batch : {"table1", "grid", "mc"})
    for (const std::string& f : BatchFileNames()) inputs.push_back(dir / batch / f);
  for (const std::string& f : EpisodeFileNames()) inputs.push_back(dir / "episode" / f);
  RefuseInputAsOutput(out, inputs);
  const fs::path out_dir = out.parent_path().empty() ? fs::path(".") : out.parent_path();
  if (!fs::is_directory(out_dir, ec))
    throw IoError("cannot write " + out.string() + ": " + out_dir.string() + " is not a folder");

  // The scratch folder for gnuplot and ffmpeg: a temporary name beside the output, removed
  // whatever happens.
  const fs::path scratch = TemporaryPath(out);
  if (!fs::create_directory(scratch, ec))
    throw IoError("cannot write " + scratch.string() + ": " + ec.message());
  struct Remove {
    fs::path p;
    ~Remove() {
      std::error_code e;
      fs::remove_all(p, e);
    }
  } remove_scratch{scratch};
  Plotter plotter(scratch);
  Context cx{dir, fs::absolute(dir, ec).lexically_normal(), &plotter, scratch};

  const std::vector<Section> sections = {
      {"planner", "Planner over the paper's 10⁴-case grid", "planner",
       "bbq bench planner --out DIR/planner", PlannerSection},
      {"table1", "Table I: the paper's bumping cases", "table1",
       "bbq batch --cases config/cases/paper_table1.csv --out DIR/table1", Table1Section},
      {"episode", "Figs. 6-7: one episode", "episode",
       "bbq sim --ball 0,1.56 --target 1.0 --video --out DIR/episode", EpisodeSection},
      {"grid", "Closed loop over the paper's grid", "grid",
       "bbq cases grid --same-seed --out GRID.csv, then bbq batch --cases GRID.csv --config "
       "SAVED_START.yaml --out DIR/grid (SAVED_START.yaml: sim: {start: saved})",
       GridSection},
      {"mc", "Monte Carlo under model mismatch", "mc",
       "bbq batch --cases CASES.csv --config RANDOMIZED.yaml --out DIR/mc", McSection}};
  std::string body, toc;
  int present = 0;
  for (const Section& s : sections) {
    Notes notes{s.id, {}};
    std::string state, content;
    const fs::path folder = dir / s.folder;
    if (!fs::is_directory(folder, ec)) {
      state = "missing";
      content = "<p class=\"missing\">Not in this evaluation: " + Html(folder.string()) +
                " is not there. Make it with <code>" + Html(s.how) + "</code>.</p>\n";
    } else {
      try {
        content = s.build(cx, notes);
        state = "present";
        ++present;
      } catch (const BadInput& e) {
        state = "error";
        notes.items.clear();  // the reason replaces what was noted on the way
        content =
            "<p class=\"missing\">This section could not be made: " + Html(e.what()) + "</p>\n";
        std::fprintf(stderr, "bbq report: %s: %s\n", s.id, e.what());
      } catch (const IoError&) {
        throw;
      } catch (const std::exception& e) {  // a program that could not start, a bad JSON type
        state = "error";
        content =
            "<p class=\"missing\">This section could not be made: " + Html(e.what()) + "</p>\n";
        std::fprintf(stderr, "bbq report: %s: %s\n", s.id, e.what());
      }
    }
    toc += std::string("<li><a href=\"#") + s.id + "\">" + s.title + "</a> (" + state + ")</li>";
    body += std::string("<section id=\"") + s.id + "\" data-state=\"" + state + "\"><h2>" +
            s.title + "</h2>\n" + notes.ToHtml() + content + "</section>\n";
  }

  std::string page =
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n"
      "<meta http-equiv=\"Content-Security-Policy\" content=\"default-src 'none'; img-src data:; "
      "style-src 'unsafe-inline'; script-src 'unsafe-inline'\">\n"
      "<title>bbq evaluation: " +
      Html(cx.abs.filename().string()) + "</title>\n<style>" + kStyle + "</style>\n<script>" +
      kScript +
      "</script>\n</head>\n<body data-bbq-errors=\"0\">\n"
      "<h1>bbq evaluation against Liao et al., <i>Real-time Trajectory Optimization and Control "
      "for Ball Bumping with Quadruped Robots</i></h1>\n<p class=\"small\">Folder: " +
      Html(cx.abs.string()) +
      ". The paper's figures are from its real Aliengo (Table I, Figs. "
      "6-7) and its IPOPT planner on an i7-8550U; ours from MuJoCo on this machine.</p>\n"
      "<ul class=\"toc\">" +
      toc + "</ul>\n<ul id=\"bbq-errors\"></ul>\n" + body + "</body></html>\n";
  WriteFileAtomic(out, page);
  std::printf("bbq report: %d of %zu sections; wrote %s\n", present, sections.size(),
              out.string().c_str());
  return kExitOk;
}

}  // namespace

void RegisterReport(CLI::App& app) {
  auto dir = std::make_shared<std::string>();
  auto out = std::make_shared<std::string>();
  CLI::App* cmd = app.add_subcommand(
      "report", "one self-contained HTML page of an evaluation folder, beside the paper's");
  cmd->add_option("DIR", *dir, "evaluation folder (planner/, table1/, episode/, grid/, mc/)")
      ->required();
  cmd->add_option("--out", *out, "the HTML file (default: DIR/report.html)");
  Verbs().push_back({cmd, [dir, out] { return RunReport(*dir, *out); }});
}

}  // namespace bbq::app
