// results.csv rows (system/result_row.h): the rand_ columns written so they read back exactly, and
// one row read back by id with every number checked.
#include <gtest/gtest.h>

#include <cstdlib>
#include <map>
#include <string>
#include <vector>

#include "bbq/io/errors.h"
#include "bbq/sim/randomize.h"
#include "bbq/system/batch_results.h"
#include "bbq/system/result_row.h"

namespace bbq {
namespace {

const char* const kFixed =
    "id,line,ball_x,ball_z,ball_vx,ball_vz,target_x,target_z,latency_ms,seed,success,"
    "failure_cause,plan_status,hit,second_contact,landing_x,landing_y,landing_error_m,"
    "takeoff_position_error_m,takeoff_velocity_error_mps,upright_at_end,error";

// A results table: the fixed columns, an extra column, then the rand_ columns of `truths`.
std::string Table(const std::vector<std::pair<std::string, std::optional<EpisodeTruth>>>& rows) {
  // The rand_ columns: every truth's names (Named() is the same list for every truth), sorted
  // as results.csv sorts them.
  std::map<std::string, size_t> rand;  // column -> index in Named()
  for (const auto& [id, truth] : rows)
    if (truth)
      for (size_t k = 0; k < truth->Named().size(); ++k)
        rand.emplace(RandColumn(truth->Named()[k].first), k);
  std::string t = std::string(kFixed) + ",future_column";
  for (const auto& [c, k] : rand) t += "," + c;
  t += "\r\n";
  for (size_t i = 0; i < rows.size(); ++i) {
    t += rows[i].first + "," + std::to_string(i + 2) + "," + ExactNumber(0.1 * (i + 1)) +
         ",1.56,0,-0.5,1,0.25,8,7,0,missed_hit,solved,1,0,0.9,0,0.1,0.01,0.02,1," +
         CsvField("a message, with \"quotes\"\nand a line break") + ",x";
    for (const auto& [c, k] : rand)
      t += "," + (rows[i].second ? ExactNumber(rows[i].second->Named()[k].second) : "");
    t += "\r\n";
  }
  return t;
}

EpisodeTruth SomeTruth(std::uint64_t seed) {
  RandomizeParams p;
  p.release_position_sigma_m = 0.003;
  p.release_velocity_sigma_mps = 0.02;
  return SampleEpisodeTruth(p, seed);
}

std::string UsageErrorOf(const std::string& text, const std::string& id) {
  try {
    RecordedEpisodeFromRow(FindResultRow(text, "results.csv", id));
  } catch (const UsageError& e) {
    return e.what();
  }
  return "";
}

TEST(ResultRow, ExactNumbersReadBackToTheSameDouble) {
  for (double x : {0.1, 1.0 / 3.0, 0.0566666666666666666, -1e-7, 123456.789, 5e-324, 0.0}) {
    const std::string s = ExactNumber(x);
    EXPECT_EQ(std::strtod(s.c_str(), nullptr), x) << s;
  }
  EXPECT_EQ(ExactNumber(0.1), "0.1");
  EXPECT_EQ(ExactNumber(8.0), "8");
}

TEST(ResultRow, RandColumnsAreTheSortedUnionOfTheRecordedNames) {
  nlohmann::json a, b, none;
  a["randomized"] = {{"mass_scale", 1.05}, {"ball_mass_kg", 0.057}};
  b["randomized"] = {{"latency_ms", 3.5}, {"mass_scale", 0.95}};
  none["randomized"] = nlohmann::json::object();
  Case c;
  c.id = "c";
  const std::string csv =
      ResultsCsv({CaseResultRow(c, a), CaseResultRow(c, b), CaseResultRow(c, none),
                  CaseResultRow(c, nlohmann::json{{"error", "crashed"}})});
  const std::string header = csv.substr(0, csv.find('\n'));
  EXPECT_NE(header.find(",rand_ball_mass_kg,rand_latency_ms,rand_mass_scale"), std::string::npos)
      << header;
  const std::vector<ResultRow> rows = ParseResultsCsv(csv, "results.csv");
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].at("rand_mass_scale"), "1.05");
  EXPECT_EQ(rows[0].count("rand_latency_ms"), 0u);  // empty cell
  EXPECT_EQ(rows[2].count("rand_mass_scale"), 0u);
  EXPECT_EQ(ResultsCsv({CaseResultRow(c, none)}).find("rand_"), std::string::npos);
}

TEST(ResultRow, RowReadsBackTheRecordedEpisodeExactly) {
  const EpisodeTruth t1 = SomeTruth(11), t2 = SomeTruth(12);
  const std::string text = Table({{"first", t1}, {"second", t2}, {"plain", std::nullopt}});
  const RecordedEpisode e = RecordedEpisodeFromRow(FindResultRow(text, "results.csv", "second"));
  EXPECT_EQ(e.id, "second");
  EXPECT_EQ(e.request.ball_x, 0.1 * 2);
  EXPECT_EQ(e.request.ball_z, 1.56);
  EXPECT_EQ(e.request.ball_vz, -0.5);
  EXPECT_EQ(e.request.target_x, 1.0);
  EXPECT_EQ(e.request.target_z, 0.25);
  EXPECT_EQ(e.latency_ms, 8.0);
  EXPECT_EQ(e.seed, 7);
  ASSERT_TRUE(e.truth.has_value());
  EXPECT_EQ(e.truth->Named(), t2.Named());  // every value bit for bit
  // A row of an episode without randomisation: no truth.
  EXPECT_FALSE(RecordedEpisodeFromRow(FindResultRow(text, "results.csv", "plain")).truth);
  // Without any rand_ column too.
  EXPECT_FALSE(
      RecordedEpisodeFromRow(FindResultRow(Table({{"p", std::nullopt}}), "r.csv", "p")).truth);
  // The row's line is where it starts (the quoted line break makes rows two lines long).
  EXPECT_EQ(FindResultRow(text, "results.csv", "second").line, 4);
}

