#include "bbq/io/csv.h"

#include "bbq/io/errors.h"

namespace bbq {

CsvRead ReadCsv(const std::string& text, const std::string& name, size_t max_records) {
  CsvRead out;
  size_t i = text.compare(0, 3, "\xEF\xBB\xBF") == 0 ? 3 : 0;
  int line = 1;
  while (i < text.size()) {
    CsvRecord r;
    r.line = line;
    std::string cell;
    bool quoted = false, was_quoted = false;
    for (bool end = false; !end;) {
      if (i >= text.size()) {
        if (quoted) {
          out.problem = name + ":" + std::to_string(r.line) +
                        ": a quoted field is not closed before the end of the file";
          return out;
        }
        break;
      }
      const char c = text[i++];
      if (quoted) {
        if (c != '"') {
          if (c == '\n' || (c == '\r' && (i >= text.size() || text[i] != '\n'))) ++line;
          cell += c;
        } else if (i < text.size() && text[i] == '"') {
          cell += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else if (c == '"' && cell.empty() && !was_quoted) {
        quoted = was_quoted = true;
      } else if (c == ',') {
        r.cells.push_back(std::move(cell));
        cell.clear();
        was_quoted = false;
      } else if (c == '\n' || c == '\r') {
        if (c == '\r' && i < text.size() && text[i] == '\n') ++i;
        ++line;
        end = true;
      } else {
        cell += c;
      }
    }
    // A blank line: one empty cell that was not written as "".
    if (r.cells.empty() && cell.empty() && !was_quoted) continue;
    r.cells.push_back(std::move(cell));
    if (out.records.size() == max_records) {
      out.truncated = true;
      return out;
    }
    out.records.push_back(std::move(r));
  }
  return out;
}

std::vector<CsvRecord> ParseCsv(const std::string& text, const std::string& name) {
  CsvRead read = ReadCsv(text, name);
  if (!read.problem.empty()) throw UsageError(read.problem);
  return std::move(read.records);
}

std::string CsvField(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string q = "\"";
  for (const char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
  return q + "\"";
}

}  // namespace bbq
