#pragma once
/// @file
/// Seeded pseudo-random generator used by every stochastic routine of mrsim.
///
/// xoshiro256** (Blackman & Vigna 2018) seeded through SplitMix64. The bit
/// stream and the derived distributions are defined here, not by the standard
/// library, so a seed gives the same numbers with any compiler or library.

#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <initializer_list>

namespace mrsim::planners {

class Rng {
 public:
  /// Creates a generator from a 64-bit seed.
  explicit Rng(std::uint64_t seed) { Seed(seed); }

  /// Creates a child stream that depends only on (seed, path...), e.g.
  /// (experiment seed, episode, agent). Streams with different paths are
  /// statistically independent.
  static Rng Derive(std::uint64_t seed, std::initializer_list<std::uint64_t> path) {
    std::uint64_t h = Mix(seed ^ 0x6a09e667f3bcc909ULL);
    for (std::uint64_t p : path) h = Mix(h ^ Mix(p + 0x9e3779b97f4a7c15ULL));
    return Rng(h);
  }

  /// The generator's full internal state (for checkpoints).
  std::array<std::uint64_t, 4> state() const { return {s_[0], s_[1], s_[2], s_[3]}; }

  /// A generator continuing exactly from a state() taken earlier. The
  /// all-zero state is invalid for xoshiro256** and is replaced by Rng(0).
  static Rng FromState(const std::array<std::uint64_t, 4>& state) {
    Rng r(0);
    if ((state[0] | state[1] | state[2] | state[3]) != 0)
      for (int i = 0; i < 4; ++i) r.s_[i] = state[i];
    return r;
  }

  /// Next 64 raw bits.
  std::uint64_t NextU64() {
    const std::uint64_t result = Rotl(s_[1] * 5, 7) * 9;
    const std::uint64_t t = s_[1] << 17;
    s_[2] ^= s_[0];
    s_[3] ^= s_[1];
    s_[1] ^= s_[2];
    s_[0] ^= s_[3];
    s_[2] ^= t;
    s_[3] = Rotl(s_[3], 45);
    return result;
  }

  /// Uniform double in [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  /// Two uniform doubles in [0, 1) with 32 random bits each, from one draw
  /// (for hot loops that need many, such as the PSO update).
  void UniformPair(double* a, double* b) {
    const std::uint64_t r = NextU64();
    *a = static_cast<double>(r >> 32) * 0x1.0p-32;
    *b = static_cast<double>(r & 0xffffffffULL) * 0x1.0p-32;
  }

  /// n successive UniformPair draws into a[i], b[i] (the same values), with
  /// the state in registers and the conversions without branches: the PSO
  /// update's draws.
  void UniformPairs(double* a, double* b, long n) {
    std::uint64_t s0 = s_[0], s1 = s_[1], s2 = s_[2], s3 = s_[3];
    // 1 + m 2^-32 is exact for m < 2^32 (52 mantissa bits), so the bit
    // pattern 0x3ff0... | m << 20 minus 1 is m 2^-32 exactly.
    constexpr std::uint64_t kOne = 0x3ff0000000000000ULL;
    for (long i = 0; i < n; ++i) {
      const std::uint64_t r = Rotl(s1 * 5, 7) * 9;
      const std::uint64_t t = s1 << 17;
      s2 ^= s0;
      s3 ^= s1;
      s1 ^= s2;
      s0 ^= s3;
      s2 ^= t;
      s3 = Rotl(s3, 45);
      // The bit patterns stored as integers (no move to the vector unit in
      // this serial loop), the subtraction in a loop that vectorises.
      const std::uint64_t ba = kOne | ((r >> 32) << 20), bb = kOne | ((r & 0xffffffffULL) << 20);
      std::memcpy(a + i, &ba, sizeof ba);
      std::memcpy(b + i, &bb, sizeof bb);
    }
    for (long i = 0; i < n; ++i) {
      a[i] -= 1.0;
      b[i] -= 1.0;
    }
    s_[0] = s0;
    s_[1] = s1;
    s_[2] = s2;
    s_[3] = s3;
  }

