#ifndef RBPLAN_SERVER_STORE_SESSION_SNAPSHOT_CODEC_H_
#define RBPLAN_SERVER_STORE_SESSION_SNAPSHOT_CODEC_H_

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "core/agent/planning_agent.h"
#include "core/filters/filter_snapshot.h"
#include "core/quadrature/rule_cache.h"
#include "server/store/session_record.h"
#include "server/store/session_store.h"

namespace rbplan::server {

// Rebuilds an agent of `config` whose belief is `snapshot`'s.
using AgentRestorer = std::function<absl::StatusOr<std::unique_ptr<PlanningAgent>>(
    const AgentConfig& config, const FilterSnapshot& snapshot)>;

// PlanningAgent::Restore with `caches` shared by every session (the
// server's, which its agent factory shares too).
AgentRestorer DefaultAgentRestorer(AgentCaches caches);
// The same with `rules` and a model table cache of its own.
AgentRestorer DefaultAgentRestorer(std::shared_ptr<QuadratureRuleCache> rules);

// A session record to and from the bytes a durable store keeps
// (rbplan.store.v1.StoredSession): its resource, resolved config, belief with
// every generator state, and last applied update. A decoded record goes on
// bit for bit as the encoded one would (tests/server/session_snapshot_codec_test.cc).
class SessionSnapshotCodec {
 public:
  // The format this codec writes (StoredSession.format_version).
  static constexpr uint32_t kFormatVersion = 1;

  // `limits`: this server's, which a stored config must fit as a new one
  // would. `restorer` builds the agents.
  SessionSnapshotCodec(ConfigLimits limits, AgentRestorer restorer);

  std::string Encode(const SessionRecord& record) const;

  // The record `bytes` encode. DATA_LOSS when they are not a whole stored
  // session of a format this server knows (truncated, corrupted: the
  // checksum does not match, or a snapshot that does not fit its own
  // config); FAILED_PRECONDITION when the config does not fit this server's
  // limits (replicas with narrower flags than the writer's). The message
  // says which and why.
  absl::StatusOr<std::shared_ptr<const SessionRecord>> Decode(absl::string_view bytes) const;
  // The same checks and refusals, but for the belief, which is neither
  // checked nor rebuilt: what a listing needs, at a parse's cost.
  absl::StatusOr<ListedSession> DecodeListing(absl::string_view bytes) const;

 private:
  const ConfigLimits limits_;
  const AgentRestorer restorer_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_SNAPSHOT_CODEC_H_
