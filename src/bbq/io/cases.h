// CASES.csv (DESIGN.md §7): header `ball_x,ball_z,ball_vx,ball_vz,target_x,target_z`, optional
// columns `id`, `latency_ms`, `seed`; missing velocity = released at rest, missing target_z = 0.
// A broken row is reported with its line number and skipped; the rest are read.
#pragma once

#include <string>
#include <vector>

#include "bbq/plan/jump_problem.h"

namespace bbq {

struct Case {
  int line = 0;             // 1-based line in the file
  std::string id;           // from the `id` column, or the line number
  JumpRequest request;
  double latency_ms = -1.0; // < 0: not given (use the config's)
  int seed = -1;            // < 0: not given
};

struct CaseError {
  int line = 0;
  std::string message;
};

struct CaseFile {
  std::vector<Case> cases;
  std::vector<CaseError> errors;
};

// Throws std::runtime_error if the file cannot be read or its header is unusable.
CaseFile ReadCases(const std::string& path);
CaseFile ParseCases(const std::string& text, const std::string& name);

}  // namespace bbq
