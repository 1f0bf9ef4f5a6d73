// Randomised episodes, the pure part (sim/randomize.h): the config section, and the sampling of
// one episode's truth from (params, seed): deterministic, inside the ranges, uniform.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "bbq/sim/randomize.h"
#include "bbq/system/config.h"
#include "config_error.h"

namespace bbq {
namespace {

using testing::ConfigErrorOf;

// The ranges each sampled name is drawn from (the release offsets are Gaussian: not here).
std::map<std::string, std::array<double, 2>> RangeByName(const RandomizeParams& p) {
  std::map<std::string, std::array<double, 2>> m;
  for (const auto& [key, range] : p.Ranges()) m[key] = range;
  return m;
}

TEST(RandomizeConfig, OffByDefaultWithTheIssuesRanges) {
  const Config c = LoadConfigOrDefault("");
  EXPECT_FALSE(c.randomize.enabled);
  const RandomizeParams& p = c.randomize;
  EXPECT_EQ(p.mass_scale, (std::array<double, 2>{0.9, 1.1}));
  EXPECT_EQ(p.trunk_com_dx_m, (std::array<double, 2>{-0.02, 0.02}));
  EXPECT_EQ(p.inertia_scale, (std::array<double, 2>{0.8, 1.2}));
  EXPECT_EQ(p.motor_strength_scale, (std::array<double, 2>{0.85, 1.1}));
  EXPECT_EQ(p.joint_damping_scale, (std::array<double, 2>{0.5, 2.0}));
  EXPECT_EQ(p.joint_friction_scale, (std::array<double, 2>{0.5, 2.0}));
  EXPECT_EQ(p.foot_friction, (std::array<double, 2>{0.4, 1.2}));
  EXPECT_EQ(p.latency_ms, (std::array<double, 2>{0.0, 16.0}));
  EXPECT_EQ(p.joint_noise_scale, (std::array<double, 2>{0.5, 2.0}));
  EXPECT_EQ(p.imu_noise_scale, (std::array<double, 2>{0.5, 2.0}));
  EXPECT_EQ(p.ball_restitution, (std::array<double, 2>{0.75, 0.85}));
  EXPECT_EQ(p.ball_mass_kg, (std::array<double, 2>{0.056, 0.0594}));
  EXPECT_EQ(p.ball_radius_m, (std::array<double, 2>{0.0327, 0.0343}));
  EXPECT_EQ(p.release_position_sigma_m, 0.0);
  EXPECT_EQ(p.release_velocity_sigma_mps, 0.0);
  // The shipped file says the same as the in-class defaults (it is loaded over them).
  EXPECT_EQ(DumpConfig(Config{}).substr(DumpConfig(Config{}).find("randomize:")),
            DumpConfig(c).substr(DumpConfig(c).find("randomize:")));
}

TEST(RandomizeConfig, StrictLikeEveryOtherSection) {
  EXPECT_TRUE(LoadConfigFromString("randomize:\n  enabled: true\n").randomize.enabled);
  EXPECT_EQ(LoadConfigFromString("randomize:\n  latency_ms: [4, 12]\n").randomize.latency_ms,
            (std::array<double, 2>{4.0, 12.0}));
  EXPECT_NE(
      ConfigErrorOf("randomize:\n  mas_scale: [1, 1]\n").find("unknown key 'randomize.mas_scale'"),
      std::string::npos);
  EXPECT_EQ(ConfigErrorOf("randomize:\n  latency_ms: [0, 30]\n"),
            "test.yaml:2: randomize.latency_ms[1] = '30' is invalid; allowed: [0, 20] ms");
  EXPECT_NE(ConfigErrorOf("randomize:\n  mass_scale: 1.0\n").find("a list of 2 numbers"),
            std::string::npos);
  EXPECT_NE(ConfigErrorOf("randomize:\n  enabled: maybe\n").find("true or false"),
            std::string::npos);
  // A range's low end above its high end, with the key's line.
  EXPECT_EQ(ConfigErrorOf("randomize:\n  enabled: true\n  foot_friction: [1.2, 0.4]\n"),
            "test.yaml:3: randomize.foot_friction = '[1.2, 0.4]' is invalid; allowed: a range "
            "[lo, hi] with lo <= hi");
  // lo = hi is a fixed value.
  EXPECT_EQ(ConfigErrorOf("randomize:\n  foot_friction: [0.7, 0.7]\n"), "");
  // The dump loads back to itself with the section in it.
  Config c;
  c.randomize.enabled = true;
  c.randomize.ball_restitution = {0.7, 0.9};
  EXPECT_EQ(DumpConfig(LoadConfigFromString(DumpConfig(c))), DumpConfig(c));
  EXPECT_NE(DumpConfig(c).find("  ball_restitution: [0.7, 0.9]"), std::string::npos);
}

TEST(Randomize, SameSeedSameTruthWhateverElseIsSampled) {
  RandomizeParams p;
  p.release_position_sigma_m = 0.01;
  p.release_velocity_sigma_mps = 0.05;
  std::vector<EpisodeTruth> forward;
  for (std::uint64_t seed = 0; seed < 200; ++seed) forward.push_back(SampleEpisodeTruth(p, seed));
  // Backwards, interleaved with other seeds: the same values for every seed.
  for (std::uint64_t seed = 200; seed-- > 0;) {
    SampleEpisodeTruth(p, seed * 7919 + 13);
    EXPECT_EQ(SampleEpisodeTruth(p, seed).Named(), forward[seed].Named()) << seed;
  }
  // Different seeds give different values (every factor of 200 draws distinct).
  std::map<std::string, std::set<double>> distinct;
  for (const EpisodeTruth& t : forward)
    for (const auto& [name, value] : t.Named()) distinct[name].insert(value);
  for (const auto& [name, values] : distinct) {
    if (name == "latency_jitter_ms") {  // a setting, copied
      EXPECT_EQ(values.size(), 1u);
      continue;
    }
    EXPECT_EQ(values.size(), forward.size()) << name;
  }
  // A factor's stream is its own: changing another factor's range changes nothing else.
  RandomizeParams q = p;
  q.mass_scale = {0.5, 0.6};
  const auto a = SampleEpisodeTruth(p, 42).Named(), b = SampleEpisodeTruth(q, 42).Named();
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) {
    if (a[i].first == "mass_scale")
      EXPECT_NE(a[i].second, b[i].second);
    else
      EXPECT_EQ(a[i].second, b[i].second) << a[i].first;
  }
}

TEST(Randomize, ValuesStayInTheirRangesAndAreUniform) {
  const RandomizeParams p;
  const auto ranges = RangeByName(p);
  constexpr int kSeeds = 5000, kBins = 10;
  std::map<std::string, std::vector<int>> bins;
  std::map<std::string, double> sum;
  std::vector<double> mass, latency;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const EpisodeTruth t = SampleEpisodeTruth(p, 1000003ull * seed + 17);
    mass.push_back(t.mass_scale);
    latency.push_back(t.latency_ms);
    for (const auto& [name, value] : t.Named()) {
      const auto r = ranges.find(name);
      if (r == ranges.end()) continue;  // the release offsets (sigma 0 here: 0), the jitter
      const auto [lo, hi] = r->second;
      ASSERT_GE(value, lo) << name;
      ASSERT_LE(value, hi) << name;
      auto& b = bins[name];
      b.resize(kBins);
      ++b[std::min(kBins - 1, static_cast<int>(kBins * (value - lo) / (hi - lo)))];
      sum[name] += value;
    }
  }
  ASSERT_EQ(bins.size(), ranges.size());
  for (const auto& [name, b] : bins) {
    // 500 expected per bin, sd ~21: every bin within 20 % (~4.7 sd) of it.
    for (int k = 0; k < kBins; ++k)
      EXPECT_NEAR(b[k], kSeeds / kBins, kSeeds / kBins / 5) << name << " bin " << k;
    const auto [lo, hi] = ranges.at(name);
    EXPECT_NEAR(sum[name] / kSeeds, 0.5 * (lo + hi), 0.02 * (hi - lo)) << name;
  }
  // Two factors are uncorrelated.
  double mm = 0, ml = 0, cov = 0, vm = 0, vl = 0;
  for (int i = 0; i < kSeeds; ++i) mm += mass[i] / kSeeds, ml += latency[i] / kSeeds;
  for (int i = 0; i < kSeeds; ++i) {
    cov += (mass[i] - mm) * (latency[i] - ml);
    vm += (mass[i] - mm) * (mass[i] - mm);
    vl += (latency[i] - ml) * (latency[i] - ml);
  }
  EXPECT_LT(std::abs(cov / std::sqrt(vm * vl)), 0.05);
}

