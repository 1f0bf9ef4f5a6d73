#include "bbq/system/batch_results.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>
#include <system_error>

#include "bbq/io/csv.h"
#include "bbq/io/digest.h"
#include "bbq/io/errors.h"

namespace bbq {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// A JSON number as a cell: integers as integers, reals exactly; anything else empty.
std::string NumberCell(const json& j) {
  // Unsigned first: is_number_integer() holds for unsigned values too.
  if (j.is_number_unsigned()) return std::to_string(j.get<unsigned long long>());
  if (j.is_number_integer()) return std::to_string(j.get<long long>());
  if (j.is_number_float()) return ExactNumber(j.get<double>());
  return "";
}

std::string BoolCell(const json& j) {
  return j.is_boolean() ? (j.get<bool>() ? "1" : "0") : "";
}

const json& Field(const json& j, const char* key) {
  static const json kNull;
  return j.is_object() && j.contains(key) ? j[key] : kNull;
}

std::string TextCell(const json& j) {
  return j.is_string() ? j.get<std::string>() : "";
}

// A cell as a number; false if empty or not a number.
bool ReadNumber(const std::string& cell, double* x) {
  if (cell.empty()) return false;
  const char* end = cell.data() + cell.size();
  const auto r = std::from_chars(cell.data(), end, *x);
  return r.ec == std::errc() && r.ptr == end && std::isfinite(*x);
}

std::string Get(const ResultRow& row, const std::string& key) {
  const auto it = row.find(key);
  return it == row.end() ? std::string() : it->second;
}

}  // namespace

const std::vector<std::string>& ResultColumns() {
  static const std::vector<std::string> columns = {"id",
                                                   "line",
                                                   "ball_x",
                                                   "ball_z",
                                                   "ball_vx",
                                                   "ball_vz",
                                                   "target_x",
                                                   "target_z",
                                                   "latency_ms",
                                                   "seed",
                                                   "success",
                                                   "failure_cause",
                                                   "plan_status",
                                                   "hit",
                                                   "second_contact",
                                                   "landing_x",
                                                   "landing_y",
                                                   "landing_error_m",
                                                   "takeoff_position_error_m",
                                                   "takeoff_velocity_error_mps",
                                                   "upright_at_end",
                                                   "error"};
  return columns;
}

const std::vector<std::string>& LateralResultColumns() {
  static const std::vector<std::string> columns = {"ball_y", "ball_vy", "target_y"};
  return columns;
}

const std::vector<std::string>& FailureCauses() {
  static const std::vector<std::string> causes = {
      "none",       "plan_infeasible",  "plan_late",
      "missed_hit", "second_contact",   "landing_beyond_radius",
      "fell",       "simulation_error", "crashed",
      "timed_out",  "unknown"};
  return causes;
}

ResultRow CaseResultRow(const Case& c, const json& s) {
  ResultRow row;
  row["id"] = c.id;
  row["line"] = std::to_string(c.line);
  row["ball_x"] = ExactNumber(c.request.ball_x);
  row["ball_z"] = ExactNumber(c.request.ball_z);
  row["ball_vx"] = ExactNumber(c.request.ball_vx);
  row["ball_vz"] = ExactNumber(c.request.ball_vz);
  row["target_x"] = ExactNumber(c.request.target_x);
  row["target_z"] = ExactNumber(c.request.target_z);
  row["ball_y"] = ExactNumber(c.request.ball_y);
  row["ball_vy"] = ExactNumber(c.request.ball_vy);
  row["target_y"] = ExactNumber(c.request.target_y);
  // The episode's effective values; the row's own where the episode never reported them.
  row["latency_ms"] = NumberCell(Field(s, "latency_ms"));
  if (row["latency_ms"].empty() && c.latency_ms >= 0) row["latency_ms"] = ExactNumber(c.latency_ms);
  row["seed"] = NumberCell(Field(s, "seed"));
  if (row["seed"].empty() && c.seed >= 0) row["seed"] = std::to_string(c.seed);
  row["success"] = Field(s, "success").is_boolean() && s["success"].get<bool>() ? "1" : "0";
  const std::string cause = TextCell(Field(s, "failure_cause"));
  row["failure_cause"] = cause.empty() ? "unknown" : cause;
  row["plan_status"] = TextCell(Field(s, "plan_status"));
  row["hit"] = BoolCell(Field(s, "hit"));
  row["second_contact"] = BoolCell(Field(s, "second_contact"));
  const json& landing = Field(s, "landing");
  row["landing_x"] = landing.is_array() && !landing.empty() ? NumberCell(landing[0]) : "";
  row["landing_y"] = NumberCell(Field(s, "landing_y"));
  row["landing_error_m"] = NumberCell(Field(s, "landing_error_m"));
  const json& to = Field(s, "takeoff_error");
  row["takeoff_position_error_m"] = NumberCell(Field(to, "position_m"));
  row["takeoff_velocity_error_mps"] = NumberCell(Field(to, "velocity_mps"));
  row["upright_at_end"] = BoolCell(Field(s, "upright_at_end"));
  row["error"] = TextCell(Field(s, "error"));
  const json& rand = Field(s, "randomized");
  if (rand.is_object())
    for (auto it = rand.begin(); it != rand.end(); ++it)
      if (const std::string v = NumberCell(*it); !v.empty()) row[RandColumn(it.key())] = v;
  return row;
}

