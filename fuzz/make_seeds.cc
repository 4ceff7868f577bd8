// Writes the seed inputs of the snapshot fuzzer that only the server's own
// code can make: stored sessions (the envelope) and their bare snapshots, of
// both filters, fresh and after some updates. Run once; the files are
// committed in fuzz/corpus/snapshot_fuzzer.
//
//   build/fuzz/rbplan_fuzz_make_seeds fuzz/corpus/snapshot_fuzzer

#include <cstdio>
#include <fstream>
#include <string>

#include "core/math/rng.h"
#include "core/models/localization/localization_scenario.h"
#include "fuzz/fuzz_agents.h"
#include "rbplan/store/v1/session_snapshot.pb.h"
#include "wire/config_conversion.h"
#include "wire/result_conversion.h"
#include "server/store/session_snapshot_codec.h"

int main(int argc, char** argv) {
  using namespace rbplan;  // NOLINT: a small tool
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s FOLDER\n", argv[0]);
    return 2;
  }
  const std::string folder = argv[1];
  server::ConfigLimits limits;
  const server::SessionSnapshotCodec codec(limits, server::DefaultAgentRestorer(fuzz::Rules()));
  int written = 0;
  for (v1::FilterKind kind : {v1::FILTER_KIND_RBPF, v1::FILTER_KIND_SIRPF}) {
    for (int steps : {0, 3}) {
      v1::SessionConfig config;
      config.mutable_filter()->set_kind(kind);
      config.mutable_filter()->set_particles(kind == v1::FILTER_KIND_RBPF ? 4 : 8);
      config.set_seed(5);
      server::SessionRecord record;
      record.settings = *server::SessionSettingsFromProto(config, limits, 0);
      std::unique_ptr<PlanningAgent> agent =
          *PlanningAgent::Create(record.settings.agent, fuzz::Rules());
      LocalizationModel model = *LocalizationModel::Create(*LocalizationOptionsOf(record.settings.agent));
      Rng world(3);
      LocalizationModel::State truth = model.SampleInitialState(world);
      for (int t = 0; t < steps; ++t) {
        truth = model.SampleTransition(truth, t % 3, world);
        const ObservationVector z = model.SampleObservation(truth, world);
        std::vector<double> observation(z.data(), z.data() + z.size());
        FilterStepReport report = *agent->UpdateBelief(t % 3, observation);
        record.last_update = server::AppliedUpdate{
            t, t % 3, observation, server::UpdateBeliefResponseFromReport(report, agent->Summary())};
      }
      record.resource.set_name("sessions/seed");
      *record.resource.mutable_config() = server::SessionSettingsToProto(record.settings);
      server::FillSessionFromAgent(*agent, &record.resource);
      record.owner = "seed-owner";
      record.agent = std::move(agent);
      const std::string stored = codec.Encode(record);
      store::v1::StoredSession envelope;
      envelope.ParseFromString(stored);
      const std::string name = std::string(kind == v1::FILTER_KIND_RBPF ? "rbpf" : "sirpf") +
                               "_step" + std::to_string(steps);
      std::ofstream(folder + "/" + name + ".stored", std::ios::binary) << stored;
      std::ofstream(folder + "/" + name + ".snapshot", std::ios::binary) << envelope.snapshot();
      written += 2;
    }
  }
  std::printf("wrote %d seeds to %s\n", written, folder.c_str());
  return 0;
}
