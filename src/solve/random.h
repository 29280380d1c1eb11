#pragma once
// A small portable random generator (SplitMix64): the same seed gives the
// same numbers with every compiler and standard library, unlike the
// std:: distributions.
#include <cstdint>

namespace coplanar {

class SplitMix64 {
 public:
  explicit SplitMix64(uint64_t seed) : state_(seed) {}
  uint64_t Next() {
    uint64_t z = (state_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, 1).
  double Uniform() { return (Next() >> 11) * 0x1.0p-53; }
  // Uniform integer in [0, n), 0 < n < 2^53.
  uint64_t Below(uint64_t n) {
    const uint64_t k = static_cast<uint64_t>(Uniform() * n);
    return k < n ? k : n - 1;
  }

 private:
  uint64_t state_;
};

// Mixes values into a seed (for per-window seeds from the user's seed).
inline uint64_t MixSeed(uint64_t seed, uint64_t value) {
  SplitMix64 m(seed ^ (value * 0xD6E8FEB86659FD93ull));
  return m.Next();
}

}  // namespace coplanar
