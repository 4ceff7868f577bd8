#include "client/load/call_recorder.h"

#include <algorithm>

namespace rbplan::load {

void OperationStats::Record(const absl::Status& status, int64_t latency_nanos) {
  const std::string code = absl::StatusCodeToString(status.code());
  ++codes[code];
  if (status.ok()) {
    ok.Record(latency_nanos);
    return;
  }
  if (absl::IsResourceExhausted(status)) {
    refused.Record(latency_nanos);
  } else {
    failed.Record(latency_nanos);
  }
  example_messages.emplace(code, std::string(status.message()));
}

void OperationStats::Merge(const OperationStats& other) {
  ok.Merge(other.ok);
  refused.Merge(other.refused);
  failed.Merge(other.failed);
  for (const auto& [code, count] : other.codes) codes[code] += count;
  for (const auto& [code, message] : other.example_messages)
    example_messages.emplace(code, message);
  retries += other.retries;
}

void PlanServerStats::Merge(const PlanServerStats& other) {
  search.Merge(other.search);
  queue_wait.Merge(other.queue_wait);
  overhead.Merge(other.overhead);
  iterations += other.iterations;
  stopped_on_deadline += other.stopped_on_deadline;
  stopped_on_iterations += other.stopped_on_iterations;
}

OperationStats& CallRecorder::Find(absl::string_view operation) {
  auto it = operations_.find(operation);
  if (it == operations_.end())
    it = operations_.emplace(std::string(operation), OperationStats{}).first;
  return it->second;
}

void CallRecorder::Record(absl::string_view operation, const absl::Status& status,
                          int64_t latency_nanos) {
  Find(operation).Record(status, latency_nanos);
}

void CallRecorder::RecordRetry(absl::string_view operation) { ++Find(operation).retries; }

int64_t CallRecorder::total_retries() const {
  int64_t total = 0;
  for (const auto& [name, stats] : operations_) total += stats.retries;
  return total;
}

void CallRecorder::RecordPlanServerSide(int64_t latency_nanos, int64_t search_nanos,
                                        int64_t queue_wait_nanos, int64_t iterations,
                                        bool stopped_on_deadline, bool stopped_on_iterations) {
  plan_server_.search.Record(search_nanos);
  plan_server_.queue_wait.Record(queue_wait_nanos);
  plan_server_.overhead.Record(latency_nanos - search_nanos - queue_wait_nanos);
  plan_server_.iterations += iterations;
  if (stopped_on_deadline) ++plan_server_.stopped_on_deadline;
  if (stopped_on_iterations) ++plan_server_.stopped_on_iterations;
}

void CallRecorder::Merge(const CallRecorder& other) {
  for (const auto& [name, stats] : other.operations_) {
    auto it = operations_.find(name);
    if (it == operations_.end()) it = operations_.emplace(name, OperationStats{}).first;
    it->second.Merge(stats);
  }
  plan_server_.Merge(other.plan_server_);
  if (other.has_span_) NoteSpan(other.first_start_, other.last_end_);
}

const OperationStats& CallRecorder::operation(absl::string_view name) const {
  static const OperationStats* const kEmpty = new OperationStats();  // immutable
  const auto it = operations_.find(name);
  return it == operations_.end() ? *kEmpty : it->second;
}

void CallRecorder::NoteSpan(int64_t start_nanos, int64_t end_nanos) {
  if (!has_span_) {
    first_start_ = start_nanos;
    last_end_ = end_nanos;
    has_span_ = true;
    return;
  }
  first_start_ = std::min(first_start_, start_nanos);
  last_end_ = std::max(last_end_, end_nanos);
}

}  // namespace rbplan::load
