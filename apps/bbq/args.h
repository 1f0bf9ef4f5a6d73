// Small parsing helpers shared by the verbs.
//
// Every numeric option is taken as text (std::optional<std::string>: given or not, never a
// sentinel value) and goes through the validation layer (io/validate.h), so a value that was
// given is applied or refused with one line naming the flag, the value and the allowed range;
// nothing falls back to a default. Flags that set a config key use the key's declared range
// (SetConfigValue, system/config.h).
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "bbq/io/validate.h"
#include "bbq/model/jump_request.h"
#include "bbq/system/config.h"

namespace bbq::app {

// A comma-separated list "a,b[,c,d]" of finite numbers: element i is named names[i] and has
// unit units[i]; the list must have one of `allowed_sizes` elements (`form` describes them).
// `source` is "bbq sim: --ball". Throws UsageError (io/errors.h).
inline std::vector<double> ParseList(const std::string& text, const std::string& source,
                                     const std::vector<size_t>& allowed_sizes,
                                     const std::string& form, const std::vector<std::string>& names,
                                     const std::vector<std::string>& units) {
  std::vector<std::string> cells(1);
  for (char c : text) {
    if (c == ',')
      cells.emplace_back();
    else
      cells.back() += c;
  }
  bool size_ok = false;
  for (size_t n : allowed_sizes) size_ok = size_ok || cells.size() == n;
  if (!size_ok) RefuseValue(source, text, form);
  std::vector<double> v;
  for (size_t i = 0; i < cells.size(); ++i)
    v.push_back(ParseNumber(cells[i], source + ": " + names[i] + " =",
                            NumberRange{-std::numeric_limits<double>::infinity(),
                                        std::numeric_limits<double>::infinity(), units[i], false}));
  return v;
}

// --ball X,Z[,VX,VZ], --target X[,Z[,Y]] and --ball-y Y[,VY] (empty: not given, 0) into a
// request; `verb` is "bbq sim". The ranges of the request itself are checked by
// ValidateRequest (plan/planner.h).
inline JumpRequest ParseRequest(const std::string& verb, const std::string& ball,
                                const std::string& target, const std::string& ball_y = "") {
  JumpRequest r;
  const auto b = ParseList(ball, verb + ": --ball", {2, 4}, "X,Z or X,Z,VX,VZ (m, m/s)",
                           {"X", "Z", "VX", "VZ"}, {"m", "m", "m/s", "m/s"});
  const auto t = ParseList(target, verb + ": --target", {1, 2, 3}, "X, X,Z or X,Z,Y (m)",
                           {"X", "Z", "Y"}, {"m", "m", "m"});
  if (!ball_y.empty()) {
    const auto y = ParseList(ball_y, verb + ": --ball-y", {1, 2}, "Y or Y,VY (m, m/s)", {"Y", "VY"},
                             {"m", "m/s"});
    r.ball_y = y[0];
    r.ball_vy = y.size() == 2 ? y[1] : 0.0;
  }
  r.target_y = t.size() == 3 ? t[2] : 0.0;
  r.ball_x = b[0];
  r.ball_z = b[1];
  r.ball_vx = b.size() == 4 ? b[2] : 0.0;
  r.ball_vz = b.size() == 4 ? b[3] : 0.0;
  r.target_x = t[0];
  r.target_z = t.size() >= 2 ? t[1] : 0.0;
  return r;
}

// Applies a flag that sets the config key `key` if it was given: "bbq sim", "--latency-ms".
inline void ApplyOption(Config& config, const std::optional<std::string>& text,
                        const std::string& key, const std::string& verb, const std::string& flag) {
  if (text) SetConfigValue(config, key, *text, verb + ": " + flag);
}

// An integer option in [lo, hi] if given, else `fallback` (the option's documented default).
inline long long IntegerOption(const std::optional<std::string>& text, long long fallback,
                               long long lo, long long hi, const std::string& verb,
                               const std::string& flag, const std::string& unit = "") {
  return text ? ParseInteger(*text, verb + ": " + flag, lo, hi, unit) : fallback;
}

// A real option in [lo, hi] if given, else `fallback`.
inline double RealOption(const std::optional<std::string>& text, double fallback, double lo,
                         double hi, const std::string& verb, const std::string& flag,
                         const std::string& unit) {
  return text ? ParseReal(*text, verb + ": " + flag, lo, hi, unit) : fallback;
}

}  // namespace bbq::app