  /// n pairs (a[i], b[i]) in [0, 1) with 32 random bits each, from four
  /// xoshiro256** streams run side by side in vector lanes: lane l is
  /// Rng(the l-th of four NextU64() draws of this generator), and pair i is
  /// lane i % 4's (i / 4)-th UniformPair. This generator advances by the four
  /// draws, whatever n. The lanes break the one stream's serial dependency
  /// (the PSO update's draws). The first k pairs do not depend on n >= k.
  void UniformPairsX4(double* a, double* b, long n) {
    using U4 = std::uint64_t __attribute__((vector_size(32)));
    using D4 = double __attribute__((vector_size(32)));
    U4 s0, s1, s2, s3;
    for (int l = 0; l < 4; ++l) {
      const Rng lane(NextU64());
      s0[l] = lane.s_[0];
      s1[l] = lane.s_[1];
      s2[l] = lane.s_[2];
      s3[l] = lane.s_[3];
    }
    constexpr std::uint64_t kOne = 0x3ff0000000000000ULL;
    const U4 one = {kOne, kOne, kOne, kOne}, low = {0xffffffffULL, 0xffffffffULL, 0xffffffffULL, 0xffffffffULL};
    const D4 unit = {1.0, 1.0, 1.0, 1.0};
    for (long i = 0; i < n; i += 4) {
      // NextU64 in each lane; x * 5 and x * 9 as shifts and adds (no 64-bit
      // vector multiply before AVX-512).
      const U4 m5 = s1 + (s1 << 2);
      const U4 rot = (m5 << 7) | (m5 >> 57);
      const U4 r = rot + (rot << 3);
      const U4 t = s1 << 17;
      s2 ^= s0;
      s3 ^= s1;
      s1 ^= s2;
      s0 ^= s3;
      s2 ^= t;
      s3 = (s3 << 45) | (s3 >> 19);
      const U4 ba = one | ((r >> 32) << 20), bb = one | ((r & low) << 20);  // as UniformPairs
      D4 da, db;
      std::memcpy(&da, &ba, sizeof da);
      std::memcpy(&db, &bb, sizeof db);
      da -= unit;
      db -= unit;
      if (n - i >= 4) {
        std::memcpy(a + i, &da, sizeof da);
        std::memcpy(b + i, &db, sizeof db);
      } else {
        for (long l = 0; l < n - i; ++l) {
          a[i + l] = da[l];
          b[i + l] = db[l];
        }
      }
    }
  }

  /// Uniform double in [lo, hi).
  double Uniform(double lo, double hi) { return lo + (hi - lo) * Uniform(); }

  /// Uniform integer in [0, n); n > 0. Lemire's nearly-divisionless method.
  std::uint64_t UniformInt(std::uint64_t n) {
    __uint128_t m = static_cast<__uint128_t>(NextU64()) * n;
    std::uint64_t low = static_cast<std::uint64_t>(m);
    if (low < n) {
      const std::uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        m = static_cast<__uint128_t>(NextU64()) * n;
        low = static_cast<std::uint64_t>(m);
      }
    }
    return static_cast<std::uint64_t>(m >> 64);
  }

  /// True with probability p.
  bool Bernoulli(double p) { return Uniform() < p; }

  /// Standard normal deviate (Marsaglia polar method, no cached spare so the
  /// stream position depends only on the number of calls).
  double Normal() {
    for (;;) {
      const double u = 2.0 * Uniform() - 1.0;
      const double v = 2.0 * Uniform() - 1.0;
      const double s = u * u + v * v;
      if (s > 0.0 && s < 1.0) return u * std::sqrt(-2.0 * std::log(s) / s);
    }
  }

 private:
  static std::uint64_t Rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static std::uint64_t Mix(std::uint64_t z) {
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  void Seed(std::uint64_t seed) {
    std::uint64_t x = seed;
    for (auto& s : s_) {
      x += 0x9e3779b97f4a7c15ULL;
      s = Mix(x);
    }
  }
  std::uint64_t s_[4];
};

}  // namespace mrsim::planners
