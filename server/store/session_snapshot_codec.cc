#include "server/store/session_snapshot_codec.h"

#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "google/protobuf/io/coded_stream.h"
#include "google/protobuf/io/zero_copy_stream_impl_lite.h"
#include "rbplan/store/v1/session_snapshot.pb.h"
#include "wire/config_conversion.h"
#include "server/store/crc32c.h"
#include "wire/wire_decoding.h"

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

// Protocol buffers' wire types of the StoredSession fields.
constexpr uint32_t kVarint = 0;
constexpr uint32_t kFixed32 = 5;
constexpr uint32_t kLengthDelimited = 2;

constexpr uint32_t WireFormatTag(int field_number, uint32_t wire_type) {
  return (static_cast<uint32_t>(field_number) << 3) | wire_type;
}

absl::Status Corrupt(absl::string_view why) {
  return absl::DataLossError(absl::StrCat("stored session is not usable: ", why));
}

}  // namespace

AgentRestorer DefaultAgentRestorer(AgentCaches caches) {
  return [caches = std::move(caches)](const AgentConfig& config, const FilterSnapshot& snapshot) {
    return PlanningAgent::Restore(config, caches, snapshot);
  };
}

AgentRestorer DefaultAgentRestorer(std::shared_ptr<QuadratureRuleCache> rules) {
  return DefaultAgentRestorer(AgentCaches{std::move(rules), std::make_shared<ModelTableCache>()});
}

SessionSnapshotCodec::SessionSnapshotCodec(ConfigLimits limits, AgentRestorer restorer)
    : limits_(std::move(limits)), restorer_(std::move(restorer)) {}

std::string SessionSnapshotCodec::Encode(const SessionRecord& record) const {
  store::SessionSnapshot snapshot;
  *snapshot.mutable_resource() = record.resource;
  // The settings in force, whatever the resource's copy says: they are what
  // the agent is rebuilt from.
  *snapshot.mutable_resource()->mutable_config() = SessionSettingsToProto(record.settings, limits_.models);
  *snapshot.mutable_belief() = BeliefToProto(record.agent->Snapshot());
  snapshot.set_owner(record.owner);
  if (record.last_update.has_value()) {
    store::AppliedUpdate* update = snapshot.mutable_last_update();
    update->set_expected_step(record.last_update->expected_step);
    update->set_action(record.last_update->action);
    Assign(record.last_update->observation, update->mutable_observation());
    *update->mutable_response() = record.last_update->response;
  }
  // The StoredSession written by hand, in field order, so that the snapshot
  // is serialized once, straight into its place (no second buffer, no copy:
  // this runs on every accepted step): format_version, the snapshot's
  // length and bytes, then the checksum over them. Deterministic, so that
  // equal sessions are equal bytes; StoredSession parses it back.
  namespace io = google::protobuf::io;
  const size_t snapshot_size = snapshot.ByteSizeLong();
  const size_t header_size = 1 + io::CodedOutputStream::VarintSize32(kFormatVersion) + 1 +
                             io::CodedOutputStream::VarintSize64(snapshot_size);
  constexpr size_t kChecksumSize = 1 + sizeof(uint32_t);
  std::string bytes(header_size + snapshot_size + kChecksumSize, '\0');
  auto* out = reinterpret_cast<uint8_t*>(bytes.data());
  out = io::CodedOutputStream::WriteTagToArray(
      WireFormatTag(store::StoredSession::kFormatVersionFieldNumber, kVarint), out);
  out = io::CodedOutputStream::WriteVarint32ToArray(kFormatVersion, out);
  out = io::CodedOutputStream::WriteTagToArray(
      WireFormatTag(store::StoredSession::kSnapshotFieldNumber, kLengthDelimited), out);
  out = io::CodedOutputStream::WriteVarint64ToArray(snapshot_size, out);
  {
    io::ArrayOutputStream stream(out, static_cast<int>(snapshot_size));
    io::CodedOutputStream coded(&stream);
    coded.SetSerializationDeterministic(true);
    snapshot.SerializeWithCachedSizes(&coded);
  }
  const uint32_t checksum =
      Crc32c(absl::string_view(reinterpret_cast<const char*>(out), snapshot_size));
  out += snapshot_size;
  out = io::CodedOutputStream::WriteTagToArray(
      WireFormatTag(store::StoredSession::kCrc32CFieldNumber, kFixed32), out);
  io::CodedOutputStream::WriteLittleEndian32ToArray(checksum, out);
  return bytes;
}

