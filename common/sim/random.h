// A tiny seeded generator with a fixed algorithm (SplitMix64), so that rocks,
// grain layouts and soil disturbances are the same on every platform and
// standard library (std:: distributions are implementation-defined).
#pragma once

#include <cstdint>

namespace rockex::sim {

class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : state_(seed) {}

  std::uint64_t Next() {
    std::uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }

  // Uniform in [0, 1).
  double Uniform() { return static_cast<double>(Next() >> 11) * 0x1.0p-53; }

  // Uniform in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

 private:
  std::uint64_t state_;
};

// Mixes a seed with a stream tag so that independent uses of one scenario
// seed (grain jitter, mounds, void, random rock) draw unrelated numbers.
inline std::uint64_t MixSeed(std::uint64_t seed, std::uint64_t stream) {
  SplitMix64 g(seed ^ (stream * 0xD1B54A32D192ED03ull));
  return g.Next();
}

}  // namespace rockex::sim
