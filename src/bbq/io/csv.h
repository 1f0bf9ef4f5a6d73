// The one CSV reader and writer of the tables bbq reads back (results.csv of `bbq batch`, the
// re-run reader, `bbq merge`, `bbq report`). RFC 4180: a field that starts with a quote is
// quoted and may hold commas, doubled quotes ("") and line breaks; a quote inside an unquoted
// field is an ordinary character. Records end at LF, CRLF or a lone CR; a UTF-8 byte-order
// mark at the start is not part of the first field; blank lines are skipped. Cells are kept
// as they are (no trimming).
//
// The case file (system/cases.h) is not read here: its format is another one (lines starting with
// '#' are comments, cells are trimmed, no quoting, a broken row is skipped with its line).
#pragma once

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

namespace bbq {

struct CsvRecord {
  int line = 0;  // 1-based line where the record starts
  std::vector<std::string> cells;
};

// The records of `text` in order. Throws UsageError "name:LINE: a quoted field is not closed
// before the end of the file" (LINE: where that record starts) for an unterminated quote.
std::vector<CsvRecord> ParseCsv(const std::string& text, const std::string& name);

// The same reader for a caller that reports problems instead of throwing (bbq report):
// at most `max_records` records are read (`truncated`: there were more); an unterminated
// quote ends the reading, the records before it kept, `problem` the message ParseCsv throws.
struct CsvRead {
  std::vector<CsvRecord> records;
  bool truncated = false;
  std::string problem;  // "" when the whole text was read
};
CsvRead ReadCsv(const std::string& text, const std::string& name,
                size_t max_records = std::numeric_limits<size_t>::max());

// One CSV field as written: quoted when it holds a comma, a quote or a line break (doubling
// its quotes); as it is otherwise.
std::string CsvField(const std::string& s);

}  // namespace bbq
