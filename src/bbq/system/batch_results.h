// The result table of `bbq batch` (README "Batch"): results.csv, one row per row of the case
// set in case-file order, and the pure summary of it (summary.json) that both `bbq batch` and
// `bbq merge` compute from the same table, so a sharded run merged and an unsharded run give
// byte-identical files.
//
// results.csv: the fixed columns kResultColumns, the lateral columns LateralResultColumns, then
// `rand_<name>` for every name found in any row's `randomized` object (sorted by name). Numbers are
// written so they read back exactly (std::to_chars, shortest round-trip form); booleans 0/1; a cell
// with nothing to say is empty. Fields are quoted as RFC 4180 says (a comma, a quote or a line
// break). A row whose `failure_cause` is empty is a skipped row of the case file (a broken row or a
// refused request: never an episode), with the reason in `error`; every other row is a case that
// ran or was meant to (failure_cause "none" for a success, "unknown" where the episode summary had
// no failure_cause: an episode that threw, or a summary of a version without one).
//
// Neither file holds a wall or CPU time (those go to throughput.json).
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bbq/system/cases.h"
#include "bbq/system/result_row.h"  // ExactNumber, CsvField

namespace bbq {

// The fixed columns of results.csv, in order.
const std::vector<std::string>& ResultColumns();
// The lateral columns ball_y, ball_vy, target_y (the case's lateral request), written right
// after the fixed ones; a results.csv without them (an older bbq) still reads (then 0).
const std::vector<std::string>& LateralResultColumns();

// The failure causes an episode can end with (episode summary `failure_cause`), in the order
// summary.json lists them; "crashed" and "timed_out" are the batch's own (the episode never
// returned), "unknown" a summary without a cause.
const std::vector<std::string>& FailureCauses();

// One row of results.csv: column name -> cell text (absent = empty cell).
using ResultRow = std::map<std::string, std::string>;

// The row of a case from its episode summary (as written to DIR/<id>/summary.json; may be an
// error summary {"error": ..., "success": false}).
ResultRow CaseResultRow(const Case& c, const nlohmann::json& summary);
// The row of a skipped row of the case file.
ResultRow SkippedResultRow(const CaseError& e);

// results.csv for `rows` (in the order given: case-file order).
std::string ResultsCsv(const std::vector<ResultRow>& rows);
// Reads results.csv text (as ResultsCsv writes it; `name` for messages; CSV as io/csv.h reads
// it). Throws UsageError naming name:line for a header without the fixed columns, a row with
// the wrong number of cells or an unterminated quote.
std::vector<ResultRow> ParseResultsCsv(const std::string& text, const std::string& name);

// summary.json of a batch (pure: the same rows give the same JSON, in any build):
//   cases (rows that are cases), skipped_rows, success (count),
//   success_rate {rate, ci95 [lo, hi], method}: the Wilson score interval at 95 % (z = 1.96),
//     over the cases (null rate when there are none),
//   landing_error_m {landed, median, p90, p99, max} over the cases that landed (percentiles by
//     linear interpolation between the closest ranks, numpy's default; null when none landed),
//   failure_causes {cause: count} over the cases: every cause of FailureCauses() (0 included),
//     then any other found, by name,
//   by_factor {name: {range [min, max], bins [{lo, hi, count, success, success_rate}]}} for
//     every rand_ column: the sampled range (min to max over the cases) in kFactorBins equal
//     bins (the last one closed; a single value: one bin), success_rate null for an empty bin,
//   errors [{id, line, message}]: every row with an error, in row order.
constexpr int kFactorBins = 5;
nlohmann::ordered_json SummarizeResults(const std::vector<ResultRow>& rows);

// A SummarizeResults summary for a person, as `bbq batch` and `bbq merge` print it: "N cases,
// K successes (r %, 95 % CI lo-hi %), landing error median / p90 / max, S skipped rows" and,
// if any case failed, a second line "failures: <cause> <count>, ...".
std::string SummaryText(const nlohmann::ordered_json& summary);
// Every row ran and succeeded (no failed case, no skipped row): the batch's exit status 0.
bool EveryRowSucceeded(const nlohmann::ordered_json& summary);

// The re-plans of a batch's episodes (their summaries' "replans": system/closed_loop.h), the
// issue #11 figure "re-plan cost in the loop": thread CPU and modelled time per re-plan
// (median, p90, p99, max, ms), re-plans per episode (median, max) over the episodes that
// re-planned at all, and the count of each outcome. CPU is this machine's: `bbq batch` writes
// it to throughput.json, not to the deterministic summary.json.
class ReplanStats {
 public:
  void Add(const nlohmann::json& episode_summary);  // no "replans" array: not counted
  size_t count() const { return cpu_ms_.size(); }
  // {re_plans, episodes, per_episode {median, max}, cpu_ms {median, p90, p99, max},
  //  modelled_ms {...}, outcomes {name: count}}; the figures null without re-plans.
  nlohmann::ordered_json Json() const;
  // "R re-plans in E episodes (median P per episode): CPU median / p90 / p99 / max ms, modelled
  // ..."; empty without re-plans.
  std::string Text() const;

 private:
  std::vector<double> cpu_ms_, modelled_ms_, per_episode_;
  std::map<std::string, size_t> outcomes_;
};

// The Wilson score interval of `successes` of `n` at z (95 %: 1.959963984540054); n > 0.
void WilsonInterval(size_t successes, size_t n, double z, double* lo, double* hi);
// The p-quantile (p in [0, 1]) of sorted values by linear interpolation; values not empty.
double Quantile(const std::vector<double>& sorted, double p);

// 64-bit FNV-1a of `text` as 16 hex digits: the digests of the batch manifest (a change
// detector for configs and case rows, not a cryptographic hash).
std::string Digest(const std::string& text);
// The canonical text of a case row (id, request, latency_ms, seed; not its line number), the
// input of its digest: two rows with equal canonical text are the same episode.
std::string CaseCanonical(const Case& c);

}  // namespace bbq
