// Generated case sets in the CASES.csv format (system/cases.h, DESIGN.md §7).
//
// The paper's box (§V-C-1): ball centre at release x ∈ [0, 0.5] m, z ∈ [1.5, 2.0] m, at rest;
// target x ∈ [0.5, 1.5] m, z ∈ [0, 0.5] m. PaperGrid is the planner test's 10^4 grid over it;
// RandomInPaperBox draws cases uniformly inside it. Both are pure and deterministic: the
// random draw uses std::mt19937_64 (fully specified by the C++ standard) and its own mapping of
// 53 random bits to [0, 1), so a seed gives the same cases on every platform.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "bbq/model/jump_request.h"
#include "bbq/system/cases.h"

namespace bbq {

// n values per axis (n >= 1), endpoints included, ball at rest; n^4 requests ordered as a
// snake (boustrophedon): consecutive requests are one grid step apart (the planner bench's
// warm start of case i uses the solution of case i - 1).
std::vector<JumpRequest> PaperGrid(int n);

// `count` requests uniform in the paper's box, ball at rest.
std::vector<JumpRequest> RandomInPaperBox(int count, uint64_t seed);

// Cases with ids "<prefix><index>" (index zero-padded to the width of count - 1), the given
// latency (ms, < 0: no latency column) and seeds first_seed, first_seed + 1, ... (< 0: no seed
// column).
std::vector<Case> MakeCases(const std::vector<JumpRequest>& requests, const std::string& prefix,
                            double latency_ms, long long first_seed);

// CSV text of `cases`: `comment` lines (each prefixed "# "), the header, one row a case.
// Numbers are written in the shortest form that reads back to the same double.
std::string FormatCases(const std::vector<Case>& cases, const std::vector<std::string>& comment);

}  // namespace bbq
