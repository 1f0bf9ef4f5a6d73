// results.csv rows (`bbq batch`'s table: one row per case, fixed columns first, then one
// `rand_<name>` column per randomised value found in any row's summary, sorted by name).
// The table is written by system/batch_results.h (numbers by ExactNumber, so they read back to the
// same double and a re-run uses exactly the recorded values). This header is its reader:
// (bbq sim --from-result): FindResultRow finds the row of a case id (columns by
//     header name; unknown extra columns ignored), RecordedEpisodeFromRow checks and returns
//     what the episode ran with: its request, latency, seed and truth.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bbq/io/csv.h"  // CsvField, ParseCsv
#include "bbq/model/jump_request.h"
#include "bbq/sim/randomize.h"

namespace bbq {

inline constexpr std::string_view kRandPrefix = "rand_";

// "rand_" + name.
std::string RandColumn(std::string_view name);

// The shortest text that reads back to the same double (std::to_chars), e.g. "0.1", "1e-07";
// "" (an empty cell) for a non-finite x.
std::string ExactNumber(double x);

// One row of a results table, with its header.
struct RecordedRow {
  std::string file;  // for messages
  int line = 0;      // 1-based line where the row starts
  std::vector<std::string> header, cells;

  // The cell of the column named `column`, null if the header has no such column.
  const std::string* Cell(std::string_view column) const;
  // "results.csv:7: column 9 (seed) =": the source of a cell in messages (io/validate.h).
  std::string Source(std::string_view column) const;
};

// The row of `text` whose `id` cell is `id`. CSV as io/csv.h reads it (RFC 4180, LF or CRLF,
// a UTF-8 byte-order mark, blank lines skipped). Throws UsageError naming `file` (and the line) for
// no header or no `id` column, a repeated column name, a row whose cell count differs from the
// header's, an unterminated quote, or no row (or more than one) with that id.
RecordedRow FindResultRow(const std::string& text, const std::string& file, const std::string& id);

// What a recorded episode ran with.
struct RecordedEpisode {
  std::string id;
  JumpRequest request;
  double latency_ms = 0.0;  // ms, the nominal loop latency (what the controllers were told)
  int seed = 0;
  std::optional<EpisodeTruth> truth;  // none: the row has no rand_ values (randomize was off)
};

// The row's columns ball_x, ball_z, ball_vx, ball_vz, target_x, target_z (finite numbers),
// ball_y, ball_vy, target_y if present (finite; absent or empty: 0, a results.csv from before
// them),
// latency_ms and seed (in the ranges of sim.latency_ms and sim.seed), and its rand_ values:
// either every EpisodeTruth name, each in its declared range, or none (all rand_ cells empty
// or no rand_ columns). Every number goes through io/validate.h. Throws UsageError naming the
// file, line and column for a missing column or cell, a bad number, a truth given in part, or
// a value in a rand_ column this bbq does not know (it could not be re-run exactly).
RecordedEpisode RecordedEpisodeFromRow(const RecordedRow& row);

// ReadTextFile(path) (IoError if unreadable), FindResultRow, RecordedEpisodeFromRow.
RecordedEpisode ReadRecordedEpisode(const std::string& path, const std::string& id);

}  // namespace bbq
