// Deterministic random numbers, identical on every platform (no std:: distributions, whose output
// is implementation-defined): same seed, same episode, bit for bit.
#pragma once

#include <cmath>
#include <cstdint>

namespace uav_fusion_nav {

/// splitmix64 step: a good 64-bit mixer for deriving independent seeds.
inline uint64_t splitmix64(uint64_t x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// xoshiro256** generator with explicit, portable sampling helpers.
class Rng {
 public:
  explicit Rng(uint64_t seed = 0) { reseed(seed); }
  /// Seeds from (seed, stream): e.g. (scenario seed, episode index), or (seed, sensor id).
  Rng(uint64_t seed, uint64_t stream) {
    reseed(splitmix64(seed) ^ splitmix64(~stream * 0x9E37ull));
  }

  void reseed(uint64_t seed) {
    has_spare_ = false;
    uint64_t x = seed;
    for (auto& s : s_) s = x = splitmix64(x);
  }

  uint64_t next() {
    const uint64_t result = rotl(s_[1] * 5, 7) * 9;
    const uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = rotl(s_[3], 45);
    return result;
  }

  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  /// Uniform in [lo, hi).
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  /// Uniform integer in [lo, hi] (inclusive).
  int64_t integer(int64_t lo, int64_t hi) {
    return lo + static_cast<int64_t>(uniform() * static_cast<double>(hi - lo + 1));
  }
  /// Standard normal (Marsaglia's polar method; the pair's second value is kept for the next call).
  double normal() {
    if (has_spare_) {
      has_spare_ = false;
      return spare_;
    }
    double u, v, s;
    do {
      u = 2.0 * uniform() - 1.0;
      v = 2.0 * uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double f = std::sqrt(-2.0 * std::log(s) / s);
    spare_ = v * f;
    has_spare_ = true;
    return u * f;
  }

 private:
  static uint64_t rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace uav_fusion_nav
