#include "bbq/system/cases.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>

#include "bbq/io/errors.h"
#include "bbq/io/run_folder.h"
#include "bbq/io/text_file.h"
#include "bbq/io/validate.h"
#include "bbq/system/config.h"

namespace bbq {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t");
    const auto e = cell.find_last_not_of(" \t");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

// The header: column name -> 0-based index. Throws UsageError naming the header line for an
// empty cell, a repeated name, an unknown name or a missing required one.
std::map<std::string, int> ParseHeader(const std::vector<std::string>& cells,
                                       const std::string& where) {
  static const char* const kKnown[] = {"ball_x",   "ball_z",   "ball_vx", "ball_vz",
                                       "target_x", "target_z", "id",      "latency_ms",
                                       "seed",     "ball_y",   "ball_vy", "target_y"};
  const std::string expected =
      " (need ball_x,ball_z,target_x; optional ball_vx,ball_vz,target_z,id,latency_ms,seed,"
      "ball_y,ball_vy,target_y)";
  std::map<std::string, int> col;
  for (int i = 0; i < static_cast<int>(cells.size()); ++i) {
    const std::string& key = cells[i];
    const std::string at = where + "header column " + std::to_string(i + 1);
    if (key.empty()) throw UsageError(at + " is empty" + expected);
    if (std::find(std::begin(kKnown), std::end(kKnown), key) == std::end(kKnown))
      throw UsageError(at + ": unknown column '" + key + "'" + expected);
    if (const auto [it, fresh] = col.emplace(key, i); !fresh)
      throw UsageError(at + ": '" + key + "' repeats column " + std::to_string(it->second + 1));
  }
  for (const char* req : {"ball_x", "ball_z", "target_x"})
    if (!col.count(req)) throw UsageError(where + "header lacks column '" + req + "'" + expected);
  return col;
}

std::string Lower(std::string s) {
  for (char& ch : s) ch = static_cast<char>(std::tolower(static_cast<unsigned char>(ch)));
  return s;
}

// The id check of one row: CaseIdProblem, then uniqueness within the file (`seen`: lower-case
// id -> line). "" if the id is usable.
std::string CheckCaseId(const std::string& id, int line, std::map<std::string, int>* seen) {
  const std::string bad = CaseIdProblem(id);
  if (!bad.empty()) return bad;
  const auto [it, fresh] = seen->emplace(Lower(id), line);
  if (!fresh)
    return "id '" + id + "' repeats the id of line " + std::to_string(it->second) +
           " (ids are unique, ignoring case)";
  return "";
}

}  // namespace

std::string CaseIdProblem(const std::string& id) {
  constexpr size_t kMaxLength = 64;
  // Quoted for the message with anything unprintable as '?', at most kMaxLength characters.
  std::string shown;
  for (size_t i = 0; i < id.size() && i < kMaxLength; ++i)
    shown += std::isprint(static_cast<unsigned char>(id[i])) ? id[i] : '?';
  if (id.size() > kMaxLength) shown += "...";
  const std::string what = "id '" + shown + "' ";
  if (id.empty()) return "id is empty";
  if (id.size() > kMaxLength)
    return what + "is " + std::to_string(id.size()) + " characters long (at most 64)";
  for (char ch : id)
    if (!std::isalnum(static_cast<unsigned char>(ch)) && ch != '.' && ch != '_' && ch != '-')
      return what + "has a character outside A-Z a-z 0-9 . _ - (it names the case's folder)";
  if (id[0] == '.') return what + "starts with '.'";
  for (const std::string& name : BatchFileNames())
    if (Lower(id) == name) return what + "is the name of a file the batch writes itself";
  return "";
}

CaseFile ParseCases(const std::string& text, const std::string& name) {
  CaseFile file;
  // A UTF-8 byte-order mark (spreadsheet exports) is not part of the first column's name.
  const bool bom = text.compare(0, 3, "\xEF\xBB\xBF") == 0;
  std::istringstream in(bom ? text.substr(3) : text);
  // The per-row overrides, in the ranges the config declares for them (one range per quantity).
  const NumberRange latency_range = ConfigRange("sim.latency_ms");
  const NumberRange seed_range = ConfigRange("sim.seed");
  const NumberRange position{-kInf, kInf, "m", false}, speed{-kInf, kInf, "m/s", false};
  std::string line;
  int n = 0;
  std::map<std::string, int> col;
  std::map<std::string, int> ids;  // lower-case id -> line
  while (std::getline(in, line)) {
    ++n;
    if (!line.empty() && line.back() == '\r') line.pop_back();  // CRLF line endings
    if (line.find_first_not_of(" \t") == std::string::npos || line[0] == '#') continue;
    const auto cells = SplitCsv(line);
    if (col.empty()) {
      col = ParseHeader(cells, name + ":" + std::to_string(n) + ": ");
      continue;
    }
    if (cells.size() != col.size()) {
      file.errors.push_back({n,
                             "expected " + std::to_string(col.size()) +
                                 " columns (as in the header), got " + std::to_string(cells.size()),
                             ""});
      continue;
    }
    Case c;
    c.line = n;
    c.id = std::to_string(n);
    std::string error;
    // Column `key` through the validation layer; an empty optional cell is "not given".
    auto number = [&](const char* key, const NumberRange& range, bool required, double* x) {
      auto it = col.find(key);
      if (it == col.end() || (!required && cells[it->second].empty()) || !error.empty()) return;
      try {
        *x = ParseNumber(cells[it->second],
                         "column " + std::to_string(it->second + 1) + " (" + key + ") =", range);
      } catch (const UsageError& e) {
        error = e.what();
      }
    };
    number("ball_x", position, true, &c.request.ball_x);
    number("ball_z", position, true, &c.request.ball_z);
    c.request.ball_vx = c.request.ball_vz = 0.0;
    number("ball_vx", speed, false, &c.request.ball_vx);
    number("ball_vz", speed, false, &c.request.ball_vz);
    number("target_x", position, true, &c.request.target_x);
    c.request.target_z = 0.0;
    number("target_z", position, false, &c.request.target_z);
    c.request.ball_y = c.request.ball_vy = c.request.target_y = 0.0;  // the sagittal plane
    number("ball_y", position, false, &c.request.ball_y);
    number("ball_vy", speed, false, &c.request.ball_vy);
    number("target_y", position, false, &c.request.target_y);
    number("latency_ms", latency_range, false, &c.latency_ms);
    double seed = -1.0;
    number("seed", seed_range, false, &seed);
    if (seed >= 0.0) c.seed = static_cast<int>(seed);  // integral and in [0, 1e9]: checked
    std::string id_cell;
    if (auto it = col.find("id"); it != col.end() && !cells[it->second].empty())
      c.id = id_cell = cells[it->second];
    if (const std::string bad = CheckCaseId(c.id, n, &ids); !bad.empty() && error.empty())
      error = bad;
    if (!error.empty()) {
      file.errors.push_back({n, error, id_cell});
      continue;
    }
    file.cases.push_back(c);
  }
  if (col.empty()) throw UsageError(name + ": no header row");
  return file;
}

CaseFile ReadCases(const std::string& path) {
  return ParseCases(ReadTextFile(path, "cases file"), path);
}

}  // namespace bbq