ResultRow SkippedResultRow(const CaseError& e) {
  return {{"id", e.id}, {"line", std::to_string(e.line)}, {"success", "0"}, {"error", e.message}};
}

std::string ResultsCsv(const std::vector<ResultRow>& rows) {
  std::vector<std::string> columns = ResultColumns();
  columns.insert(columns.end(), LateralResultColumns().begin(), LateralResultColumns().end());
  std::set<std::string> rand;
  for (const ResultRow& r : rows)
    for (const auto& [key, value] : r)
      if (key.rfind(kRandPrefix, 0) == 0) rand.insert(key);
  columns.insert(columns.end(), rand.begin(), rand.end());
  std::string out;
  for (size_t k = 0; k < columns.size(); ++k) out += (k ? "," : "") + columns[k];
  out += "\n";
  for (const ResultRow& r : rows) {
    for (size_t k = 0; k < columns.size(); ++k)
      out += (k ? "," : "") + CsvField(Get(r, columns[k]));
    out += "\n";
  }
  return out;
}

std::vector<ResultRow> ParseResultsCsv(const std::string& text, const std::string& name) {
  const std::vector<CsvRecord> records = ParseCsv(text, name);
  if (records.empty()) throw UsageError(name + ": empty file (no header)");
  const std::vector<std::string>& header = records[0].cells;
  const std::string at = name + ":" + std::to_string(records[0].line) + ": ";
  const std::vector<std::string>& fixed = ResultColumns();
  if (header.size() < fixed.size() || !std::equal(fixed.begin(), fixed.end(), header.begin()))
    throw UsageError(at + "not a bbq results.csv header (expected it to start with '" + fixed[0] +
                     "," + fixed[1] + ",...," + fixed.back() + "')");
  // The lateral columns follow the fixed ones, all or none (a results.csv from before them).
  const std::vector<std::string>& lateral = LateralResultColumns();
  size_t first_rand = fixed.size();
  if (header.size() > fixed.size() && header[fixed.size()] == lateral[0]) {
    if (header.size() < fixed.size() + lateral.size() ||
        !std::equal(lateral.begin(), lateral.end(), header.begin() + fixed.size()))
      throw UsageError(at + "the lateral columns after '" + fixed.back() + "' must be '" +
                       lateral[0] + "," + lateral[1] + "," + lateral[2] + "'");
    first_rand += lateral.size();
  }
  for (size_t k = first_rand; k < header.size(); ++k)
    if (header[k].rfind(kRandPrefix, 0) != 0 || header[k].size() == kRandPrefix.size())
      throw UsageError(at + "column " + std::to_string(k + 1) + " '" + header[k] +
                       "' is not a rand_<name> column");
  std::vector<ResultRow> rows;
  for (size_t r = 1; r < records.size(); ++r) {
    const std::vector<std::string>& cells = records[r].cells;
    if (cells.size() != header.size())
      throw UsageError(name + ":" + std::to_string(records[r].line) + ": " +
                       std::to_string(cells.size()) + " cells, the header has " +
                       std::to_string(header.size()));
    ResultRow row;
    for (size_t k = 0; k < header.size(); ++k)
      if (!cells[k].empty()) row[header[k]] = cells[k];
    rows.push_back(std::move(row));
  }
  return rows;
}

