#ifndef RBPLAN_CORE_MATH_RNG_H_
#define RBPLAN_CORE_MATH_RNG_H_

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

#include "core/math/ziggurat_tables.h"

namespace rbplan {

// A generator's whole state, for snapshots: restored, the generator goes on
// with the very numbers it would have drawn.
struct RngState {
  std::array<uint64_t, 4> words{};
  bool has_spare_normal = false;
  double spare_normal = 0.0;
};

// A small, fast, portable pseudo-random generator (xoshiro256++ seeded by
// splitmix64) with its own normal sampler. The standard library's
// distributions are implementation-defined, so a plan or a belief made with
// them could differ between toolchains; everything here is specified bit for
// bit, which is what "same seed, same belief" needs (docs/ARCHITECTURE.md,
// Invariants).
class Rng {
 public:
  explicit Rng(uint64_t seed = 0x9E3779B97F4A7C15ULL) { Seed(seed); }

  void Seed(uint64_t seed) {
    uint64_t x = seed;
    for (uint64_t& word : state_) word = SplitMix64(x);
    has_spare_normal_ = false;
  }

  RngState state() const {
    return RngState{{state_[0], state_[1], state_[2], state_[3]}, has_spare_normal_,
                    spare_normal_};
  }
  // False when the words are all zero, which xoshiro never leaves (a fixed
  // point: it would draw zeros forever); the generator is then unchanged.
  bool Restore(const RngState& state) {
    if ((state.words[0] | state.words[1] | state.words[2] | state.words[3]) == 0) return false;
    for (int i = 0; i < 4; ++i) state_[i] = state.words[i];
    has_spare_normal_ = state.has_spare_normal;
    spare_normal_ = state.spare_normal;
    return true;
  }

  // A new generator whose stream is independent of this one's for practical
  // purposes: used to give each planning thread or particle block its own.
  Rng Fork(uint64_t stream) const {
    uint64_t x = state_[0] ^ (stream * 0xD1B54A32D192ED03ULL) ^ state_[3];
    return Rng(SplitMix64(x));
  }

  uint64_t NextU64() {
    const uint64_t result = Rotl(state_[0] + state_[3], 23) + state_[0];
    const uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = Rotl(state_[3], 45);
    return result;
  }

  // Uniform on [0, 1) with 53 random bits.
  double Uniform() { return static_cast<double>(NextU64() >> 11) * 0x1.0p-53; }

  // Uniform on (0, 1): safe to take the logarithm of.
  double UniformOpen() {
    return (static_cast<double>(NextU64() >> 11) + 0.5) * 0x1.0p-53;
  }

  // Uniform integer in [0, n), n > 0, without modulo bias (Lemire's method).
  uint64_t UniformInt(uint64_t n) {
    __uint128_t m = static_cast<__uint128_t>(NextU64()) * n;
    uint64_t low = static_cast<uint64_t>(m);
    if (low < n) {
      const uint64_t threshold = (0 - n) % n;
      while (low < threshold) {
        m = static_cast<__uint128_t>(NextU64()) * n;
        low = static_cast<uint64_t>(m);
      }
    }
    return static_cast<uint64_t>(m >> 64);
  }

  // Standard normal by the ziggurat method (Marsaglia & Tsang 2000, 256
  // layers; the layer index and the uniform from disjoint bits of one draw,
  // as Doornik 2005 requires). About 99 % of draws take one 64-bit draw, a
  // multiplication and a comparison; the rest test a wedge with exp() or
  // draw from the tail beyond R with log(). The tables are literals
  // (ziggurat_tables.h), so the common path is bit-identical on any IEEE-754
  // machine; only a wedge or tail draw reads libm, and two correctly
  // rounding libms agree there too. It replaced the polar method (a log, a
  // square root and a division per pair, and a 21 % rejection), the largest
  // cost of the SIR filter's step after the likelihood.
  double Normal() {
    // A spare from the polar method this generator used before: only a
    // snapshot written by an earlier version holds one.
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    for (;;) {
      const uint64_t bits = NextU64();
      const int layer = static_cast<int>(bits & 0xFF);
      // The top 53 bits as a signed uniform on [-1, 1).
      const double u = static_cast<double>(static_cast<int64_t>(bits) >> 11) * 0x1.0p-52;
      const double x = u * ziggurat::kEdge[layer];
      if (std::abs(u) < ziggurat::kInnerRatio[layer]) return x;
      if (layer == 0) return NormalTail(u < 0.0);
      // In the wedge between f(x[layer]) and f(x[layer + 1]): accept under
      // the density, f(x) = exp(-x²/2), relative to f(x) itself.
      const double edge = ziggurat::kEdge[layer];
      const double next_edge = ziggurat::kEdge[layer + 1];
      const double below = std::exp(-0.5 * (edge * edge - x * x));
      const double above = std::exp(-0.5 * (next_edge * next_edge - x * x));
      if (below + Uniform() * (above - below) < 1.0) return x;
    }
  }

  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }

 private:
  // Beyond R (Marsaglia 1964): x = R + E1/R, accepted with probability
  // exp(-E1²/(2R²)) by comparing with a second exponential.
  double NormalTail(bool negative) {
    constexpr double kR = ziggurat::kTailStart;
    double excess = 0.0;
    double exponential = 0.0;
    do {
      excess = -std::log(UniformOpen()) / kR;
      exponential = -std::log(UniformOpen());
    } while (2.0 * exponential < excess * excess);
    return negative ? -(kR + excess) : kR + excess;
  }

  static uint64_t Rotl(uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
  static uint64_t SplitMix64(uint64_t& x) {
    uint64_t z = (x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
  }

  uint64_t state_[4];
  double spare_normal_ = 0.0;
  bool has_spare_normal_ = false;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_MATH_RNG_H_
