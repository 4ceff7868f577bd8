// rbplan_rng_dump SEED COUNT: the first COUNT uniforms' raw 64-bit words and
// normals of Rng(SEED), one "word normal" pair a line in hexadecimal, for
// tests/core/rng_reference_test.py to compare with its own implementation.
#include <cinttypes>
#include <cstdio>
#include <cstdlib>

#include "core/math/rng.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: rbplan_rng_dump SEED COUNT\n");
    return 2;
  }
  const uint64_t seed = std::strtoull(argv[1], nullptr, 10);
  const long count = std::strtol(argv[2], nullptr, 10);
  rbplan::Rng words(seed);
  rbplan::Rng normals(seed);
  for (long i = 0; i < count; ++i) {
    std::printf("%016" PRIx64 " %a\n", words.NextU64(), normals.Normal());
  }
  return 0;
}
