#ifndef RBPLAN_SERVER_NETWORK_RUN_STREAM_REACTOR_H_
#define RBPLAN_SERVER_NETWORK_RUN_STREAM_REACTOR_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <memory>
#include <mutex>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "rbplan/v1/planning_service.pb.h"
#include "server/metrics/server_metrics.h"
#include "server/session_manager.h"
#include "server/network/stream_watchdog.h"

namespace rbplan::server {

// One Run stream (docs/API.md, "The Run stream"): the first message opens or
// attaches a session and is answered with a plan from its current belief;
// every later message is a step (action taken, observation, budget) answered
// with the update and the next plan. One message is in flight at a time:
// read → work on the pool → write → read. The stream owns the session's
// stream attachment until it ends; any error ends the stream with that
// status, the belief as the last successful step left it. Messages travel
// as raw bytes (planning_service.h): a request that does not parse ends the
// stream with INVALID_ARGUMENT naming the field ("start.name: not valid
// UTF-8 …") where gRPC would only report the read as failed.
//
// A client that goes quiet cannot pin the stream or its session: waiting
// longer than --stream-idle-timeout for the next message ends the stream
// with DEADLINE_EXCEEDED, and an answer the client does not take (a receive
// window that never opens) within --stream-send-timeout cancels it; either
// way the session is released, kept for a later attach and evictable.
// Once the server drains (StreamWatchdog::BeginDrain) a stream ends with
// UNAVAILABLE whenever it waits for its client: at once when idle, else
// right after the answer in progress.
class RunStreamReactor final : public grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>,
                               public WatchedStream {
 public:
  // `cancelled`: the call's cancellation flag (InFlightCalls); null: its own.
  // `principal`: who the stream is from; an UNAUTHENTICATED one ends the
  // stream at once with that status.
  RunStreamReactor(grpc::CallbackServerContext* context, SessionManager* sessions,
                   ServerMetrics* metrics, std::shared_ptr<std::atomic<bool>> cancelled = nullptr,
                   absl::StatusOr<Principal> principal = Principal());

  void OnReadDone(bool ok) override;
  void OnWriteDone(bool ok) override;
  void OnCancel() override;
  void OnDone() override;
  void OnWatchdogExpired(Wait wait) override;

 private:
  // Reads the next message, armed with the idle timeout.
  void ReadNext();
  bool Finished();
  void HandleStart(const v1::RunStart& start);
  void HandleStep(const v1::RunStep& step);
  // Plans the first answer once the session is known and attached.
  void PlanFirst(v1::Session session, const PlanInput& plan);
  // From a worker: write the answer, or end the stream with the error.
  void Answer(absl::StatusOr<v1::RunResponse> response);
  // Finishes the stream once, releasing the session.
  void End(const absl::Status& status);

  grpc::CallbackServerContext* const context_;
  SessionManager* const sessions_;
  ServerMetrics* const metrics_;
  StreamWatchdog* const watchdog_;
  const CallContext call_;
  // The message being read, then parsed into request_; the answer being
  // written. One of each is in flight at a time.
  grpc::ByteBuffer read_buffer_;
  v1::RunRequest request_;
  grpc::ByteBuffer write_buffer_;
  // Set by the first message (on a gRPC thread, before any work is queued).
  std::string session_name_;
  bool delete_on_close_ = false;

  std::mutex mutex_;
  bool attached_ ABSL_GUARDED_BY(mutex_) = false;
  bool finished_ ABSL_GUARDED_BY(mutex_) = false;
  // Why the watchdog cancelled the stream, for the status it ends with.
  absl::Status cancelled_by_watchdog_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_RUN_STREAM_REACTOR_H_
