// Seeded random streams for the simulated drivers. Every driver (and every injected fault) draws
// from its own std::mt19937_64, seeded from the trial seed and the stream's name, so adding a
// driver or a fault never perturbs the numbers another one sees. The draws below are written out
// (rather than std::normal_distribution, whose algorithm is implementation-defined) so that a
// seed gives the same trial on every standard library.
#pragma once

#include <cstdint>
#include <random>
#include <string_view>

namespace sortie::hw::sim {

// A 64-bit seed for the stream `stream_name` of trial `trial_seed`: FNV-1a of the name mixed
// with the trial seed through SplitMix64. Pure and platform-independent.
std::uint64_t DeriveStreamSeed(std::uint64_t trial_seed, std::string_view stream_name);

class RandomStream {
 public:
  RandomStream(std::uint64_t trial_seed, std::string_view stream_name)
      : engine_(DeriveStreamSeed(trial_seed, stream_name)) {}

  // Uniform in [0, 1), 53 random bits.
  double Uniform();
  // Uniform in [low, high).
  double Uniform(double low, double high) { return low + (high - low) * Uniform(); }
  // Standard normal (Box-Muller; the second value of each pair is kept for the next call).
  double Normal();
  double Normal(double mean, double standard_deviation) {
    return mean + standard_deviation * Normal();
  }
  // True with probability `probability` (clamped to [0, 1]).
  bool Bernoulli(double probability) { return Uniform() < probability; }

 private:
  std::mt19937_64 engine_;
  bool has_spare_normal_ = false;
  double spare_normal_ = 0.0;
};

}  // namespace sortie::hw::sim
