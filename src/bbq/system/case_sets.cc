#include "bbq/system/case_sets.h"

#include <random>
#include <stdexcept>

#include "bbq/system/result_row.h"  // ExactNumber

namespace bbq {
namespace {

constexpr double kBallXMin = 0.0, kBallXMax = 0.5, kBallZMin = 1.5, kBallZMax = 2.0;
constexpr double kTargetXMin = 0.5, kTargetXMax = 1.5, kTargetZMin = 0.0, kTargetZMax = 0.5;

}  // namespace

std::vector<JumpRequest> PaperGrid(int n) {
  if (n < 1) throw std::invalid_argument("PaperGrid: n must be >= 1");
  auto at = [n](double lo, double hi, int i) { return n == 1 ? lo : lo + (hi - lo) * i / (n - 1); };
  std::vector<JumpRequest> grid;
  const int total = n * n * n * n;
  grid.reserve(total);
  for (int c = 0; c < total; ++c) {
    // Mixed-radix reflected (Gray) order: digit d runs backwards when the sum of the higher
    // *reflected* digits is odd, so every step changes one index by one.
    int rest = c, digits[4], idx[4];
    for (int d = 3; d >= 0; --d) {
      digits[d] = rest % n;
      rest /= n;
    }
    int parity = 0;
    for (int d = 0; d < 4; ++d) {
      idx[d] = (parity % 2) ? n - 1 - digits[d] : digits[d];
      parity += idx[d];
    }
    JumpRequest r;
    r.ball_x = at(kBallXMin, kBallXMax, idx[0]);
    r.ball_z = at(kBallZMin, kBallZMax, idx[1]);
    r.target_x = at(kTargetXMin, kTargetXMax, idx[2]);
    r.target_z = at(kTargetZMin, kTargetZMax, idx[3]);
    grid.push_back(r);
  }
  return grid;
}

std::vector<JumpRequest> RandomInPaperBox(int count, uint64_t seed) {
  if (count < 0) throw std::invalid_argument("RandomInPaperBox: count must be >= 0");
  std::mt19937_64 rng(seed);
  // 53 random bits -> [0, 1), exactly representable.
  auto uniform = [&rng](double lo, double hi) {
    return lo + (hi - lo) * static_cast<double>(rng() >> 11) * 0x1.0p-53;
  };
  std::vector<JumpRequest> cases(count);
  for (JumpRequest& r : cases) {
    r.ball_x = uniform(kBallXMin, kBallXMax);
    r.ball_z = uniform(kBallZMin, kBallZMax);
    r.target_x = uniform(kTargetXMin, kTargetXMax);
    r.target_z = uniform(kTargetZMin, kTargetZMax);
  }
  return cases;
}

std::vector<Case> MakeCases(const std::vector<JumpRequest>& requests, const std::string& prefix,
                            double latency_ms, long long first_seed) {
  const std::string last = std::to_string(requests.empty() ? 0 : requests.size() - 1);
  std::vector<Case> cases;
  cases.reserve(requests.size());
  for (size_t i = 0; i < requests.size(); ++i) {
    Case c;
    std::string num = std::to_string(i);
    c.id = prefix + std::string(last.size() - num.size(), '0') + num;
    c.line = 0;
    c.request = requests[i];
    c.latency_ms = latency_ms;
    c.seed = first_seed < 0 ? -1 : static_cast<int>(first_seed + static_cast<long long>(i));
    cases.push_back(c);
  }
  return cases;
}

std::string FormatCases(const std::vector<Case>& cases, const std::vector<std::string>& comment) {
  std::string s;
  for (const std::string& line : comment) s += "# " + line + "\n";
  const bool latency = !cases.empty() && cases[0].latency_ms >= 0;
  const bool seed = !cases.empty() && cases[0].seed >= 0;
  s += "id,ball_x,ball_z,ball_vx,ball_vz,target_x,target_z";
  if (latency) s += ",latency_ms";
  if (seed) s += ",seed";
  s += "\n";
  for (const Case& c : cases) {
    const JumpRequest& r = c.request;
    s += c.id;
    for (double x : {r.ball_x, r.ball_z, r.ball_vx, r.ball_vz, r.target_x, r.target_z})
      s += "," + ExactNumber(x);
    if (latency) s += "," + ExactNumber(c.latency_ms);
    if (seed) s += "," + std::to_string(c.seed);
    s += "\n";
  }
  return s;
}

}  // namespace bbq
