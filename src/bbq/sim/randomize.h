// Randomised episodes (issue #12 §1): the robot and ball truth of one episode, drawn from the
// config section `randomize` and the episode's seed. Pure: no MuJoCo here (sim/simulation.cc
// applies a truth to the MuJoCo model; config/default.yaml says what each factor does there).
//
// The controllers never see a truth: they keep the nominal config (robot, ball, collision,
// world, sim.latency_ms). Only the simulated robot and ball differ from it.
//
// Sampling (SampleEpisodeTruth) is a pure function of (RandomizeParams, seed): every factor
// has its own stream, a hash of (seed, factor name) (SplitMix64; no std:: distribution, whose
// output differs between standard libraries), so an episode's values do not depend on the
// order cases run in, on other cases, or on the ranges of the other factors. Range factors
// are uniform on their [lo, hi]; the release offsets are zero-mean Gaussian (Box-Muller).
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace bbq {

// Every factor drawn from a range, once: X(name, lo, hi, unit), [lo, hi] the interval its
// configured range (RandomizeParams) and a recorded value (EpisodeTruth) must lie in. Both
// structs visit their field of that name through this list, so a factor is named, bounded
// and given its unit in one place (a factor added here without its two fields does not compile).
#define BBQ_RANDOM_RANGE_FACTORS(X)       \
  X(mass_scale, 0.5, 2.0, "-")            \
  X(trunk_com_dx_m, -0.1, 0.1, "m")       \
  X(inertia_scale, 0.5, 2.0, "-")         \
  X(motor_strength_scale, 0.5, 1.5, "-")  \
  X(joint_damping_scale, 0.0, 10.0, "-")  \
  X(joint_friction_scale, 0.0, 10.0, "-") \
  X(foot_friction, 0.01, 5.0, "-")        \
  X(latency_ms, 0.0, 20.0, "ms")          \
  X(joint_noise_scale, 0.0, 10.0, "-")    \
  X(imu_noise_scale, 0.0, 10.0, "-")      \
  X(ball_restitution, 0.3, 0.95, "-")     \
  X(ball_mass_kg, 0.001, 1.0, "kg")       \
  X(ball_radius_m, 0.01, 0.1, "m")

// The config section `randomize`. Each [lo, hi] range is a closed interval (lo <= hi, checked
// when the config is loaded; lo = hi gives that value in every episode).
struct RandomizeParams {
  bool enabled = false;  // off: every episode runs the nominal model (no truth at all)
  // Robot truth.
  std::array<double, 2> mass_scale = {0.9, 1.1};             // -
  std::array<double, 2> trunk_com_dx_m = {-0.02, 0.02};      // m
  std::array<double, 2> inertia_scale = {0.8, 1.2};          // -
  std::array<double, 2> motor_strength_scale = {0.85, 1.1};  // -
  std::array<double, 2> joint_damping_scale = {0.5, 2.0};    // -
  std::array<double, 2> joint_friction_scale = {0.5, 2.0};   // -
  std::array<double, 2> foot_friction = {0.4, 1.2};          // -
  std::array<double, 2> latency_ms = {0.0, 16.0};            // ms
  double latency_jitter_ms = 1.0;                            // ms, per-tick extra delay bound
  std::array<double, 2> joint_noise_scale = {0.5, 2.0};      // -
  std::array<double, 2> imu_noise_scale = {0.5, 2.0};        // -
  // Ball truth.
  std::array<double, 2> ball_restitution = {0.75, 0.85};   // -
  std::array<double, 2> ball_mass_kg = {0.056, 0.0594};    // kg
  std::array<double, 2> ball_radius_m = {0.0327, 0.0343};  // m
  double release_position_sigma_m = 0.0;                   // m, per axis (x, y, z)
  double release_velocity_sigma_mps = 0.0;                 // m/s, per axis

  template <class V>
  void visit(V& v) {
    v("enabled", enabled);
#define BBQ_VISIT_FACTOR(name, lo, hi, unit) v(#name, name, lo, hi, unit);
    BBQ_RANDOM_RANGE_FACTORS(BBQ_VISIT_FACTOR)
#undef BBQ_VISIT_FACTOR
    v("latency_jitter_ms", latency_jitter_ms, 0.0, 20.0, "ms");
    v("release_position_sigma_m", release_position_sigma_m, 0.0, 0.1, "m");
    v("release_velocity_sigma_mps", release_velocity_sigma_mps, 0.0, 1.0, "m/s");
  }

  // The [lo, hi] ranges by key, in declaration order (for the lo <= hi check of the loader).
  std::vector<std::pair<std::string, std::array<double, 2>>> Ranges() const;
};

// One episode's truth: what the simulated robot and ball are. Names carry their unit; they
// are the keys of the episode summary's `randomized` object and, prefixed `rand_`, the columns
// of results.csv (system/result_row.h).
struct EpisodeTruth {
  double mass_scale = 1.0;                         // -, every robot body's mass and inertia
  double trunk_com_dx_m = 0.0;                     // m, trunk CoM shift along trunk x
  double inertia_scale = 1.0;                      // -, every robot body's rotational inertia
  double motor_strength_scale = 1.0;               // -, torque per commanded torque (and the limit)
  double joint_damping_scale = 1.0;                // -, sim.joint_damping
  double joint_friction_scale = 1.0;               // -, sim.joint_friction
  double foot_friction = 0.6;                      // -, foot-floor friction coefficient
  double latency_ms = 0.0;                         // ms, loop latency
  double latency_jitter_ms = 0.0;                  // ms, per-tick extra delay drawn in [0, this]
  double joint_noise_scale = 1.0;                  // -, sim.noise_joint_*
  double imu_noise_scale = 1.0;                    // -, sim.noise_base_*, sim.noise_gyro
  double ball_restitution = 0.789;                 // -, ball-trunk normal restitution
  double ball_mass_kg = 0.057;                     // kg
  double ball_radius_m = 0.0335;                   // m
  std::array<double, 3> release_dp_m = {0, 0, 0};  // m, true minus told release position
  std::array<double, 3> release_dv_mps = {0, 0, 0};  // m/s, true minus told release velocity

  // v(name, field, lo, hi, unit) for every value; [lo, hi] is what a recorded value may be
  // (the config's allowed range of the factor; the release offsets: 10 sigma of the largest).
  template <class V>
  void visit(V& v) {
#define BBQ_VISIT_FACTOR(name, lo, hi, unit) v(#name, name, lo, hi, unit);
    BBQ_RANDOM_RANGE_FACTORS(BBQ_VISIT_FACTOR)
#undef BBQ_VISIT_FACTOR
    v("latency_jitter_ms", latency_jitter_ms, 0.0, 20.0, "ms");
    const char* const axes[3] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      v((std::string("release_d") + axes[k] + "_m").c_str(), release_dp_m[k], -1.0, 1.0, "m");
      v((std::string("release_dv") + axes[k] + "_mps").c_str(), release_dv_mps[k], -10.0, 10.0,
        "m/s");
    }
  }

  // (name, value) of every value, in visit order.
  std::vector<std::pair<std::string, double>> Named() const;
};

// The truth of the episode with seed `seed` (sim.seed): uniform on each range, Gaussian
// release offsets, latency_jitter_ms copied from the params. Same (params, seed) -> same truth.
EpisodeTruth SampleEpisodeTruth(const RandomizeParams& params, std::uint64_t seed);

// A uniform number in [0, 1) that depends only on (seed, stream, index): the draws behind
// SampleEpisodeTruth (stream = factor name) and the simulation's per-tick latency jitter
// (stream "latency_jitter", index = tick since the reset).
double EpisodeUniform(std::uint64_t seed, std::string_view stream, std::uint64_t index = 0);

// The damping ratio z of a linear spring-damper contact whose normal restitution is e:
// e = exp(-pi z / sqrt(1 - z^2))  <=>  z = -ln e / sqrt(pi^2 + ln^2 e); e in (0, 1).
double DampingRatioForRestitution(double e);
// The inverse: e for damping ratio z in [0, 1).
double RestitutionForDampingRatio(double z);

}  // namespace bbq
