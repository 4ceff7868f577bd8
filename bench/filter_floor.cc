// What this machine can do per second of the arithmetic a belief update is
// made of (docs/PERFORMANCE.md, "The floor"): each benchmark runs one
// primitive over 1,024 elements in L1, at its best: vectorized where the
// compiler can (this file is built like the model's likelihood, with
// -fno-math-errno and -fno-trapping-math, and an AVX2 clone of each loop),
// libm where there is nothing better. items/s is elements per second; the
// floor of a filter step is the sum over its per-particle operations of
// count × (1 / rate).
//
//   build/bench/filter_floor --benchmark_repetitions=5 --benchmark_report_aggregates_only=true
#include <cmath>
#include <algorithm>
#include <cstring>
#include <vector>

#include <benchmark/benchmark.h>

#include "core/math/angles.h"
#include "core/math/fast_atan2.h"
#include "core/math/rng.h"

namespace rbplan {
namespace {

constexpr int kElements = 1024;

struct Arrays {
  std::vector<double> a, b, c, out;
  Arrays() : a(kElements), b(kElements), c(kElements), out(kElements) {
    Rng rng(1);
    for (int i = 0; i < kElements; ++i) {
      a[i] = rng.Normal(0.0, 10.0);
      b[i] = rng.Normal(0.0, 10.0);
      c[i] = rng.Uniform() + 0.5;
    }
  }
};

template <typename Kernel>
void RunArrayBenchmark(benchmark::State& state, Kernel kernel) {
  Arrays arrays;
  for (auto _ : state) {
    kernel(arrays.a.data(), arrays.b.data(), arrays.c.data(), arrays.out.data());
    benchmark::DoNotOptimize(arrays.out.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kElements);
}

#define RBPLAN_FLOOR_KERNEL __attribute__((target_clones("avx2", "default"))) void

// a·b + c: the flop rate of the bookkeeping (no fused multiply-add: the
// project builds with -ffp-contract=off).
RBPLAN_FLOOR_KERNEL MultiplyAdd(const double* a, const double* b, const double* c, double* out) {
  for (int i = 0; i < kElements; ++i) out[i] = a[i] * b[i] + c[i];
}
RBPLAN_FLOOR_KERNEL SquareRoot(const double* a, const double* b, const double*, double* out) {
  for (int i = 0; i < kElements; ++i) out[i] = std::sqrt(a[i] * a[i] + b[i] * b[i]);
}
RBPLAN_FLOOR_KERNEL Divide(const double* a, const double*, const double* c, double* out) {
  for (int i = 0; i < kElements; ++i) out[i] = a[i] / c[i];
}
RBPLAN_FLOOR_KERNEL Atan2(const double* a, const double* b, const double*, double* out) {
  for (int i = 0; i < kElements; ++i) out[i] = BranchFreeAtan2(a[i], b[i]);
}
RBPLAN_FLOOR_KERNEL Wrap(const double* a, const double*, const double*, double* out) {
  for (int i = 0; i < kElements; ++i) out[i] = WrapAngleBranchFree(a[i]);
}
// libm's: glibc 2.36 has no vector exp, sin or cos without -ffast-math.
void Exp(const double* a, const double*, const double*, double* out) {
  for (int i = 0; i < kElements; ++i) out[i] = std::exp(-std::abs(a[i]));
}
void SinCos(const double* a, const double*, const double*, double* out) {
  for (int i = 0; i < kElements; ++i) out[i] = std::cos(a[i]) + std::sin(a[i]);
}

void BM_FloorMultiplyAdd(benchmark::State& state) { RunArrayBenchmark(state, MultiplyAdd); }
void BM_FloorSqrt(benchmark::State& state) { RunArrayBenchmark(state, SquareRoot); }
void BM_FloorDivide(benchmark::State& state) { RunArrayBenchmark(state, Divide); }
void BM_FloorAtan2(benchmark::State& state) { RunArrayBenchmark(state, Atan2); }
void BM_FloorWrapAngle(benchmark::State& state) { RunArrayBenchmark(state, Wrap); }
void BM_FloorExp(benchmark::State& state) { RunArrayBenchmark(state, Exp); }
void BM_FloorSinCos(benchmark::State& state) { RunArrayBenchmark(state, SinCos); }
BENCHMARK(BM_FloorMultiplyAdd);
BENCHMARK(BM_FloorSqrt);
BENCHMARK(BM_FloorDivide);
BENCHMARK(BM_FloorAtan2);
BENCHMARK(BM_FloorWrapAngle);
BENCHMARK(BM_FloorExp);
BENCHMARK(BM_FloorSinCos);

// One generator, as a filter has: its draws are sequential.
void BM_FloorNormalDraw(benchmark::State& state) {
  Rng rng(2);
  std::vector<double> out(kElements);
  for (auto _ : state) {
    for (double& x : out) x = rng.Normal();
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * kElements);
}
BENCHMARK(BM_FloorNormalDraw);

// Resampling's particle copy: a state of three doubles from an ancestor.
void BM_FloorParticleCopy(benchmark::State& state) {
  std::vector<double> from(3 * kElements, 1.0), to(3 * kElements);
  std::vector<int> ancestors(kElements);
  Rng rng(3);
  for (int i = 0; i < kElements; ++i) ancestors[i] = static_cast<int>(rng.UniformInt(kElements));
  std::sort(ancestors.begin(), ancestors.end());
  for (auto _ : state) {
    for (int i = 0; i < kElements; ++i) {
      std::memcpy(&to[3 * i], &from[3 * ancestors[i]], 3 * sizeof(double));
    }
    benchmark::DoNotOptimize(to.data());
  }
  state.SetItemsProcessed(state.iterations() * kElements);
}
BENCHMARK(BM_FloorParticleCopy);

}  // namespace
}  // namespace rbplan

BENCHMARK_MAIN();
