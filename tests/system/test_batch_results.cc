// The batch's result table and its summary (system/batch_results.h): results.csv rows from episode
// summaries, the CSV written and read back exactly, and the pure summary both `bbq batch` and
// `bbq merge` compute (Wilson interval, percentiles, causes, factor bins).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bbq/io/errors.h"
#include "bbq/system/batch_results.h"

namespace bbq {
namespace {

using nlohmann::json;

Case MakeCase(const std::string& id, int line) {
  Case c;
  c.id = id;
  c.line = line;
  c.request.ball_x = 0.1;
  c.request.ball_z = 1.7;
  c.request.target_x = 1.0 / 3.0;
  return c;
}

TEST(BatchResults, WilsonIntervalMatchesTheClosedForm) {
  double lo, hi;
  // 0 of 3: [0, z^2 / (n + z^2)].
  const double z = 1.959963984540054;
  WilsonInterval(0, 3, z, &lo, &hi);
  EXPECT_DOUBLE_EQ(lo, 0.0);
  EXPECT_NEAR(hi, z * z / (3 + z * z), 1e-12);
  // 8 of 10: the textbook interval [0.4902, 0.9433].
  WilsonInterval(8, 10, z, &lo, &hi);
  EXPECT_NEAR(lo, 0.4902, 1e-4);
  EXPECT_NEAR(hi, 0.9433, 1e-4);
  // All of 100: the upper end is 1, the lower end below it.
  WilsonInterval(100, 100, z, &lo, &hi);
  EXPECT_DOUBLE_EQ(hi, 1.0);
  EXPECT_NEAR(lo, 0.96301, 1e-4);
}

// The re-plan figures of a batch: over every re-plan of the episodes that re-planned (an
// episode without a "replans" array, e.g. a perfect ball's, is not counted), the outcomes
// counted by name.
TEST(BatchResults, ReplanStatsPoolTheEpisodesReplans) {
  ReplanStats stats;
  EXPECT_EQ(stats.count(), 0u);
  EXPECT_EQ(stats.Text(), "");
  EXPECT_TRUE(stats.Json()["cpu_ms"]["median"].is_null());
  using nlohmann::json;
  auto replan = [](double cpu, double modelled, const char* outcome) {
    return json{{"cpu_ms", cpu}, {"modelled_ms", modelled}, {"outcome", outcome}};
  };
  stats.Add(
      json{{"replans", json::array({replan(1.0, 1.1, "adopted"), replan(3.0, 3.1, "failed")})}});
  stats.Add(json{{"plan_status", "solved"}});  // no re-planning: not an episode of these
  stats.Add(json{{"replans", json::array({replan(2.0, 2.1, "adopted")})}});
  stats.Add(json{{"replans", json::array()}});  // re-planning on, none ran
  EXPECT_EQ(stats.count(), 3u);
  const nlohmann::ordered_json j = stats.Json();
  EXPECT_EQ(j["re_plans"], 3);
  EXPECT_EQ(j["episodes"], 3);
  EXPECT_DOUBLE_EQ(j["per_episode"]["median"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(j["per_episode"]["max"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["cpu_ms"]["median"].get<double>(), 2.0);
  EXPECT_DOUBLE_EQ(j["cpu_ms"]["p90"].get<double>(), 2.8);
  EXPECT_DOUBLE_EQ(j["cpu_ms"]["max"].get<double>(), 3.0);
  EXPECT_DOUBLE_EQ(j["modelled_ms"]["median"].get<double>(), 2.1);
  EXPECT_EQ(j["outcomes"]["adopted"], 2);
  EXPECT_EQ(j["outcomes"]["failed"], 1);
  EXPECT_NE(stats.Text().find("3 re-plans in 3 episodes"), std::string::npos) << stats.Text();
}

TEST(BatchResults, QuantilesInterpolateBetweenRanks) {
  const std::vector<double> v = {1, 2, 3, 4};
  EXPECT_DOUBLE_EQ(Quantile(v, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.9), 3.7);
  EXPECT_DOUBLE_EQ(Quantile(v, 1.0), 4.0);
  EXPECT_DOUBLE_EQ(Quantile(v, 0.0), 1.0);
  EXPECT_DOUBLE_EQ(Quantile({7.5}, 0.99), 7.5);
}

TEST(BatchResults, NumbersReadBackExactly) {
  for (double x :
       {0.1, 1.0 / 3.0, 1e-300, -2.5e17, 0.0, 123456789.123456789, std::nextafter(1.0, 2.0)}) {
    const std::string s = ExactNumber(x);
    EXPECT_EQ(std::stod(s), x) << s;
  }
  EXPECT_EQ(ExactNumber(0.5), "0.5");
  EXPECT_EQ(ExactNumber(std::numeric_limits<double>::quiet_NaN()), "");
}

TEST(BatchResults, ARowFromAnEpisodeSummary) {
  const json s = {{"success", true},
                  {"failure_cause", "none"},
                  {"plan_status", "solved"},
                  {"hit", true},
                  {"second_contact", false},
                  {"landing", {1.02, 0.0}},
                  {"landing_y", -0.003},
                  {"landing_error_m", 0.0204},
                  {"takeoff_error", {{"position_m", 0.01}, {"velocity_mps", 0.05}}},
                  {"upright_at_end", true},
                  {"error", nullptr},
                  {"latency_ms", 8.0},
                  {"seed", 3},
                  {"randomized", {{"mass_scale", 1.05}, {"latency_ms", 4.5}}}};
  const ResultRow r = CaseResultRow(MakeCase("c1", 7), s);
  EXPECT_EQ(r.at("id"), "c1");
  EXPECT_EQ(r.at("line"), "7");
  EXPECT_EQ(r.at("target_x"), ExactNumber(1.0 / 3.0));
  EXPECT_EQ(r.at("success"), "1");
  EXPECT_EQ(r.at("failure_cause"), "none");
  EXPECT_EQ(r.at("hit"), "1");
  EXPECT_EQ(r.at("second_contact"), "0");
  EXPECT_EQ(r.at("landing_x"), "1.02");
  EXPECT_EQ(r.at("landing_error_m"), "0.0204");
  EXPECT_EQ(r.at("takeoff_velocity_error_mps"), "0.05");
  EXPECT_EQ(r.at("latency_ms"), "8");
  EXPECT_EQ(r.at("seed"), "3");
  EXPECT_EQ(r.at("rand_mass_scale"), "1.05");
  EXPECT_EQ(r.at("rand_latency_ms"), "4.5");
  EXPECT_EQ(r.at("error"), "");
  // A summary without a cause (an episode that threw): "unknown"; no landing: empty cells.
  const ResultRow e = CaseResultRow(MakeCase("c2", 8), {{"error", "boom"}, {"success", false}});
  EXPECT_EQ(e.at("failure_cause"), "unknown");
  EXPECT_EQ(e.at("success"), "0");
  EXPECT_EQ(e.at("landing_error_m"), "");
  EXPECT_EQ(e.at("hit"), "");
  EXPECT_EQ(e.at("error"), "boom");
  // A skipped row: no failure cause at all.
  const ResultRow k = SkippedResultRow({9, "column 3 (ball_z) = 'x' is invalid", "bad"});
  EXPECT_EQ(k.count("failure_cause"), 0u);
  EXPECT_EQ(k.at("line"), "9");
}

std::vector<ResultRow> SampleRows() {
  std::vector<ResultRow> rows;
  auto add = [&](const std::string& id, bool ok, const std::string& cause, const std::string& err,
                 const std::string& mass) {
    ResultRow r = {{"id", id},
                   {"line", std::to_string(rows.size() + 2)},
                   {"success", ok ? "1" : "0"},
                   {"failure_cause", cause}};
    if (!err.empty()) r["landing_error_m"] = err;
    if (!mass.empty()) r["rand_mass_scale"] = mass;
    rows.push_back(r);
  };
  add("a", true, "none", "0.01", "0.9");
  add("b", true, "none", "0.03", "0.95");
  add("c", false, "landing_beyond_radius", "0.2", "1.1");
  add("d", false, "crashed", "", "1.1");
  add("e", true, "none", "0.02", "1.0");
  rows.push_back(
      {{"id", "bad"}, {"line", "7"}, {"success", "0"}, {"error", "a, \"quoted\"\nmessage"}});
  ResultRow f = {{"id", "f"},
                 {"line", "8"},
                 {"success", "0"},
                 {"failure_cause", "unknown"},
                 {"error", "the episode threw"},
                 {"rand_latency_ms", "4"}};
  rows.push_back(f);
  return rows;
}

TEST(BatchResults, TheSummaryCountsRatesPercentilesCausesAndFactorBins) {
  const auto s = SummarizeResults(SampleRows());
  EXPECT_EQ(s["cases"], 6);
  EXPECT_EQ(s["skipped_rows"], 1);
  EXPECT_EQ(s["success"], 3);
  EXPECT_DOUBLE_EQ(s["success_rate"]["rate"].get<double>(), 0.5);
  double lo, hi;
  WilsonInterval(3, 6, 1.959963984540054, &lo, &hi);
  EXPECT_DOUBLE_EQ(s["success_rate"]["ci95"][0].get<double>(), lo);
  EXPECT_DOUBLE_EQ(s["success_rate"]["ci95"][1].get<double>(), hi);
  const auto& le = s["landing_error_m"];
  EXPECT_EQ(le["landed"], 4);
  EXPECT_DOUBLE_EQ(le["median"].get<double>(), 0.025);
  EXPECT_DOUBLE_EQ(le["max"].get<double>(), 0.2);
  EXPECT_DOUBLE_EQ(le["p90"].get<double>(), Quantile({0.01, 0.02, 0.03, 0.2}, 0.9));
  EXPECT_EQ(s["failure_causes"]["none"], 3);
  EXPECT_EQ(s["failure_causes"]["crashed"], 1);
  EXPECT_EQ(s["failure_causes"]["unknown"], 1);
  EXPECT_EQ(s["failure_causes"]["timed_out"], 0);
  EXPECT_EQ(s["failure_causes"].size(), FailureCauses().size());
  // mass_scale over [0.9, 1.1] in 5 bins of 0.04: 0.9 | 0.95 | - | 1.0 | 1.1, 1.1 (last closed).
  const auto& bins = s["by_factor"]["mass_scale"]["bins"];
  ASSERT_EQ(bins.size(), 5u);
  EXPECT_DOUBLE_EQ(s["by_factor"]["mass_scale"]["range"][1].get<double>(), 1.1);
  const int counts[] = {1, 1, 1, 0, 2}, succ[] = {1, 1, 1, 0, 0};
  for (int b = 0; b < 5; ++b) {
    EXPECT_EQ(bins[b]["count"], counts[b]) << b;
    EXPECT_EQ(bins[b]["success"], succ[b]) << b;
  }
  EXPECT_TRUE(bins[3]["success_rate"].is_null());
  EXPECT_DOUBLE_EQ(bins[4]["success_rate"].get<double>(), 0.0);
  // A factor with one value: one bin.
  EXPECT_EQ(s["by_factor"]["latency_ms"]["bins"].size(), 1u);
  // Every row with an error, in order.
  ASSERT_EQ(s["errors"].size(), 2u);
  EXPECT_EQ(s["errors"][0]["id"], "bad");
  EXPECT_EQ(s["errors"][0]["line"], 7);
  EXPECT_EQ(s["errors"][1]["message"], "the episode threw");
}

TEST(BatchResults, NoCasesGiveNullRates) {
  const auto s = SummarizeResults({{{"id", "x"}, {"line", "2"}, {"error", "broken"}}});
  EXPECT_EQ(s["cases"], 0);
  EXPECT_TRUE(s["success_rate"]["rate"].is_null());
  EXPECT_TRUE(s["landing_error_m"]["median"].is_null());
}

// The merge property: the CSV read back gives the same CSV and the same summary.
TEST(BatchResults, ResultsCsvReadsBackToTheSameBytesAndSummary) {
  const std::vector<ResultRow> rows = SampleRows();
  const std::string csv = ResultsCsv(rows);
  // Header: the fixed columns, then the rand_ columns of any row, sorted.
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_EQ(header.substr(0, 8), "id,line,");
  EXPECT_TRUE(header.ends_with(",error,ball_y,ball_vy,target_y,rand_latency_ms,rand_mass_scale"))
      << header;
  const auto back = ParseResultsCsv(csv, "results.csv");
  ASSERT_EQ(back.size(), rows.size());
  EXPECT_EQ(back[5].at("error"), "a, \"quoted\"\nmessage");
  EXPECT_EQ(ResultsCsv(back), csv);
  EXPECT_EQ(SummarizeResults(back).dump(), SummarizeResults(rows).dump());
}

TEST(BatchResults, AForeignOrBrokenCsvIsRefusedWithItsLine) {
  EXPECT_THROW(ParseResultsCsv("", "r.csv"), UsageError);
  EXPECT_THROW(ParseResultsCsv("id,ball_x\n1,2\n", "r.csv"), UsageError);
  const std::string csv = ResultsCsv(SampleRows());
  try {
    ParseResultsCsv(csv + "x,9\n", "r.csv");
    ADD_FAILURE() << "a short row was read";
  } catch (const UsageError& e) {
    EXPECT_NE(std::string(e.what()).find("r.csv:10:"), std::string::npos) << e.what();
  }
  EXPECT_THROW(ParseResultsCsv(csv + "\"open", "r.csv"), UsageError);
  const std::string bad_column = csv.substr(0, csv.find('\n')) + ",extra\n";
  EXPECT_THROW(ParseResultsCsv(bad_column, "r.csv"), UsageError);
}

TEST(BatchResults, DigestsTellRowsApart) {
  Case a = MakeCase("a", 2), b = a;
  b.line = 40;  // the same row moved: the same episode
  EXPECT_EQ(CaseCanonical(a), CaseCanonical(b));
  b.request.target_x = std::nextafter(a.request.target_x, 1.0);
  EXPECT_NE(Digest(CaseCanonical(a)), Digest(CaseCanonical(b)));
  b = a;
  b.seed = 3;
  EXPECT_NE(CaseCanonical(a), CaseCanonical(b));
  EXPECT_EQ(Digest("a"), "af63dc4c8601ec8c");  // the published FNV-1a 64 of "a"
  EXPECT_EQ(Digest("").size(), 16u);
  EXPECT_EQ(Digest(""), "cbf29ce484222325");  // FNV-1a 64 offset basis
}

TEST(BatchResults, LateralColumnsAreWrittenAfterTheFixedOnesAndOptionalOnRead) {
  Case c = MakeCase("side", 2);
  c.request.ball_y = 0.03;
  c.request.target_y = -0.05;
  const ResultRow row = CaseResultRow(c, json{{"success", true}, {"failure_cause", "none"}});
  EXPECT_EQ(row.at("ball_y"), "0.03");
  EXPECT_EQ(row.at("ball_vy"), "0");
  EXPECT_EQ(row.at("target_y"), "-0.05");
  const std::string csv = ResultsCsv({row});
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_TRUE(header.ends_with(",upright_at_end,error,ball_y,ball_vy,target_y")) << header;
  EXPECT_EQ(ParseResultsCsv(csv, "results.csv").at(0).at("target_y"), "-0.05");
  // A results.csv of a bbq before the lateral columns still reads (fixed, then rand_).
  std::string old_header;
  for (const std::string& col : ResultColumns())
    old_header += (old_header.empty() ? "" : ",") + col;
  const std::string old_csv =
      old_header + ",rand_mass_scale\n" + std::string(ResultColumns().size(), ',') + "1.1\n";
  const auto old_rows = ParseResultsCsv(old_csv, "old.csv");
  ASSERT_EQ(old_rows.size(), 1u);
  EXPECT_EQ(old_rows[0].count("ball_y"), 0u);
  EXPECT_EQ(old_rows[0].at("rand_mass_scale"), "1.1");
  // Only part of them, or out of order: refused.
  EXPECT_THROW(ParseResultsCsv(old_header + ",ball_y,target_y\n", "r.csv"), UsageError);
  // A planar case keeps the key it had before the lateral columns; a lateral one differs.
  const Case planar = MakeCase("a", 2);
  EXPECT_EQ(CaseCanonical(planar).find("y="), std::string::npos) << CaseCanonical(planar);
  EXPECT_NE(CaseCanonical(planar), CaseCanonical(c));
  Case drift = planar;
  drift.request.ball_vy = 0.01;
  EXPECT_NE(CaseCanonical(planar), CaseCanonical(drift));
}

}  // namespace
}  // namespace bbq
