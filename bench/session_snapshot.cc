// The stored session (issue 13): its size and the time to encode it (every
// accepted step) and to decode it (a replica loading a session another one
// wrote), for the filters' default sizes after some steps.
//
//   build/bench/session_snapshot [--benchmark_repetitions=5]

#include <benchmark/benchmark.h>

#include <memory>
#include <string>
#include <vector>

#include "core/math/rng.h"
#include "core/util/heap_retention.h"
#include "core/models/localization/localization_scenario.h"
#include "wire/config_conversion.h"
#include "wire/result_conversion.h"
#include "server/store/session_snapshot_codec.h"

namespace rbplan::server {
namespace {

// A session of `filter` with `particles` after 10 updates from a true world,
// with its last update kept, as the manager stores it.
std::shared_ptr<SessionRecord> SteppedRecord(v1::FilterKind filter, int particles) {
  v1::SessionConfig config;
  config.mutable_filter()->set_kind(filter);
  config.mutable_filter()->set_particles(particles);
  config.set_seed(3);
  auto record = std::make_shared<SessionRecord>();
  record->settings = *SessionSettingsFromProto(config, ConfigLimits(), 0);
  std::unique_ptr<PlanningAgent> agent =
      *PlanningAgent::Create(record->settings.agent, std::make_shared<QuadratureRuleCache>());
  LocalizationModel model = *LocalizationModel::Create(*LocalizationOptionsOf(record->settings.agent));
  Rng world(11);
  LocalizationModel::State truth = model.SampleInitialState(world);
  for (int t = 0; t < 10; ++t) {
    truth = model.SampleTransition(truth, t % 3, world);
    const ObservationVector z = model.SampleObservation(truth, world);
    std::vector<double> observation(z.data(), z.data() + z.size());
    FilterStepReport report = *agent->UpdateBelief(t % 3, observation);
    record->last_update = AppliedUpdate{t, t % 3, observation,
                                        UpdateBeliefResponseFromReport(report, agent->Summary())};
  }
  record->resource.set_name("sessions/bench");
  *record->resource.mutable_config() = SessionSettingsToProto(record->settings);
  FillSessionFromAgent(*agent, &record->resource);
  record->agent = std::move(agent);
  return record;
}

// With a model table cache, as the server decodes: the map's cost-to-go
// field is solved at the first decode and shared by the later ones.
SessionSnapshotCodec Codec() {
  return SessionSnapshotCodec(ConfigLimits(),
                              DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>()));
}

// Without one: every decode solves the field again (what a replica paid per
// session before the field was shared).
SessionSnapshotCodec CodecSolvingEachField() {
  auto rules = std::make_shared<QuadratureRuleCache>();
  return SessionSnapshotCodec(
      ConfigLimits(), [rules](const AgentConfig& config, const FilterSnapshot& snapshot) {
        return PlanningAgent::Restore(config, AgentCaches{rules, nullptr}, snapshot);
      });
}

void BM_Encode(benchmark::State& state, v1::FilterKind filter, int particles) {
  const std::shared_ptr<SessionRecord> record = SteppedRecord(filter, particles);
  const SessionSnapshotCodec codec = Codec();
  size_t bytes = 0;
  for (auto _ : state) {
    std::string encoded = codec.Encode(*record);
    bytes = encoded.size();
    benchmark::DoNotOptimize(encoded);
  }
  state.counters["bytes"] = static_cast<double>(bytes);
}

// Decoding rebuilds the agent (model, planner, a filter of the config's
// size) and replaces its belief: what a replica pays to take a session over.
// With shared tables, one session of the map is held (as on a replica that
// serves others of it), so the field is there to share; without, every
// decode solves it.
void BM_Decode(benchmark::State& state, v1::FilterKind filter, int particles,
               bool shared_tables = true) {
  const SessionSnapshotCodec codec = shared_tables ? Codec() : CodecSolvingEachField();
  const std::string encoded = codec.Encode(*SteppedRecord(filter, particles));
  const auto resident = codec.Decode(encoded);
  if (!resident.ok()) state.SkipWithError(std::string(resident.status().message()).c_str());
  for (auto _ : state) {
    auto decoded = codec.Decode(encoded);
    if (!decoded.ok()) state.SkipWithError(std::string(decoded.status().message()).c_str());
    benchmark::DoNotOptimize(decoded);
  }
  state.counters["bytes"] = static_cast<double>(encoded.size());
}

// A listing's decode (config, owner, resource; no belief): what a replica
// pays per stored session at its start and per session of a ListSessions
// page.
void BM_DecodeListing(benchmark::State& state, v1::FilterKind filter, int particles) {
  const SessionSnapshotCodec codec = Codec();
  const std::string encoded = codec.Encode(*SteppedRecord(filter, particles));
  for (auto _ : state) {
    auto listed = codec.DecodeListing(encoded);
    if (!listed.ok()) state.SkipWithError(std::string(listed.status().message()).c_str());
    benchmark::DoNotOptimize(listed);
  }
}

BENCHMARK_CAPTURE(BM_Encode, rbpf_100, v1::FILTER_KIND_RBPF, 100)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Encode, sirpf_1000, v1::FILTER_KIND_SIRPF, 1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Encode, rbpf_1000, v1::FILTER_KIND_RBPF, 1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Decode, rbpf_100, v1::FILTER_KIND_RBPF, 100)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Decode, sirpf_1000, v1::FILTER_KIND_SIRPF, 1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Decode, rbpf_1000, v1::FILTER_KIND_RBPF, 1000)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Decode, rbpf_100_solving_each_field, v1::FILTER_KIND_RBPF, 100, false)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DecodeListing, rbpf_100, v1::FILTER_KIND_RBPF, 100)
    ->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_DecodeListing, rbpf_1000, v1::FILTER_KIND_RBPF, 1000)
    ->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace rbplan::server

// As rbplan-server does (server/main.cc): freed heap memory is kept, so that
// an encode's buffer does not come from fresh pages every time.
int main(int argc, char** argv) {
  rbplan::RetainFreedHeapMemory();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
