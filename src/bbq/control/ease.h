// Cubic ease on [0, 1], used to blend controller references smoothly in time:
//   s(u) = u² (3 − 2u),  s(0) = 0, s(1) = 1, s'(0) = s'(1) = 0;  u is clamped to [0, 1].
#pragma once

#include <algorithm>

namespace bbq {

// Returns s(u) and, in *ds, ds/du (0 outside [0, 1]).
inline double CubicEase(double u, double* ds) {
  if (u <= 0.0 || u >= 1.0) {
    *ds = 0.0;
    return u <= 0.0 ? 0.0 : 1.0;
  }
  *ds = 6.0 * u * (1.0 - u);
  return u * u * (3.0 - 2.0 * u);
}

}  // namespace bbq
