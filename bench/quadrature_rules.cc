// Cost of building quadrature rules (docs/ARCHITECTURE.md, Quadrature). Rules are built once per
// (d, kind, level) and cached, so construction is off the planning loop; these
// numbers say what a cache miss costs and what a cache hit costs.

#include <benchmark/benchmark.h>

#include "core/quadrature/quadrature_rule.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {
namespace {

void BM_GaussHermiteRule(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  for (auto _ : state) {
    QuadratureRule rule = GaussHermiteRule(n);
    benchmark::DoNotOptimize(rule.weights.data());
  }
}
BENCHMARK(BM_GaussHermiteRule)->Arg(1)->Arg(2)->Arg(3)->Arg(5)->Arg(10)->Arg(20)->Arg(40);

// d = 2, the tractable block of the localization problem (docs/ARCHITECTURE.md, The
// canonical scenario).
void BM_SmolyakRule(benchmark::State& state) {
  const int level = static_cast<int>(state.range(0));
  int points = 0;
  for (auto _ : state) {
    QuadratureRule rule = SmolyakRule(2, level);
    points = rule.size();
    benchmark::DoNotOptimize(rule.weights.data());
  }
  state.counters["points"] = points;
}
BENCHMARK(BM_SmolyakRule)->DenseRange(1, 6)->Arg(8)->Arg(12);

// A hit: what a planner pays per lookup once the rule exists.
void BM_RuleCacheGet(benchmark::State& state) {
  QuadratureRuleCache cache;
  const QuadratureSpec spec{QuadratureKind::kSmolyak, 3};
  if (!cache.Get(2, spec).ok()) {
    state.SkipWithError("building smolyak(3) failed");
    return;
  }
  for (auto _ : state) {
    auto rule = cache.Get(2, spec);
    benchmark::DoNotOptimize(rule);
  }
}
BENCHMARK(BM_RuleCacheGet);

}  // namespace
}  // namespace rbplan

BENCHMARK_MAIN();
