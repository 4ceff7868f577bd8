#ifndef RBPLAN_SERVER_NETWORK_CALL_REACTORS_H_
#define RBPLAN_SERVER_NETWORK_CALL_REACTORS_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "server/network/byte_buffer_conversion.h"
#include "server/metrics/server_metrics.h"
#include "server/session_manager.h"
#include "wire/status_conversion.h"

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
// the typed request, which the work reads until the call is finished, and
// the cancellation flag the work polls; counts the call's outcome.
template <typename Request>
class WorkerUnaryReactor final : public grpc::ServerUnaryReactor {
 public:
  // `cancelled`: the call's cancellation flag (InFlightCalls); null: its own.
  WorkerUnaryReactor(std::string method, ServerMetrics* metrics,
                     std::shared_ptr<std::atomic<bool>> cancelled = nullptr)
      : method_(std::move(method)),
        metrics_(metrics),
        cancelled_(cancelled != nullptr ? std::move(cancelled)
                                        : std::make_shared<std::atomic<bool>>(false)) {}

  Request& request() { return request_; }

  CallContext Context(const grpc::CallbackServerContext& context, Principal principal) const {
    const std::string caller = FairShareCaller(principal, context.peer());
    return CallContext{CallDeadline(context), cancelled_, caller, std::move(principal)};
  }

  void FinishWith(absl::Status status) {
    if (status.code() == absl::StatusCode::kCancelled && !client_cancelled_.load()) {
      // Cancelled from the inside (a shutdown's grace ended: InFlightCalls),
      // not by the client: the call never ran. UNAVAILABLE, which clients
      // and load balancers retry elsewhere; CANCELLED would say the caller
      // gave up, and nobody would retry it.
      status = absl::UnavailableError(absl::StrCat(
          "the server is shutting down (", status.message(),
          "): nothing was applied; retry the call, on another replica if there is one"));
    }
    if (metrics_ != nullptr) {
      metrics_->CountRpc(method_, status.code());
      if (status.code() == absl::StatusCode::kResourceExhausted) {
        metrics_->ObserveRefusal(absl::Now() - received_);
      }
    }
    Finish(ToGrpcStatus(status));
  }

  // A deadline that expires counts as a cancellation too: the plan stops.
  void OnCancel() override {
    client_cancelled_.store(true);
    cancelled_->store(true);
  }
  void OnDone() override { delete this; }

 private:
  const std::string method_;
  ServerMetrics* const metrics_;
  const std::shared_ptr<std::atomic<bool>> cancelled_;
  // Set by gRPC's OnCancel: the client cancelled or its deadline passed.
  std::atomic<bool> client_cancelled_{false};
  // When the handler took the call (before parsing): the start of its
  // server-side latency.
  const absl::Time received_ = absl::Now();
  Request request_;
};

// The status to finish a call with: `result`'s, once its answer is
// serialized into `raw_response`.
template <typename Response>
absl::Status SerializedAnswer(const absl::StatusOr<Response>& result,
                              grpc::ByteBuffer* raw_response) {
  if (!result.ok()) return result.status();
  return ToByteBuffer(*result, raw_response);
}

// Starts `start(request, call, reply)` for a unary RPC whose work runs on the
// pool, once the caller is authenticated (`principal`; else the call ends
// with its UNAUTHENTICATED, before the request is even parsed) and
// `raw_request` has parsed as a Request (else INVALID_ARGUMENT); `reply`
// fills `raw_response` and finishes the call. `cancelled` is the call's
// cancellation flag (see WorkerUnaryReactor).
template <typename Request, typename Response, typename Start>
grpc::ServerUnaryReactor* AnswerFromWorker(grpc::CallbackServerContext* context,
                                           const grpc::ByteBuffer* raw_request,
                                           grpc::ByteBuffer* raw_response, absl::string_view method,
                                           ServerMetrics* metrics,
                                           std::shared_ptr<std::atomic<bool>> cancelled,
                                           absl::StatusOr<Principal> principal, Start start) {
  auto* reactor =
      new WorkerUnaryReactor<Request>(std::string(method), metrics, std::move(cancelled));
  if (!principal.ok()) {
    reactor->FinishWith(principal.status());
    return reactor;
  }
  if (absl::Status parsed = ParseByteBuffer(*raw_request, &reactor->request(), ""); !parsed.ok()) {
    reactor->FinishWith(parsed);
    return reactor;
  }
  start(reactor->request(), reactor->Context(*context, *std::move(principal)),
        [reactor, raw_response](absl::StatusOr<Response> result) {
          reactor->FinishWith(SerializedAnswer(result, raw_response));
        });
  return reactor;
}

// Answers a unary RPC that is quick enough for gRPC's thread (a map lookup):
// `answer(request, principal)` returns an absl::StatusOr of the response;
// an unauthenticated caller gets its UNAUTHENTICATED.
template <typename Request, typename Answer>
grpc::ServerUnaryReactor* AnswerNow(grpc::CallbackServerContext* context,
                                    const grpc::ByteBuffer* raw_request,
                                    grpc::ByteBuffer* raw_response, absl::string_view method,
                                    ServerMetrics* metrics,
                                    const absl::StatusOr<Principal>& principal, Answer answer) {
  Request request;
  absl::Status status = principal.status();
  if (status.ok()) status = ParseByteBuffer(*raw_request, &request, "");
  if (status.ok()) status = SerializedAnswer(answer(request, *principal), raw_response);
  if (metrics != nullptr) metrics->CountRpc(method, status.code());
  grpc::ServerUnaryReactor* reactor = context->DefaultReactor();
  reactor->Finish(ToGrpcStatus(status));
  return reactor;
}

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_CALL_REACTORS_H_
