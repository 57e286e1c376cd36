#include "hw/sim/random_stream.h"

#include <cmath>
#include <numbers>

namespace sortie::hw::sim {
namespace {

std::uint64_t SplitMix64(std::uint64_t x) {
  x += 0x9E3779B97F4A7C15ULL;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
  return x ^ (x >> 31);
}

}  // namespace

std::uint64_t DeriveStreamSeed(std::uint64_t trial_seed, std::string_view stream_name) {
  std::uint64_t name_hash = 0xCBF29CE484222325ULL;  // FNV-1a offset basis
  for (const char c : stream_name) {
    name_hash ^= static_cast<unsigned char>(c);
    name_hash *= 0x100000001B3ULL;
  }
  return SplitMix64(SplitMix64(trial_seed) ^ name_hash);
}

double RandomStream::Uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }

double RandomStream::Normal() {
  if (has_spare_normal_) {
    has_spare_normal_ = false;
    return spare_normal_;
  }
  // 1 - U lies in (0, 1], so the logarithm is finite.
  const double radius = std::sqrt(-2.0 * std::log(1.0 - Uniform()));
  const double angle = 2.0 * std::numbers::pi * Uniform();
  spare_normal_ = radius * std::sin(angle);
  has_spare_normal_ = true;
  return radius * std::cos(angle);
}

}  // namespace sortie::hw::sim
