#include "server/store/session_snapshot_codec.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "rbplan/store/v1/session_snapshot.pb.h"
#include "server/config_conversion.h"

namespace rbplan::server {
namespace {

namespace store = ::rbplan::store::v1;

template <typename Repeated>
std::vector<double> ToVector(const Repeated& values) {
  return std::vector<double>(values.begin(), values.end());
}

template <typename Repeated>
void Assign(const std::vector<double>& values, Repeated* out) {
  out->Reserve(static_cast<int>(values.size()));
  for (double value : values) out->Add(value);
}

store::FilterBelief BeliefToProto(const FilterSnapshot& snapshot) {
  store::FilterBelief belief;
  belief.set_step(snapshot.step);
  for (uint64_t word : snapshot.rng.words) belief.add_rng_words(word);
  belief.set_rng_has_spare_normal(snapshot.rng.has_spare_normal);
  belief.set_rng_spare_normal(snapshot.rng.spare_normal);
  Assign(snapshot.sampled, belief.mutable_sampled());
  Assign(snapshot.means, belief.mutable_means());
  Assign(snapshot.covariances, belief.mutable_covariances());
  Assign(snapshot.weights, belief.mutable_weights());
  Assign(snapshot.log_weights, belief.mutable_log_weights());
  return belief;
}

absl::StatusOr<FilterSnapshot> BeliefFromProto(const store::FilterBelief& belief) {
  FilterSnapshot snapshot;
  snapshot.step = belief.step();
  if (belief.rng_words_size() != static_cast<int>(snapshot.rng.words.size())) {
    return absl::DataLossError(absl::StrCat("snapshot.belief.rng_words: expected ",
                                            snapshot.rng.words.size(), " words, got ",
                                            belief.rng_words_size()));
  }
  for (int i = 0; i < belief.rng_words_size(); ++i) snapshot.rng.words[i] = belief.rng_words(i);
  snapshot.rng.has_spare_normal = belief.rng_has_spare_normal();
  snapshot.rng.spare_normal = belief.rng_spare_normal();
  snapshot.sampled = ToVector(belief.sampled());
  snapshot.means = ToVector(belief.means());
  snapshot.covariances = ToVector(belief.covariances());
  snapshot.weights = ToVector(belief.weights());
  snapshot.log_weights = ToVector(belief.log_weights());
  return snapshot;
}

absl::Status Corrupt(absl::string_view why) {
  return absl::DataLossError(absl::StrCat("stored session is not usable: ", why));
}

}  // namespace

AgentRestorer DefaultAgentRestorer(std::shared_ptr<QuadratureRuleCache> rules) {
  return [rules = std::move(rules)](const AgentConfig& config, const FilterSnapshot& snapshot) {
    return PlanningAgent::Restore(config, rules, snapshot);
  };
}

uint64_t Fnv1a64(absl::string_view bytes) {
  uint64_t hash = 14695981039346656037ull;  // FNV-1a 64-bit offset basis
  for (unsigned char byte : bytes) {
    hash ^= byte;
    hash *= 1099511628211ull;  // FNV-1a 64-bit prime
  }
  return hash;
}

SessionSnapshotCodec::SessionSnapshotCodec(SessionLimits limits, AgentRestorer restorer)
    : limits_(std::move(limits)), restorer_(std::move(restorer)) {}

std::string SessionSnapshotCodec::Encode(const SessionRecord& record) const {
  store::SessionSnapshot snapshot;
  *snapshot.mutable_resource() = record.resource;
  // The settings in force, whatever the resource's copy says: they are what
  // the agent is rebuilt from.
  *snapshot.mutable_resource()->mutable_config() = SessionSettingsToProto(record.settings);
  *snapshot.mutable_belief() = BeliefToProto(record.agent->Snapshot());
  if (record.last_update.has_value()) {
    store::AppliedUpdate* update = snapshot.mutable_last_update();
    update->set_expected_step(record.last_update->expected_step);
    update->set_action(record.last_update->action);
    Assign(record.last_update->observation, update->mutable_observation());
    *update->mutable_response() = record.last_update->response;
  }
  store::StoredSession stored;
  stored.set_format_version(kFormatVersion);
  // Deterministic, so that equal sessions are equal bytes.
  {
    std::string bytes;
    google::protobuf::io::StringOutputStream stream(&bytes);
    google::protobuf::io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    snapshot.SerializeToCodedStream(&coded);
    coded.Trim();
    stored.set_checksum(Fnv1a64(bytes));
    stored.set_snapshot(std::move(bytes));
  }
  return stored.SerializeAsString();
}

absl::StatusOr<std::shared_ptr<const SessionRecord>> SessionSnapshotCodec::Decode(
    absl::string_view bytes) const {
  store::StoredSession stored;
  if (!stored.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return Corrupt(absl::StrCat("its ", bytes.size(), " bytes are no rbplan.store.v1.StoredSession"));
  }
  if (stored.format_version() != kFormatVersion) {
    return Corrupt(absl::StrCat("format_version ", stored.format_version(),
                                " is not one this server reads (it reads ", kFormatVersion, ")"));
  }
  if (Fnv1a64(stored.snapshot()) != stored.checksum()) {
    return Corrupt(absl::StrCat("the checksum of its ", stored.snapshot().size(),
                                "-byte snapshot does not match (truncated or damaged)"));
  }
  store::SessionSnapshot snapshot;
  if (!snapshot.ParseFromString(stored.snapshot())) {
    return Corrupt("its snapshot is no rbplan.store.v1.SessionSnapshot");
  }
  if (!snapshot.resource().config().has_seed()) {
    return Corrupt("its config has no seed (a stored config is the resolved one)");
  }
  absl::StatusOr<SessionSettings> settings =
      SessionSettingsFromProto(snapshot.resource().config(), limits_, /*seed_if_unset=*/0,
                               "stored session config");
  if (!settings.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("stored session \"", snapshot.resource().name(),
                     "\" does not fit this server's limits: ", settings.status().message()));
  }
  absl::StatusOr<FilterSnapshot> belief = BeliefFromProto(snapshot.belief());
  if (!belief.ok()) return Corrupt(belief.status().message());
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = restorer_(settings->agent, *belief);
  if (!agent.ok()) return Corrupt(agent.status().message());
  if ((*agent)->step() != snapshot.resource().step()) {
    return Corrupt(absl::StrCat("its belief is at step ", (*agent)->step(),
                                " and its resource at step ", snapshot.resource().step()));
  }

  auto record = std::make_shared<SessionRecord>();
  record->resource = std::move(*snapshot.mutable_resource());
  record->settings = *std::move(settings);
  record->agent = *std::move(agent);
  if (snapshot.has_last_update()) {
    const store::AppliedUpdate& update = snapshot.last_update();
    record->last_update = AppliedUpdate{update.expected_step(), update.action(),
                                        ToVector(update.observation()), update.response()};
  }
  return record;
}

}  // namespace rbplan::server
