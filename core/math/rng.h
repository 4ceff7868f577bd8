#ifndef RBPLAN_CORE_MATH_RNG_H_
#define RBPLAN_CORE_MATH_RNG_H_

#include <array>
#include <cmath>
#include <cstdint>
#include <limits>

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
// bit, which is what "same seed, same belief" needs (DESIGN §3.5).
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

  // Standard normal by Marsaglia's polar method; the second variate of each
  // pair is kept for the next call.
  double Normal() {
    if (has_spare_normal_) {
      has_spare_normal_ = false;
      return spare_normal_;
    }
    double u, v, s;
    do {
      u = 2.0 * Uniform() - 1.0;
      v = 2.0 * Uniform() - 1.0;
      s = u * u + v * v;
    } while (s >= 1.0 || s == 0.0);
    const double factor = std::sqrt(-2.0 * std::log(s) / s);
    spare_normal_ = v * factor;
    has_spare_normal_ = true;
    return u * factor;
  }

  double Normal(double mean, double stddev) { return mean + stddev * Normal(); }

 private:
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
