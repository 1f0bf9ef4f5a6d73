#include "bbq/sim/randomize.h"

#include <algorithm>
#include <cmath>

#include "bbq/io/digest.h"

namespace bbq {
namespace {

// SplitMix64's finaliser: a bijection of 64-bit words that mixes every input bit into every
// output bit.
std::uint64_t Mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

// Uniform on [lo, hi] (the clamp: lo + (hi - lo) u may round one ulp above hi).
double Uniform(const std::array<double, 2>& range, std::uint64_t seed, std::string_view name) {
  const double x = range[0] + (range[1] - range[0]) * EpisodeUniform(seed, name);
  return std::min(std::max(x, range[0]), range[1]);
}

// A standard normal number from the stream `name` (Box-Muller; |z| <= 8.6).
double Normal(std::uint64_t seed, std::string_view name) {
  const double u1 = 1.0 - EpisodeUniform(seed, name, 0);  // (0, 1]
  const double u2 = EpisodeUniform(seed, name, 1);
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * M_PI * u2);
}

}  // namespace

double EpisodeUniform(std::uint64_t seed, std::string_view stream, std::uint64_t index) {
  // The stream's key: FNV-1a of its name.
  const std::uint64_t h = Mix(Mix(Mix(seed) ^ Fnv1a64(stream)) ^ index);
  return static_cast<double>(h >> 11) * 0x1.0p-53;  // 53 bits: [0, 1)
}

std::vector<std::pair<std::string, std::array<double, 2>>> RandomizeParams::Ranges() const {
  std::vector<std::pair<std::string, std::array<double, 2>>> out;
  struct Collect {
    std::vector<std::pair<std::string, std::array<double, 2>>>* out;
    void operator()(const char* name, std::array<double, 2>& r, double, double, const char*) {
      out->emplace_back(name, r);
    }
    void operator()(const char*, double&, double, double, const char*) {}
    void operator()(const char*, bool&) {}
  } collect{&out};
  RandomizeParams copy = *this;
  copy.visit(collect);
  return out;
}

std::vector<std::pair<std::string, double>> EpisodeTruth::Named() const {
  std::vector<std::pair<std::string, double>> out;
  auto collect = [&out](const char* name, double& x, double, double, const char*) {
    out.emplace_back(name, x);
  };
  EpisodeTruth copy = *this;
  copy.visit(collect);
  return out;
}

EpisodeTruth SampleEpisodeTruth(const RandomizeParams& p, std::uint64_t seed) {
  EpisodeTruth t;
#define BBQ_SAMPLE_FACTOR(name, lo, hi, unit) t.name = Uniform(p.name, seed, #name);
  BBQ_RANDOM_RANGE_FACTORS(BBQ_SAMPLE_FACTOR)
#undef BBQ_SAMPLE_FACTOR
  t.latency_jitter_ms = p.latency_jitter_ms;
  const char* const axes[3] = {"x", "y", "z"};
  for (int k = 0; k < 3; ++k) {
    const std::string dp = std::string("release_d") + axes[k] + "_m";
    const std::string dv = std::string("release_dv") + axes[k] + "_mps";
    // sigma 0: exactly +0 (not -0 from 0 times a negative draw).
    const double sp = p.release_position_sigma_m, sv = p.release_velocity_sigma_mps;
    t.release_dp_m[k] = sp > 0.0 ? sp * Normal(seed, dp) : 0.0;
    t.release_dv_mps[k] = sv > 0.0 ? sv * Normal(seed, dv) : 0.0;
  }
  return t;
}

double DampingRatioForRestitution(double e) {
  const double l = std::log(e);
  return -l / std::sqrt(M_PI * M_PI + l * l);
}

double RestitutionForDampingRatio(double z) {
  return std::exp(-M_PI * z / std::sqrt(1.0 - z * z));
}

}  // namespace bbq
