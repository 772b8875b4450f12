#pragma once
// Deterministic random numbers for the synthetic scenes: std::mt19937 for the bits, and every
// distribution written out here, so a seed gives the same scene with any standard library
// (libstdc++'s uniform_real_distribution / normal_distribution are implementation details).
#include <cmath>
#include <cstdint>
#include <numbers>
#include <random>

namespace grconv::synth {

// SplitMix64 finaliser: turns (seed, index) into well-separated 32-bit mt19937 seeds, so every scene
// index has its own stream and scenes can be generated in any order.
inline uint64_t mix_seed(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

class SceneRandom {
 public:
  explicit SceneRandom(uint64_t seed) : engine_(uint32_t(mix_seed(seed) & 0xFFFFFFFFu)) {}
  SceneRandom(uint64_t seed, uint64_t index) : SceneRandom(mix_seed(seed) ^ mix_seed(index + 0x5EEDull)) {}

  uint32_t bits() { return uint32_t(engine_()); }

  // [0, 1) with 53 random bits.
  double uniform() {
    const uint64_t hi = bits() >> 5, lo = bits() >> 6;  // 27 + 26 bits
    return double((hi << 26) | lo) * (1.0 / 9007199254740992.0);
  }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }

  // Integer in [lo, hi] (inclusive), rejection sampling so every value is equally likely.
  int integer(int lo, int hi) {
    const uint32_t range = uint32_t(hi - lo) + 1u;
    const uint32_t limit = uint32_t(0xFFFFFFFFu - (0xFFFFFFFFu % range + 1u) % range);
    uint32_t r = bits();
    while (r > limit) r = bits();
    return lo + int(r % range);
  }

  bool chance(double p) { return uniform() < p; }

  // Standard normal by Box-Muller (one value per call; the pair's second value is discarded for simplicity).
  double normal() {
    double u1 = uniform();
    while (u1 <= 0.0) u1 = uniform();
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  }
  double normal(double mean, double sigma) { return mean + sigma * normal(); }

 private:
  std::mt19937 engine_;
};

}  // namespace grconv::synth
