#ifndef RBPLAN_CLIENT_LOAD_CALL_RECORDER_H_
#define RBPLAN_CLIENT_LOAD_CALL_RECORDER_H_

// What one load thread saw, per operation ("Plan", "UpdateBelief", "step",
// "CreateSession", ...): accepted calls, refusals (RESOURCE_EXHAUSTED: the
// server's admission control said no at once, so those must be fast and are
// timed apart from the accepted ones) and other errors, each with its latency,
// plus counts by status code and one example message per failing code.
// Threads record into their own CallRecorder and the driver merges them, so
// recording takes no lock.

#include <cstdint>
#include <functional>
#include <map>
#include <string>

#include "absl/status/status.h"
#include "absl/strings/string_view.h"
#include "client/load/latency_histogram.h"

namespace rbplan::load {

struct OperationStats {
  LatencyHistogram ok;
  LatencyHistogram refused;  // RESOURCE_EXHAUSTED
  LatencyHistogram failed;   // every other non-OK code
  // By canonical code name ("OK", "RESOURCE_EXHAUSTED", ...).
  std::map<std::string, int64_t> codes;
  // The first message seen for each failing code.
  std::map<std::string, std::string> example_messages;
  // Attempts that were retries of a refused one (each attempt is also
  // counted above with its own status).
  int64_t retries = 0;

  int64_t count() const { return ok.count() + refused.count() + failed.count(); }
  void Record(const absl::Status& status, int64_t latency_nanos);
  void Merge(const OperationStats& other);
};

// Server-side figures of the accepted plans, from PlanStatistics.
struct PlanServerStats {
  LatencyHistogram search;      // statistics.elapsed
  LatencyHistogram queue_wait;  // statistics.queue_wait
  // Client latency − search − queue wait: the wire, gRPC and the service's
  // own bookkeeping.
  LatencyHistogram overhead;
  int64_t iterations = 0;
  // Plans that stopped on their time budget / iteration cap.
  int64_t stopped_on_deadline = 0;
  int64_t stopped_on_iterations = 0;

  void Merge(const PlanServerStats& other);
};

class CallRecorder {
 public:
  void Record(absl::string_view operation, const absl::Status& status, int64_t latency_nanos);
  // `operation` is about to be tried again after a refusal.
  void RecordRetry(absl::string_view operation);
  // Retries over every operation.
  int64_t total_retries() const;
  // One accepted plan's server statistics (its client latency included).
  void RecordPlanServerSide(int64_t latency_nanos, int64_t search_nanos, int64_t queue_wait_nanos,
                            int64_t iterations, bool stopped_on_deadline,
                            bool stopped_on_iterations);
  void Merge(const CallRecorder& other);

  // Empty stats for an operation never recorded.
  const OperationStats& operation(absl::string_view name) const;
  const std::map<std::string, OperationStats, std::less<>>& operations() const {
    return operations_;
  }
  const PlanServerStats& plan_server() const { return plan_server_; }

  // Span of the recorded calls (monotonic ns): the first start and the last
  // end. Both 0 until something is recorded by NoteSpan.
  void NoteSpan(int64_t start_nanos, int64_t end_nanos);
  int64_t first_start_nanos() const { return first_start_; }
  int64_t last_end_nanos() const { return last_end_; }
  bool has_span() const { return has_span_; }

 private:
  OperationStats& Find(absl::string_view operation);

  // std::less<> lets string_view names look up without a copy.
  std::map<std::string, OperationStats, std::less<>> operations_;
  PlanServerStats plan_server_;
  bool has_span_ = false;
  int64_t first_start_ = 0;
  int64_t last_end_ = 0;
};

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_CALL_RECORDER_H_
