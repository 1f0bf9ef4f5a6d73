#include "bbq/io/cases.h"

#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "bbq/io/errors.h"
#include "bbq/io/run_folder.h"

namespace bbq {
namespace {

std::vector<std::string> SplitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream s(line);
  while (std::getline(s, cell, ',')) {
    const auto b = cell.find_first_not_of(" \t\r");
    const auto e = cell.find_last_not_of(" \t\r");
    out.push_back(b == std::string::npos ? "" : cell.substr(b, e - b + 1));
  }
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

bool ParseDouble(const std::string& s, double* x) {
  if (s.empty()) return false;
  char* end = nullptr;
  *x = std::strtod(s.c_str(), &end);
  return end && *end == '\0' && std::isfinite(*x);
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
  std::istringstream in(text);
  std::string line;
  int n = 0;
  std::map<std::string, int> col;
  std::map<std::string, int> ids;  // lower-case id -> line
  while (std::getline(in, line)) {
    ++n;
    if (line.find_first_not_of(" \t\r") == std::string::npos || line[0] == '#') continue;
    const auto cells = SplitCsv(line);
    if (col.empty()) {
      for (int i = 0; i < static_cast<int>(cells.size()); ++i) col[cells[i]] = i;
      for (const char* req : {"ball_x", "ball_z", "target_x"})
        if (!col.count(req))
          throw UsageError(name + ":" + std::to_string(n) + ": header lacks column '" + req +
                           "' (need ball_x,ball_z,target_x; optional "
                           "ball_vx,ball_vz,target_z,id,latency_ms,seed)");
      for (const auto& [key, i] : col)
        if (key != "ball_x" && key != "ball_z" && key != "ball_vx" && key != "ball_vz" &&
            key != "target_x" && key != "target_z" && key != "id" && key != "latency_ms" &&
            key != "seed")
          throw UsageError(name + ":" + std::to_string(n) + ": unknown column '" + key + "'");
      continue;
    }
    if (cells.size() != col.size()) {
      file.errors.push_back({n,
                             "expected " + std::to_string(col.size()) + " columns, got " +
                                 std::to_string(cells.size()),
                             ""});
      continue;
    }
    Case c;
    c.line = n;
    c.id = std::to_string(n);
    std::string error;
    auto number = [&](const char* key, double* x, bool required) {
      auto it = col.find(key);
      if (it == col.end() || (!required && cells[it->second].empty())) return;
      if (!ParseDouble(cells[it->second], x) && error.empty())
        error = std::string(key) + " = '" + cells[it->second] + "' is not a finite number";
    };
    number("ball_x", &c.request.ball_x, true);
    number("ball_z", &c.request.ball_z, true);
    c.request.ball_vx = c.request.ball_vz = 0.0;
    number("ball_vx", &c.request.ball_vx, false);
    number("ball_vz", &c.request.ball_vz, false);
    number("target_x", &c.request.target_x, true);
    c.request.target_z = 0.0;
    number("target_z", &c.request.target_z, false);
    number("latency_ms", &c.latency_ms, false);
    double seed = -1.0;
    number("seed", &seed, false);
    if (seed >= 0.0) c.seed = static_cast<int>(seed);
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
  std::ifstream f(path);
  if (!f) throw IoError(path + ": cannot read the cases file");
  std::stringstream s;
  s << f.rdbuf();
  return ParseCases(s.str(), path);
}

}  // namespace bbq
