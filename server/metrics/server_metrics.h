#ifndef RBPLAN_SERVER_METRICS_SERVER_METRICS_H_
#define RBPLAN_SERVER_METRICS_SERVER_METRICS_H_

#include <prometheus/counter.h>
#include <prometheus/family.h>
#include <prometheus/gauge.h>
#include <prometheus/histogram.h>
#include <prometheus/registry.h>

#include <cstdint>
#include <memory>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"

namespace rbplan::server {

// The service's Prometheus metrics (names in docs/OPERATIONS.md). An object
// owned by the server, not a global; the exposer serves its registry. All
// methods are thread-safe.
class ServerMetrics {
 public:
  ServerMetrics();

  const std::shared_ptr<prometheus::Registry>& registry() const { return registry_; }

  void ObservePlan(absl::Duration latency, int64_t iterations);
  void ObserveFilterUpdate(absl::Duration latency);
  // An update whose weights collapsed (UpdateBeliefResponse.ess_collapsed).
  void CountEssCollapse();
  void ObserveQueueWait(absl::Duration wait);
  // A call refused for overload (RESOURCE_EXHAUSTED), `took` after the
  // server received it.
  void ObserveRefusal(absl::Duration took);
  void SetSessions(int64_t count);
  // The sessions' estimated memory, and the budget it is admitted against.
  void SetReservedSessionMemory(int64_t bytes);
  void SetSessionMemoryBudget(int64_t bytes);
  // --max-sessions, so that an alert can compare rbplan_sessions with it.
  void SetSessionsLimit(int64_t sessions);
  void CountEviction();
  // A session read whole from a durable store because this process did not
  // hold its current version (another replica or an earlier process wrote
  // it): with session affinity, rare.
  void CountStoreLoad();
  // The durable store's decoded-session cache: its stored bytes, and a
  // session dropped to keep it within --store-cache-mib.
  void SetStoreCacheBytes(int64_t bytes);
  void CountStoreCacheEviction();
  // 1 while the session store answers the reachability probe, 0 while it
  // does not (health is NOT_SERVING then).
  void SetStoreReachable(bool reachable);
  // A call refused because its principal is over a quota: "sessions",
  // "streams", "plans" or "updates".
  void CountQuotaRefusal(const char* limit);
  // A connection accepted and closed at once because the server had no
  // descriptor left for it (docs/OPERATIONS.md, "Connections").
  void CountRefusedConnection();
  // One finished call of `method` ("Plan", "Run", ...) with its status code.
  void CountRpc(absl::string_view method, absl::StatusCode code);

 private:
  std::shared_ptr<prometheus::Registry> registry_;
  prometheus::Histogram* plan_latency_;
  prometheus::Histogram* plan_iterations_histogram_;
  prometheus::Counter* plan_iterations_total_;
  prometheus::Histogram* filter_update_latency_;
  prometheus::Counter* ess_collapses_;
  prometheus::Histogram* queue_wait_;
  prometheus::Histogram* refusal_latency_;
  prometheus::Gauge* sessions_;
  prometheus::Gauge* session_memory_reserved_;
  prometheus::Gauge* session_memory_budget_;
  prometheus::Gauge* sessions_limit_;
  prometheus::Counter* evictions_;
  prometheus::Counter* store_loads_;
  prometheus::Counter* refused_connections_;
  prometheus::Gauge* store_cache_bytes_;
  prometheus::Counter* store_cache_evictions_;
  prometheus::Gauge* store_reachable_;
  prometheus::Family<prometheus::Counter>* quota_refusals_;
  prometheus::Family<prometheus::Counter>* rpcs_;
  prometheus::Family<prometheus::Counter>* errors_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_METRICS_SERVER_METRICS_H_
