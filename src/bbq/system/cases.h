// CASES.csv (DESIGN.md §7): header `ball_x,ball_z,ball_vx,ball_vz,target_x,target_z`, optional
// columns `id`, `latency_ms`, `seed`; missing velocity = released at rest, missing target_z = 0;
// optional lateral columns `ball_y` (m), `ball_vy` (m/s), `target_y` (m), missing = 0 (in the
// robot's sagittal plane; the lateral rule of plan/prechecks.h decides what can be met).
// A broken row is reported with its line number and skipped; the rest are read. Every number
// goes through io/validate.h: finite; `latency_ms` and `seed` in the ranges the config declares
// for sim.latency_ms ([0, 20] ms) and sim.seed (an integer in [0, 1e9]). A row error names the
// cell as "column <1-based number> (<header name>) = '<value>'". LF or CRLF line endings and a
// UTF-8 byte-order mark are accepted; blank lines and lines starting with '#' are skipped.
// A case id names the case's folder in a batch (DIR/<id>/), so it is checked (CaseIdProblem):
// 1-64 characters of [A-Za-z0-9._-], not starting with '.', not one of the batch's own file
// names (results.csv, summary.json, ...: BatchFileNames(); case-insensitive), unique in the file
// (case-insensitive).
#pragma once

#include <string>
#include <vector>

#include "bbq/model/jump_request.h"

namespace bbq {

struct Case {
  int line = 0;    // 1-based line in the file
  std::string id;  // from the `id` column, or the line number
  JumpRequest request;
  double latency_ms = -1.0;  // < 0: not given (use the config's); given: in [0, 20], checked
  int seed = -1;             // < 0: not given; given: in [0, 1e9], checked
};

struct CaseError {
  int line = 0;
  std::string message;
  std::string id;  // the row's `id` cell as written (may be empty or invalid)
};

struct CaseFile {
  std::vector<Case> cases;
  std::vector<CaseError> errors;
};

// Why `id` cannot be a case id ("" if it can): the character set, the length, a leading '.',
// a name the batch writes itself. Duplicates are ParseCases' check.
std::string CaseIdProblem(const std::string& id);

// Throws IoError (io/errors.h) if the file cannot be read, UsageError naming file:line if the
// header is unusable (a missing required column, an unknown, empty or repeated one) or absent.
CaseFile ReadCases(const std::string& path);
CaseFile ParseCases(const std::string& text, const std::string& name);

}  // namespace bbq
