#include "server/metrics/server_metrics.h"

#include <string>

#include "absl/status/status.h"

namespace rbplan::server {
namespace {

// Seconds, from 10 µs (a small filter step) to 10 s (the default budget cap).
prometheus::Histogram::BucketBoundaries LatencyBuckets() {
  return {1e-5, 2e-5, 5e-5, 1e-4, 2e-4, 5e-4, 1e-3, 2e-3, 5e-3, 1e-2,
          2e-2, 5e-2, 0.1,  0.2,  0.5,  1.0,  2.0,  5.0,  10.0};
}

prometheus::Histogram::BucketBoundaries IterationBuckets() {
  return {1, 2, 5, 10, 20, 50, 100, 200, 500, 1e3, 2e3, 5e3, 1e4, 1e5, 1e6};
}

}  // namespace

ServerMetrics::ServerMetrics() : registry_(std::make_shared<prometheus::Registry>()) {
  plan_latency_ = &prometheus::BuildHistogram()
                       .Name("rbplan_plan_latency_seconds")
                       .Help("Time spent searching in a plan (excludes queueing)")
                       .Register(*registry_)
                       .Add({}, LatencyBuckets());
  plan_iterations_histogram_ = &prometheus::BuildHistogram()
                                    .Name("rbplan_plan_iterations")
                                    .Help("Search iterations per plan")
                                    .Register(*registry_)
                                    .Add({}, IterationBuckets());
  plan_iterations_total_ = &prometheus::BuildCounter()
                                .Name("rbplan_plan_iterations_total")
                                .Help("Search iterations over all plans")
                                .Register(*registry_)
                                .Add({});
  filter_update_latency_ = &prometheus::BuildHistogram()
                                .Name("rbplan_filter_update_latency_seconds")
                                .Help("Time spent in one belief update (filter step)")
                                .Register(*registry_)
                                .Add({}, LatencyBuckets());
  ess_collapses_ = &prometheus::BuildCounter()
                       .Name("rbplan_filter_ess_collapses_total")
                       .Help("Belief updates whose weights collapsed (fewer than 2 effective "
                             "particles, or a recovery)")
                       .Register(*registry_)
                       .Add({});
  queue_wait_ = &prometheus::BuildHistogram()
                     .Name("rbplan_queue_wait_seconds")
                     .Help("Time an admitted call waited for a worker and its session")
                     .Register(*registry_)
                     .Add({}, LatencyBuckets());
  refusal_latency_ = &prometheus::BuildHistogram()
                         .Name("rbplan_refusal_latency_seconds")
                         .Help("From receiving a unary call to refusing it with RESOURCE_EXHAUSTED")
                         .Register(*registry_)
                         .Add({}, LatencyBuckets());
  sessions_ = &prometheus::BuildGauge()
                   .Name("rbplan_sessions")
                   .Help("Sessions currently stored")
                   .Register(*registry_)
                   .Add({});
  session_memory_reserved_ = &prometheus::BuildGauge()
                                  .Name("rbplan_session_memory_reserved_bytes")
                                  .Help("Estimated memory of the stored and pending sessions")
                                  .Register(*registry_)
                                  .Add({});
  session_memory_budget_ = &prometheus::BuildGauge()
                                .Name("rbplan_session_memory_budget_bytes")
                                .Help("The budget sessions are admitted against "
                                      "(--session-memory-budget-mib)")
                                .Register(*registry_)
                                .Add({});
  sessions_limit_ = &prometheus::BuildGauge()
                         .Name("rbplan_sessions_limit")
                         .Help("The most sessions held at once (--max-sessions)")
                         .Register(*registry_)
                         .Add({});
  evictions_ = &prometheus::BuildCounter()
                    .Name("rbplan_sessions_evicted_total")
                    .Help("Sessions deleted after --session-idle-ttl without use")
                    .Register(*registry_)
                    .Add({});
  store_loads_ = &prometheus::BuildCounter()
                     .Name("rbplan_store_loads_total")
                     .Help("Sessions read and decoded from the durable store because this "
                           "process did not hold their current version (written by another "
                           "replica or an earlier process)")
                     .Register(*registry_)
                     .Add({});
  store_cache_bytes_ = &prometheus::BuildGauge()
                            .Name("rbplan_store_cache_bytes")
                            .Help("Estimated memory of the sessions this replica keeps decoded: "
                                  "their particles and fixed part, each map's cost-to-go field "
                                  "once (bounded by --store-cache-mib)")
                            .Register(*registry_)
                            .Add({});
  store_cache_evictions_ = &prometheus::BuildCounter()
                                .Name("rbplan_store_cache_evictions_total")
                                .Help("Decoded sessions dropped to keep the cache within "
                                      "--store-cache-mib (each costs a decode at its next use)")
                                .Register(*registry_)
                                .Add({});
  store_reachable_ = &prometheus::BuildGauge()
                          .Name("rbplan_store_reachable")
                          .Help("1 while the session store answers the check made every "
                                "--store-health-interval, 0 while it does not (gRPC health is "
                                "NOT_SERVING then)")
                          .Register(*registry_)
                          .Add({});
  store_reachable_->Set(1);
  refused_connections_ = &prometheus::BuildCounter()
                              .Name("rbplan_connections_refused_total")
                              .Help("Connections accepted and closed at once because the server "
                                    "had no file descriptor left for them")
                              .Register(*registry_)
                              .Add({});
  quota_refusals_ = &prometheus::BuildCounter()
                        .Name("rbplan_quota_refusals_total")
                        .Help("Calls refused because their principal was over a quota, by limit "
                              "(sessions, streams, plans, updates)")
                        .Register(*registry_);
  rpcs_ = &prometheus::BuildCounter()
               .Name("rbplan_rpcs_total")
               .Help("Finished calls by method and status code")
               .Register(*registry_);
  errors_ = &prometheus::BuildCounter()
                 .Name("rbplan_rpc_errors_total")
                 .Help("Failed calls by method and status code")
                 .Register(*registry_);
}

void ServerMetrics::ObservePlan(absl::Duration latency, int64_t iterations) {
  plan_latency_->Observe(absl::ToDoubleSeconds(latency));
  plan_iterations_histogram_->Observe(static_cast<double>(iterations));
  plan_iterations_total_->Increment(static_cast<double>(iterations));
}

void ServerMetrics::ObserveFilterUpdate(absl::Duration latency) {
  filter_update_latency_->Observe(absl::ToDoubleSeconds(latency));
}

void ServerMetrics::CountEssCollapse() { ess_collapses_->Increment(); }

void ServerMetrics::ObserveQueueWait(absl::Duration wait) {
  queue_wait_->Observe(absl::ToDoubleSeconds(wait));
}

void ServerMetrics::ObserveRefusal(absl::Duration took) {
  refusal_latency_->Observe(absl::ToDoubleSeconds(took));
}

void ServerMetrics::SetSessions(int64_t count) { sessions_->Set(static_cast<double>(count)); }

void ServerMetrics::CountEviction() { evictions_->Increment(); }

void ServerMetrics::CountStoreLoad() { store_loads_->Increment(); }

void ServerMetrics::CountRefusedConnection() { refused_connections_->Increment(); }

void ServerMetrics::SetStoreCacheBytes(int64_t bytes) {
  store_cache_bytes_->Set(static_cast<double>(bytes));
}

void ServerMetrics::CountStoreCacheEviction() { store_cache_evictions_->Increment(); }

void ServerMetrics::SetStoreReachable(bool reachable) { store_reachable_->Set(reachable ? 1 : 0); }

void ServerMetrics::CountQuotaRefusal(const char* limit) {
  quota_refusals_->Add({{"limit", limit}}).Increment();
}

void ServerMetrics::SetReservedSessionMemory(int64_t bytes) {
  session_memory_reserved_->Set(static_cast<double>(bytes));
}

void ServerMetrics::SetSessionsLimit(int64_t sessions) {
  sessions_limit_->Set(static_cast<double>(sessions));
}

void ServerMetrics::SetSessionMemoryBudget(int64_t bytes) {
  session_memory_budget_->Set(static_cast<double>(bytes));
}

void ServerMetrics::CountRpc(absl::string_view method, absl::StatusCode code) {
  const prometheus::Labels labels{{"method", std::string(method)},
                                  {"code", absl::StatusCodeToString(code)}};
  rpcs_->Add(labels).Increment();
  if (code != absl::StatusCode::kOk) errors_->Add(labels).Increment();
}

}  // namespace rbplan::server
