#ifndef RBPLAN_SERVER_CALL_REACTORS_H_
#define RBPLAN_SERVER_CALL_REACTORS_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/server_metrics.h"
#include "server/session_manager.h"
#include "server/status_conversion.h"

namespace rbplan::server {

// The call's deadline as absl::Time; gRPC reports "none" as the largest
// time point.
inline absl::Time CallDeadline(const grpc::CallbackServerContext& context) {
  const auto deadline = context.deadline();
  if (deadline == std::chrono::system_clock::time_point::max()) return absl::InfiniteFuture();
  return absl::FromChrono(deadline);
}

// A unary call whose answer comes from a worker: the handler hands the work
// over and returns at once; the work Finish()es the call from the pool. Owns
// the cancellation flag the work polls, and counts the call's outcome.
class WorkerUnaryReactor final : public grpc::ServerUnaryReactor {
 public:
  WorkerUnaryReactor(std::string method, ServerMetrics* metrics)
      : method_(std::move(method)),
        metrics_(metrics),
        cancelled_(std::make_shared<std::atomic<bool>>(false)) {}

  CallContext Context(const grpc::CallbackServerContext& context) const {
    return CallContext{CallDeadline(context), cancelled_};
  }

  void FinishWith(const absl::Status& status) {
    if (metrics_ != nullptr) metrics_->CountRpc(method_, status.code());
    Finish(ToGrpcStatus(status));
  }

  // A deadline that expires counts as a cancellation too: the plan stops.
  void OnCancel() override { cancelled_->store(true); }
  void OnDone() override { delete this; }

 private:
  const std::string method_;
  ServerMetrics* const metrics_;
  const std::shared_ptr<std::atomic<bool>> cancelled_;
};

// Starts `start(call, reply)` for a unary RPC whose work runs on the pool;
// `reply` fills `response` and finishes the call.
template <typename Response, typename Start>
grpc::ServerUnaryReactor* AnswerFromWorker(grpc::CallbackServerContext* context, Response* response,
                                           absl::string_view method, ServerMetrics* metrics,
                                           Start start) {
  auto* reactor = new WorkerUnaryReactor(std::string(method), metrics);
  start(reactor->Context(*context), [reactor, response](absl::StatusOr<Response> result) {
    if (result.ok()) *response = *std::move(result);
    reactor->FinishWith(result.status());
  });
  return reactor;
}

// Answers a unary RPC that is quick enough for gRPC's thread (a map lookup).
inline grpc::ServerUnaryReactor* AnswerNow(grpc::CallbackServerContext* context,
                                           absl::string_view method, ServerMetrics* metrics,
                                           const absl::Status& status) {
  if (metrics != nullptr) metrics->CountRpc(method, status.code());
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(ToGrpcStatus(status));
  return reactor;
}

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_CALL_REACTORS_H_