namespace {

// A stored session's envelope checked and its snapshot parsed, with the
// settings of its config (Decode and DecodeListing share all of it but the
// belief).
struct ParsedSession {
  store::SessionSnapshot snapshot;
  SessionSettings settings;
};

absl::StatusOr<ParsedSession> ParseStoredSession(absl::string_view bytes,
                                                 const ConfigLimits& limits) {
  store::StoredSession stored;
  if (!stored.ParseFromArray(bytes.data(), static_cast<int>(bytes.size()))) {
    return Corrupt(absl::StrCat("its ", bytes.size(), " bytes are no rbplan.store.v1.StoredSession"));
  }
  if (stored.format_version() != SessionSnapshotCodec::kFormatVersion) {
    return Corrupt(absl::StrCat("format_version ", stored.format_version(),
                                " is not one this server reads (it reads ",
                                SessionSnapshotCodec::kFormatVersion, ")"));
  }
  if (Crc32c(stored.snapshot()) != stored.crc32c()) {
    return Corrupt(absl::StrCat("the checksum of its ", stored.snapshot().size(),
                                "-byte snapshot does not match (truncated or damaged)"));
  }
  // Through the same parse as requests (wire_decoding.h): a string that is
  // not UTF-8 is refused naming its field, before protobuf would log an
  // error line for it (a damaged store must not flood the log).
  ParsedSession parsed;
  if (absl::Status status = ParseRequest(stored.snapshot(), &parsed.snapshot, "snapshot.");
      !status.ok()) {
    return Corrupt(status.message());
  }
  const store::SessionSnapshot& snapshot = parsed.snapshot;
  if (!snapshot.resource().config().has_seed()) {
    return Corrupt("its config has no seed (a stored config is the resolved one)");
  }
  absl::StatusOr<SessionSettings> settings =
      SessionSettingsFromProto(snapshot.resource().config(), limits, /*seed_if_unset=*/0,
                               "stored session config");
  if (!settings.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("stored session \"", snapshot.resource().name(),
                     "\" does not fit this server's limits: ", settings.status().message()));
  }
  parsed.settings = *std::move(settings);
  return parsed;
}

}  // namespace

absl::StatusOr<ListedSession> SessionSnapshotCodec::DecodeListing(absl::string_view bytes) const {
  absl::StatusOr<ParsedSession> parsed = ParseStoredSession(bytes, limits_);
  if (!parsed.ok()) return parsed.status();
  return ListedSession{std::move(*parsed->snapshot.mutable_resource()), std::move(parsed->settings),
                       parsed->snapshot.owner()};
}

absl::StatusOr<std::shared_ptr<const SessionRecord>> SessionSnapshotCodec::Decode(
    absl::string_view bytes) const {
  absl::StatusOr<ParsedSession> parsed = ParseStoredSession(bytes, limits_);
  if (!parsed.ok()) return parsed.status();
  store::SessionSnapshot& snapshot = parsed->snapshot;
  SessionSettings& settings = parsed->settings;
  absl::StatusOr<FilterSnapshot> belief = BeliefFromProto(snapshot.belief());
  if (!belief.ok()) return Corrupt(belief.status().message());
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent = restorer_(settings.agent, *belief);
  if (!agent.ok()) return Corrupt(agent.status().message());
  if ((*agent)->step() != snapshot.resource().step()) {
    return Corrupt(absl::StrCat("its belief is at step ", (*agent)->step(),
                                " and its resource at step ", snapshot.resource().step()));
  }

  auto record = std::make_shared<SessionRecord>();
  record->resource = std::move(*snapshot.mutable_resource());
  record->settings = std::move(settings);
  record->agent = *std::move(agent);
  record->owner = snapshot.owner();
  if (snapshot.has_last_update()) {
    const store::AppliedUpdate& update = snapshot.last_update();
    record->last_update = AppliedUpdate{update.expected_step(), update.action(),
                                        ToVector(update.observation()), update.response()};
  }
  return record;
}

}  // namespace rbplan::server