TEST(ResultRow, BadRowsAreRefusedNamingFileLineAndColumn) {
  const std::string good = Table({{"a", SomeTruth(1)}, {"b", std::nullopt}});
  EXPECT_EQ(UsageErrorOf(good, "zzz"), "results.csv: no row with id 'zzz'");
  // A number that is not one, named by line and column.
  std::string bad = good;
  bad.replace(bad.find(",1.56,"), 6, ",1.5x,");
  EXPECT_EQ(UsageErrorOf(bad, "a"),
            "results.csv:2: column 4 (ball_z) = '1.5x' is invalid; allowed: a finite number (m)");
  // A seed out of its range, an empty one (a row that never ran).
  std::string seed = good;
  seed.replace(seed.find(",8,7,"), 5, ",8,-3,");
  EXPECT_NE(UsageErrorOf(seed, "a").find("column 10 (seed) = '-3' is invalid"), std::string::npos)
      << UsageErrorOf(seed, "a");
  // A truth in part.
  const std::string text = Table({{"a", SomeTruth(1)}});
  const size_t header_end = text.find("\r\n");
  std::string partial = text;
  const size_t last = partial.rfind(',');
  partial.erase(last + 1, partial.size() - last - 3);  // empty the last rand_ cell
  EXPECT_NE(UsageErrorOf(partial, "a").find("records 19 randomised values but not rand_"),
            std::string::npos)
      << UsageErrorOf(partial, "a");
  // A value in a rand_ column this bbq does not know.
  std::string unknown = text;
  unknown.insert(header_end, ",rand_gravity_scale");
  unknown.insert(unknown.size() - 2, ",1.1");
  EXPECT_NE(UsageErrorOf(unknown, "a").find("(rand_gravity_scale) = '1.1': a randomised value"),
            std::string::npos)
      << UsageErrorOf(unknown, "a");
  // A rand_ value out of its declared range.
  EpisodeTruth t = SomeTruth(1);
  t.mass_scale = 3.0;
  EXPECT_NE(UsageErrorOf(Table({{"a", t}}), "a")
                .find("(rand_mass_scale) = '3' is invalid; allowed: [0.5, 2]"),
            std::string::npos);
  // Structure: a row with a missing cell, a repeated id, no id column, a repeated column, an
  // open quote, a missing fixed column.
  EXPECT_NE(UsageErrorOf(std::string(kFixed) + "\na,1\n", "a").find("results.csv:2: 2 cells"),
            std::string::npos);
  const std::string twice = good + good.substr(good.find("\r\n") + 2);
  EXPECT_NE(UsageErrorOf(twice, "a").find("id 'a' repeats the row of line 2"), std::string::npos)
      << UsageErrorOf(twice, "a");
  EXPECT_NE(UsageErrorOf("ball_x,ball_z\n1,2\n", "a").find("no 'id' column"), std::string::npos);
  EXPECT_NE(UsageErrorOf("id,seed,seed\na,1,1\n", "a").find("'seed' repeats column 2"),
            std::string::npos);
  EXPECT_NE(UsageErrorOf("id,error\na,\"open\n", "a").find("not closed"), std::string::npos);
  EXPECT_EQ(UsageErrorOf("id,ball_x\na,1\n", "a"),
            "results.csv: no column 'ball_z' (a results.csv of bbq batch has it)");
  EXPECT_NE(UsageErrorOf("", "a").find("no header"), std::string::npos);
}

TEST(ResultRow, ByteOrderMarkAndBlankLinesAreAccepted) {
  const std::string text = "\xEF\xBB\xBF" + Table({{"a", SomeTruth(4)}}) + "\r\n\r\n";
  EXPECT_EQ(RecordedEpisodeFromRow(FindResultRow(text, "r.csv", "a")).truth->Named(),
            SomeTruth(4).Named());
}

TEST(ResultRow, LateralColumnsReadBackAndAreZeroWhenAbsent) {
  const std::string text = std::string(kFixed) +
                           ",ball_y,ball_vy,target_y\n"
                           "side,2,0,1.56,0,0,1,0,8,7,1,none,solved,1,0,1,0.05,0.01,0.01,0.02,1,"
                           ",0.03,-0.01,0.05\n";
  const RecordedEpisode e = RecordedEpisodeFromRow(FindResultRow(text, "results.csv", "side"));
  EXPECT_EQ(e.request.ball_y, 0.03);
  EXPECT_EQ(e.request.ball_vy, -0.01);
  EXPECT_EQ(e.request.target_y, 0.05);
  // A table without them (Table(): a bbq before them): the sagittal plane.
  const RecordedEpisode old =
      RecordedEpisodeFromRow(FindResultRow(Table({{"p", std::nullopt}}), "r.csv", "p"));
  EXPECT_EQ(old.request.ball_y, 0.0);
  EXPECT_EQ(old.request.target_y, 0.0);
  // A bad cell is refused naming its column.
  std::string bad = text;
  bad.replace(bad.rfind("0.05"), 4, "inf");
  EXPECT_NE(UsageErrorOf(bad, "side").find("column 25 (target_y)"), std::string::npos)
      << UsageErrorOf(bad, "side");
}

}  // namespace
}  // namespace bbq
