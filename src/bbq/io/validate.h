// The one validation layer for every number and every enumerated word that enters bbq: the
// command line (apps/bbq), the case CSV (system/cases.h) and the YAML config (system/config.h).
//
// A value is text plus the source it came from. It is accepted only if it is written as a
// plain decimal number (integers: as an integer), finite, and in its closed range [lo, hi];
// nothing falls back to a default. A refusal throws UsageError (io/errors.h) with one line:
//   <source> '<value>' is invalid; allowed: <range>
// where the source names where the value came from, e.g.
//   "bbq sim: --latency-ms"               a flag
//   "cases.csv:7: column 9 (seed) ="      a CSV cell (1-based column number and header name)
//   "run.yaml:4: planner.knots ="         a YAML key (file:line and the dotted key)
// and the range says the unit: "[0, 20] ms", "an integer in [0, 1000000000]", "one of: fast,
// ipopt". Accepted forms: real `[+-]digits[.digits][(e|E)[+-]digits]` (also `.5`, `5.`);
// integer `[+-]digits`. Refused: "", whitespace, "nan", "inf", hex ("0x10"), "1e20" or "3.5"
// for an integer, anything out of range (1e400 overflows: not finite).
#pragma once

#include <initializer_list>
#include <limits>
#include <string>

namespace bbq {

// What a number may be: [lo, hi] in `unit` ("" or "-": dimensionless, not printed), and
// whether it must be an integer. lo = -inf, hi = +inf: any finite number.
struct NumberRange {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  std::string unit;
  bool integer = false;

  // "[0, 20] ms", "an integer in [1, 64]", "a finite number (m)".
  std::string Describe() const;
};

// Shortest round-tripping-enough form used in every message and in `bbq config`: 10 digits.
std::string FormatNumber(double x);

// Throws UsageError "<source> '<value>' is invalid; allowed: <allowed>".
[[noreturn]] void RefuseValue(const std::string& source, const std::string& value,
                              const std::string& allowed);

// Parses `text` as a number in `range` (integers included: the result is then integral).
double ParseNumber(const std::string& text, const std::string& source, const NumberRange& range);
double ParseReal(const std::string& text, const std::string& source, double lo, double hi,
                 const std::string& unit);
// Parses `text` as an integer in [lo, hi].
long long ParseInteger(const std::string& text, const std::string& source, long long lo,
                       long long hi, const std::string& unit = "");

// `text` if it is one of `allowed`, else a refusal listing them ("one of: fast, ipopt").
const std::string& CheckChoice(const std::string& text, const std::string& source,
                               std::initializer_list<const char*> allowed);
// "one of: fast, ipopt"
std::string DescribeChoices(std::initializer_list<const char*> allowed);

}  // namespace bbq
