#include "bbq/system/result_row.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <map>
#include <set>

#include "bbq/io/csv.h"
#include "bbq/io/errors.h"
#include "bbq/io/text_file.h"
#include "bbq/io/validate.h"
#include "bbq/system/config.h"

namespace bbq {
namespace {

// A number of the row's column `column` in `range`, which must be present and non-empty.
double RowNumber(const RecordedRow& row, std::string_view column, const NumberRange& range) {
  const std::string* cell = row.Cell(column);
  if (!cell)
    throw UsageError(row.file + ": no column '" + std::string(column) +
                     "' (a results.csv of bbq batch has it)");
  return ParseNumber(*cell, row.Source(column), range);
}

// An optional column (the lateral ones, absent from the results of a bbq before them): 0 when
// the column is absent or its cell empty.
double OptionalRowNumber(const RecordedRow& row, std::string_view column,
                         const NumberRange& range) {
  const std::string* cell = row.Cell(column);
  if (!cell || cell->empty()) return 0.0;
  return ParseNumber(*cell, row.Source(column), range);
}

}  // namespace

std::string RandColumn(std::string_view name) {
  return std::string(kRandPrefix) + std::string(name);
}

std::string ExactNumber(double x) {
  if (!std::isfinite(x)) return "";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof(buf), x);
  return std::string(buf, res.ptr);
}

const std::string* RecordedRow::Cell(std::string_view column) const {
  for (size_t i = 0; i < header.size() && i < cells.size(); ++i)
    if (header[i] == column) return &cells[i];
  return nullptr;
}

std::string RecordedRow::Source(std::string_view column) const {
  for (size_t i = 0; i < header.size(); ++i)
    if (header[i] == column)
      return file + ":" + std::to_string(line) + ": column " + std::to_string(i + 1) + " (" +
             std::string(column) + ") =";
  return file + ":" + std::to_string(line) + ": " + std::string(column) + " =";
}

RecordedRow FindResultRow(const std::string& text, const std::string& file, const std::string& id) {
  const std::vector<CsvRecord> records = ParseCsv(text, file);
  if (records.empty()) throw UsageError(file + ": no header (an empty file)");
  const CsvRecord& head = records[0];
  std::map<std::string, size_t> columns;
  for (size_t i = 0; i < head.cells.size(); ++i)
    if (const auto [it, fresh] = columns.emplace(head.cells[i], i); !fresh)
      throw UsageError(file + ":" + std::to_string(head.line) + ": header column " +
                       std::to_string(i + 1) + " '" + head.cells[i] + "' repeats column " +
                       std::to_string(it->second + 1));
  const auto id_column = columns.find("id");
  if (id_column == columns.end())
    throw UsageError(file + ":" + std::to_string(head.line) + ": the header has no 'id' column");
  std::optional<RecordedRow> found;
  for (size_t k = 1; k < records.size(); ++k) {
    const CsvRecord& r = records[k];
    if (r.cells.size() != head.cells.size())
      throw UsageError(file + ":" + std::to_string(r.line) + ": " + std::to_string(r.cells.size()) +
                       " cells where the header has " + std::to_string(head.cells.size()));
    if (r.cells[id_column->second] != id) continue;
    if (found)
      throw UsageError(file + ":" + std::to_string(r.line) + ": id '" + id +
                       "' repeats the row of line " + std::to_string(found->line));
    found = RecordedRow{file, r.line, head.cells, r.cells};
  }
  if (!found) throw UsageError(file + ": no row with id '" + id + "'");
  return *found;
}

RecordedEpisode RecordedEpisodeFromRow(const RecordedRow& row) {
  RecordedEpisode e;
  e.id = *row.Cell("id");
  const NumberRange any{-std::numeric_limits<double>::infinity(),
                        std::numeric_limits<double>::infinity(), "", false};
  e.request.ball_x = RowNumber(row, "ball_x", {any.lo, any.hi, "m", false});
  e.request.ball_z = RowNumber(row, "ball_z", {any.lo, any.hi, "m", false});
  e.request.ball_vx = RowNumber(row, "ball_vx", {any.lo, any.hi, "m/s", false});
  e.request.ball_vz = RowNumber(row, "ball_vz", {any.lo, any.hi, "m/s", false});
  e.request.target_x = RowNumber(row, "target_x", {any.lo, any.hi, "m", false});
  e.request.target_z = RowNumber(row, "target_z", {any.lo, any.hi, "m", false});
  e.request.ball_y = OptionalRowNumber(row, "ball_y", {any.lo, any.hi, "m", false});
  e.request.ball_vy = OptionalRowNumber(row, "ball_vy", {any.lo, any.hi, "m/s", false});
  e.request.target_y = OptionalRowNumber(row, "target_y", {any.lo, any.hi, "m", false});
  e.latency_ms = RowNumber(row, "latency_ms", ConfigRange("sim.latency_ms"));
  e.seed = static_cast<int>(RowNumber(row, "seed", ConfigRange("sim.seed")));

  // The rand_ cells: all of the truth's names, or none.
  EpisodeTruth truth;
  std::set<std::string> known;
  int given = 0;
  std::string first_missing;
  auto read = [&](const char* name, double& field, double lo, double hi, const char* unit) {
    const std::string column = RandColumn(name);
    known.insert(column);
    const std::string* cell = row.Cell(column);
    if (!cell || cell->empty()) {
      if (first_missing.empty()) first_missing = column;
      return;
    }
    field = ParseNumber(*cell, row.Source(column), NumberRange{lo, hi, unit, false});
    ++given;
  };
  truth.visit(read);
  for (size_t i = 0; i < row.header.size(); ++i) {
    const std::string& column = row.header[i];
    if (column.compare(0, kRandPrefix.size(), kRandPrefix) == 0 && !known.count(column) &&
        !row.cells[i].empty())
      throw UsageError(row.Source(column) + " '" + row.cells[i] +
                       "': a randomised value this bbq does not know; the episode cannot be "
                       "re-run exactly");
  }
  if (given > 0 && !first_missing.empty())
    throw UsageError(row.file + ":" + std::to_string(row.line) + ": the row records " +
                     std::to_string(given) + " randomised values but not " + first_missing +
                     " (a truth is given whole or not at all)");
  if (given > 0) e.truth = truth;
  return e;
}

RecordedEpisode ReadRecordedEpisode(const std::string& path, const std::string& id) {
  return RecordedEpisodeFromRow(FindResultRow(ReadTextFile(path, "results file"), path, id));
}

}  // namespace bbq