void WilsonInterval(size_t successes, size_t n, double z, double* lo, double* hi) {
  const double nn = static_cast<double>(n), p = static_cast<double>(successes) / nn;
  const double z2 = z * z, denom = 1.0 + z2 / nn;
  const double center = (p + z2 / (2 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  *lo = std::max(0.0, center - half);
  *hi = std::min(1.0, center + half);
}

double Quantile(const std::vector<double>& sorted, double p) {
  const double pos = p * static_cast<double>(sorted.size() - 1);
  const size_t k = static_cast<size_t>(std::floor(pos));
  if (k + 1 >= sorted.size()) return sorted.back();
  return sorted[k] + (pos - static_cast<double>(k)) * (sorted[k + 1] - sorted[k]);
}

void ReplanStats::Add(const json& summary) {
  const auto it = summary.find("replans");
  if (it == summary.end() || !it->is_array()) return;
  per_episode_.push_back(static_cast<double>(it->size()));
  for (const json& r : *it) {
    auto number = [&](const char* key) {
      const auto v = r.find(key);
      return v != r.end() && v->is_number() ? v->get<double>()
                                            : std::numeric_limits<double>::quiet_NaN();
    };
    const double cpu = number("cpu_ms"), modelled = number("modelled_ms");
    if (std::isfinite(cpu)) cpu_ms_.push_back(cpu);
    if (std::isfinite(modelled)) modelled_ms_.push_back(modelled);
    const auto outcome = r.find("outcome");
    ++outcomes_[outcome != r.end() && outcome->is_string() ? outcome->get<std::string>() : "?"];
  }
}

namespace {

ordered_json Percentiles(std::vector<double> v) {
  if (v.empty()) return {{"median", nullptr}, {"p90", nullptr}, {"p99", nullptr}, {"max", nullptr}};
  std::sort(v.begin(), v.end());
  return {{"median", Quantile(v, 0.5)},
          {"p90", Quantile(v, 0.9)},
          {"p99", Quantile(v, 0.99)},
          {"max", v.back()}};
}

}  // namespace

ordered_json ReplanStats::Json() const {
  std::vector<double> per = per_episode_;
  std::sort(per.begin(), per.end());
  ordered_json outcomes = ordered_json::object();
  for (const auto& [name, n] : outcomes_) outcomes[name] = n;
  return {{"re_plans", cpu_ms_.size()},
          {"episodes", per.size()},
          {"per_episode",
           {{"median", per.empty() ? json(nullptr) : json(Quantile(per, 0.5))},
            {"max", per.empty() ? json(nullptr) : json(per.back())}}},
          {"cpu_ms", Percentiles(cpu_ms_)},
          {"modelled_ms", Percentiles(modelled_ms_)},
          {"outcomes", outcomes}};
}

std::string ReplanStats::Text() const {
  if (cpu_ms_.empty()) return "";
  const ordered_json j = Json();
  auto f = [&](const char* group, const char* key) { return j[group][key].get<double>(); };
  char buf[400];
  std::snprintf(buf, sizeof buf,
                "%zu re-plans in %zu episodes (median %.0f per episode): thread CPU median "
                "%.2f, p90 %.2f, p99 %.2f, max %.2f ms; modelled median %.2f, p99 %.2f ms",
                cpu_ms_.size(), per_episode_.size(), f("per_episode", "median"),
                f("cpu_ms", "median"), f("cpu_ms", "p90"), f("cpu_ms", "p99"), f("cpu_ms", "max"),
                modelled_ms_.empty() ? 0.0 : f("modelled_ms", "median"),
                modelled_ms_.empty() ? 0.0 : f("modelled_ms", "p99"));
  return buf;
}

ordered_json SummarizeResults(const std::vector<ResultRow>& rows) {
  size_t cases = 0, skipped = 0, successes = 0;
  std::vector<double> errors;
  std::map<std::string, size_t> causes;
  std::map<std::string, std::vector<std::pair<double, bool>>> factors;  // (value, success)
  ordered_json error_rows = ordered_json::array();
  for (const ResultRow& r : rows) {
    const std::string error = Get(r, "error");
    if (!error.empty()) {
      double line = 0;
      ReadNumber(Get(r, "line"), &line);
      error_rows.push_back(
          {{"id", Get(r, "id")}, {"line", static_cast<long long>(line)}, {"message", error}});
    }
    const std::string cause = Get(r, "failure_cause");
    if (cause.empty()) {
      ++skipped;
      continue;
    }
    ++cases;
    const bool success = Get(r, "success") == "1";
    successes += success;
    ++causes[cause];
    double x;
    if (ReadNumber(Get(r, "landing_error_m"), &x)) errors.push_back(x);
    for (const auto& [key, value] : r)
      if (key.rfind(kRandPrefix, 0) == 0 && ReadNumber(value, &x))
        factors[key.substr(kRandPrefix.size())].emplace_back(x, success);
  }
  ordered_json rate = {{"rate", nullptr}, {"ci95", nullptr}};
  if (cases > 0) {
    double lo, hi;
    WilsonInterval(successes, cases, 1.959963984540054, &lo, &hi);
    rate = {{"rate", static_cast<double>(successes) / static_cast<double>(cases)},
            {"ci95", {lo, hi}}};
  }
  rate["method"] = "Wilson score interval, 95 % (z = 1.96), over the cases";
  ordered_json landing = {{"landed", errors.size()}};
  std::sort(errors.begin(), errors.end());
  for (const auto& [key, p] : std::vector<std::pair<const char*, double>>{
           {"median", 0.5}, {"p90", 0.9}, {"p99", 0.99}, {"max", 1.0}})
    landing[key] = errors.empty() ? ordered_json(nullptr) : ordered_json(Quantile(errors, p));
  ordered_json cause_counts = ordered_json::object();
  for (const std::string& c : FailureCauses()) cause_counts[c] = causes.count(c) ? causes[c] : 0;
  for (const auto& [c, n] : causes)
    if (!cause_counts.contains(c)) cause_counts[c] = n;
  ordered_json by_factor = ordered_json::object();
  for (const auto& [name, values] : factors) {
    double lo = values[0].first, hi = lo;
    for (const auto& v : values) lo = std::min(lo, v.first), hi = std::max(hi, v.first);
    const int nbins = hi > lo ? kFactorBins : 1;
    std::vector<size_t> count(nbins, 0), succ(nbins, 0);
    for (const auto& [x, ok] : values) {
      int b = hi > lo ? static_cast<int>(std::floor((x - lo) / (hi - lo) * nbins)) : 0;
      b = std::clamp(b, 0, nbins - 1);
      ++count[b];
      succ[b] += ok;
    }
    ordered_json bins = ordered_json::array();
    for (int b = 0; b < nbins; ++b) {
      const double blo = lo + (hi - lo) * b / nbins;
      const double bhi = b + 1 == nbins ? hi : lo + (hi - lo) * (b + 1) / nbins;
      bins.push_back(
          {{"lo", blo},
           {"hi", bhi},
           {"count", count[b]},
           {"success", succ[b]},
           {"success_rate", count[b] ? ordered_json(static_cast<double>(succ[b]) / count[b])
                                     : ordered_json(nullptr)}});
    }
    by_factor[name] = {{"range", {lo, hi}}, {"bins", bins}};
  }
  return {{"cases", cases},         {"skipped_rows", skipped},    {"success", successes},
          {"success_rate", rate},   {"landing_error_m", landing}, {"failure_causes", cause_counts},
          {"by_factor", by_factor}, {"errors", error_rows}};
}

std::string Digest(const std::string& text) {
  char buf[17];
  std::snprintf(buf, sizeof(buf), "%016llx", static_cast<unsigned long long>(Fnv1a64(text)));
  return buf;
}

std::string CaseCanonical(const Case& c) {
  const JumpRequest& r = c.request;
  std::string s = "id=" + c.id;
  for (double x : {r.ball_x, r.ball_z, r.ball_vx, r.ball_vz, r.target_x, r.target_z})
    s += "," + ExactNumber(x);
  // The lateral part only when there is one: a planar case keeps its key of before.
  if (r.ball_y != 0.0 || r.ball_vy != 0.0 || r.target_y != 0.0)
    for (double y : {r.ball_y, r.ball_vy, r.target_y}) s += ",y=" + ExactNumber(y);
  s += ",latency_ms=" + (c.latency_ms >= 0 ? ExactNumber(c.latency_ms) : std::string("config"));
  s += ",seed=" + (c.seed >= 0 ? std::to_string(c.seed) : std::string("config"));
  return s;
}

std::string SummaryText(const ordered_json& summary) {
  char buf[256];
  const size_t cases = summary["cases"].get<size_t>(), ok = summary["success"].get<size_t>();
  std::string t = std::to_string(cases) + " cases, " + std::to_string(ok) + " successes";
  if (cases) {
    const auto& rate = summary["success_rate"];
    std::snprintf(buf, sizeof buf, " (%.1f %%, 95 %% CI %.1f-%.1f %%)",
                  100 * rate["rate"].get<double>(), 100 * rate["ci95"][0].get<double>(),
                  100 * rate["ci95"][1].get<double>());
    t += buf;
  }
  const auto& le = summary["landing_error_m"];
  if (le["landed"].get<size_t>() > 0) {
    std::snprintf(buf, sizeof buf, ", landing error median %.3f m, p90 %.3f m, max %.3f m",
                  le["median"].get<double>(), le["p90"].get<double>(), le["max"].get<double>());
    t += buf;
  }
  if (summary["skipped_rows"].get<size_t>() > 0)
    t += ", " + std::to_string(summary["skipped_rows"].get<size_t>()) + " skipped rows";
  std::string causes;
  for (const auto& [cause, count] : summary["failure_causes"].items())
    if (cause != "none" && count.get<size_t>() > 0)
      causes += (causes.empty() ? "" : ", ") + cause + " " + std::to_string(count.get<size_t>());
  if (!causes.empty()) t += "\nfailures: " + causes;
  return t;
}

bool EveryRowSucceeded(const ordered_json& summary) {
  return summary["success"].get<size_t>() == summary["cases"].get<size_t>() &&
         summary["skipped_rows"].get<size_t>() == 0;
}

}  // namespace bbq