TEST(Randomize, ReleaseNoiseIsGaussianWithTheGivenSigmaAndZeroWhenOff) {
  RandomizeParams p;
  EXPECT_EQ(SampleEpisodeTruth(p, 3).release_dp_m, (std::array<double, 3>{0, 0, 0}));
  EXPECT_EQ(SampleEpisodeTruth(p, 3).release_dv_mps, (std::array<double, 3>{0, 0, 0}));
  for (int seed = 0; seed < 20; ++seed)  // +0, not -0 (which a results row would show as "-0")
    for (double x : SampleEpisodeTruth(p, seed).release_dp_m) EXPECT_FALSE(std::signbit(x));
  p.release_position_sigma_m = 0.01;
  p.release_velocity_sigma_mps = 0.1;
  constexpr int kSeeds = 5000;
  std::array<double, 6> sum{}, sq{};
  int within_one_sigma = 0;
  for (int seed = 0; seed < kSeeds; ++seed) {
    const EpisodeTruth t = SampleEpisodeTruth(p, seed);
    for (int k = 0; k < 3; ++k) {
      sum[k] += t.release_dp_m[k], sq[k] += t.release_dp_m[k] * t.release_dp_m[k];
      sum[3 + k] += t.release_dv_mps[k], sq[3 + k] += t.release_dv_mps[k] * t.release_dv_mps[k];
    }
    within_one_sigma += std::abs(t.release_dp_m[0]) < 0.01;
  }
  for (int k = 0; k < 6; ++k) {
    const double sigma = k < 3 ? 0.01 : 0.1;
    EXPECT_NEAR(sum[k] / kSeeds, 0.0, 0.05 * sigma) << k;              // 3.5 sd of the mean
    EXPECT_NEAR(std::sqrt(sq[k] / kSeeds), sigma, 0.04 * sigma) << k;  // ~4 sd
  }
  EXPECT_NEAR(within_one_sigma / double(kSeeds), 0.6827, 0.025);  // the normal's 68 %
}

