// Small parsing helpers shared by the verbs.
#pragma once

#include <cmath>
#include <cstdlib>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "bbq/plan/jump_problem.h"

namespace bbq::app {

// "1,2[,3,4]" -> numbers; throws std::invalid_argument naming the flag and the expected form.
inline std::vector<double> ParseList(const std::string& text, const std::string& flag,
                                     const std::vector<size_t>& allowed_sizes,
                                     const std::string& form) {
  std::vector<double> v;
  std::stringstream s(text);
  std::string cell;
  while (std::getline(s, cell, ',')) {
    char* end = nullptr;
    const double x = std::strtod(cell.c_str(), &end);
    if (cell.empty() || *end != '\0' || !std::isfinite(x))
      throw std::invalid_argument(flag + " '" + text + "': '" + cell +
                                  "' is not a finite number (expected " + form + ")");
    v.push_back(x);
  }
  for (size_t n : allowed_sizes)
    if (v.size() == n) return v;
  throw std::invalid_argument(flag + " '" + text + "': expected " + form);
}

// --ball X,Z[,VX,VZ] and --target X[,Z] into a request.
inline JumpRequest ParseRequest(const std::string& ball, const std::string& target) {
  JumpRequest r;
  const auto b = ParseList(ball, "--ball", {2, 4}, "X,Z or X,Z,VX,VZ in m and m/s");
  const auto t = ParseList(target, "--target", {1, 2}, "X or X,Z in m");
  r.ball_x = b[0];
  r.ball_z = b[1];
  r.ball_vx = b.size() == 4 ? b[2] : 0.0;
  r.ball_vz = b.size() == 4 ? b[3] : 0.0;
  r.target_x = t[0];
  r.target_z = t.size() == 2 ? t[1] : 0.0;
  return r;
}

}  // namespace bbq::app