TEST(Randomize, DegenerateRangeIsThatValue) {
  RandomizeParams p;
  p.foot_friction = {0.7, 0.7};
  p.latency_ms = {8.0, 8.0};
  for (int seed = 0; seed < 50; ++seed) {
    EXPECT_EQ(SampleEpisodeTruth(p, seed).foot_friction, 0.7);
    EXPECT_EQ(SampleEpisodeTruth(p, seed).latency_ms, 8.0);
  }
}

TEST(Randomize, EveryValueIsNamedWithItsUnit) {
  const auto named = EpisodeTruth{}.Named();
  std::set<std::string> names;
  for (const auto& [name, value] : named) names.insert(name);
  EXPECT_EQ(names.size(), named.size());  // no repeats
  EXPECT_EQ(named.size(), 20u);
  for (const char* n :
       {"mass_scale",          "trunk_com_dx_m",       "inertia_scale",   "motor_strength_scale",
        "joint_damping_scale", "joint_friction_scale", "foot_friction",   "latency_ms",
        "latency_jitter_ms",   "joint_noise_scale",    "imu_noise_scale", "ball_restitution",
        "ball_mass_kg",        "ball_radius_m",        "release_dx_m",    "release_dy_m",
        "release_dz_m",        "release_dvx_mps",      "release_dvy_mps", "release_dvz_mps"})
    EXPECT_TRUE(names.count(n)) << n;
}

TEST(Randomize, RestitutionAndDampingRatioAreInverse) {
  // The shipped ball-trunk damping ratio 0.075 is the calibrated e ~ 0.79.
  EXPECT_NEAR(RestitutionForDampingRatio(0.075), 0.7896, 1e-4);
  for (double e : {0.3, 0.5, 0.75, 0.789, 0.85, 0.95})
    EXPECT_NEAR(RestitutionForDampingRatio(DampingRatioForRestitution(e)), e, 1e-12) << e;
  EXPECT_GT(DampingRatioForRestitution(0.75), DampingRatioForRestitution(0.85));
}

TEST(Randomize, UniformDrawsDependOnSeedStreamAndIndexOnly) {
  EXPECT_EQ(EpisodeUniform(5, "latency_jitter", 7), EpisodeUniform(5, "latency_jitter", 7));
  EXPECT_NE(EpisodeUniform(5, "latency_jitter", 7), EpisodeUniform(5, "latency_jitter", 8));
  EXPECT_NE(EpisodeUniform(5, "latency_jitter", 7), EpisodeUniform(6, "latency_jitter", 7));
  EXPECT_NE(EpisodeUniform(5, "latency_jitter", 7), EpisodeUniform(5, "mass_scale", 7));
  double lo = 1, hi = 0;
  for (int i = 0; i < 10000; ++i) {
    const double u = EpisodeUniform(1, "x", i);
    lo = std::min(lo, u), hi = std::max(hi, u);
  }
  EXPECT_GE(lo, 0.0);
  EXPECT_LT(hi, 1.0);
  EXPECT_LT(lo, 0.001);
  EXPECT_GT(hi, 0.999);
}

}  // namespace
}  // namespace bbq
