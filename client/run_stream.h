#ifndef RBPLAN_CLIENT_RUN_STREAM_H_
#define RBPLAN_CLIENT_RUN_STREAM_H_

// The client side of PlanningService.Run: one stream carries a whole control
// loop, each RunStep (action taken, observation) answered by the belief update
// and the next action. The server answers every message with exactly one
// response, in order, so the class is a simple write-then-read loop.
//
// Every message has a deadline of its own (the step deadline) besides the
// stream's: the stream runs on its own completion queue, and a message not
// answered in time cancels the stream (ClientContext::TryCancel) and fails
// with DEADLINE_EXCEEDED naming the step. No thread is involved.

#include <grpcpp/client_context.h>
#include <grpcpp/completion_queue.h>
#include <grpcpp/support/async_stream.h>

#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "absl/types/span.h"
#include "rbplan/v1/planning_service.grpc.pb.h"

namespace rbplan::client {

// What the next plan asks for; unset fields take the session's defaults.
struct RunStepOptions {
  std::optional<absl::Duration> budget;
  std::optional<int64_t> max_iterations;
  // Send expected_step (the stream's own count of the session's steps), so
  // that the server refuses a step it did not expect. On by default.
  bool check_step = true;
  // This step's answer must come within this; unset: the stream's step
  // deadline (CallOptions::step_deadline, ClientOptions::default_step_deadline).
  std::optional<absl::Duration> deadline;
};

// Not thread-safe: one episode, one thread (as the protocol is sequential),
// except Cancel(), which any thread may call.
class RunStream {
 public:
  using AsyncReaderWriter =
      grpc::ClientAsyncReaderWriterInterface<rbplan::v1::RunRequest, rbplan::v1::RunResponse>;

  // Starts a Run call on `stub` with `context` (its deadline bounds the
  // whole stream), sends `start` and waits at most `step_deadline` for its
  // answer. Used by PlanningClient::StartRun.
  static absl::StatusOr<std::unique_ptr<RunStream>> Open(
      rbplan::v1::PlanningService::StubInterface* stub,
      std::unique_ptr<grpc::ClientContext> context, const rbplan::v1::RunStart& start,
      absl::Duration step_deadline);

  RunStream(const RunStream&) = delete;
  RunStream& operator=(const RunStream&) = delete;
  // Cancels a stream that was not finished, so that the server lets the
  // session go (and deletes it when the start asked for delete_on_close).
  ~RunStream();

  // Reports the action taken and the observation that followed; returns the
  // update it made and the next plan. After an error the stream is over and
  // every later call returns the same status. No answer within the step's
  // deadline: the stream is cancelled and the status is DEADLINE_EXCEEDED
  // ("step 7 (expected_step 6): no answer within 2s, ..."); the step may or
  // may not have been applied, so resend it with the same expected_step on a
  // new stream (the server replays an applied step instead of applying it
  // twice).
  absl::StatusOr<rbplan::v1::RunResponse> Step(int32_t action, absl::Span<const double> observation,
                                               const RunStepOptions& options = {});
  // The same with a message the caller built (expected_step as given).
  absl::StatusOr<rbplan::v1::RunResponse> Step(
      const rbplan::v1::RunStep& step, std::optional<absl::Duration> deadline = std::nullopt);

  // Half-closes the stream and returns the server's final status, waiting at
  // most the step deadline for it.
  absl::Status Finish();
  // Ends the stream at once (from any thread); the server sees CANCELLED.
  void Cancel();

  // The session opened or attached by the start message.
  const rbplan::v1::Session& session() const { return first_response_.session(); }
  // The first plan, made from the belief the stream started with.
  const rbplan::v1::PlanResponse& first_plan() const { return first_response_.plan(); }
  // The session's step after the last response (what the next step expects).
  int64_t step() const { return step_; }
  bool finished() const { return finished_; }
  absl::Duration step_deadline() const { return step_deadline_; }

 private:
  // The operations that can be outstanding on the completion queue; each
  // one's tag is its index.
  enum Op { kWrite, kRead, kWritesDone, kFinish, kOpCount };

  RunStream(std::unique_ptr<grpc::ClientContext> context, absl::Duration step_deadline);

  // Writes `request` and reads its answer, both within `deadline`; `what`
  // names the message in a watchdog error.
  absl::StatusOr<rbplan::v1::RunResponse> Exchange(const rbplan::v1::RunRequest& request,
                                                   absl::Duration deadline, absl::string_view what);
  // Waits until none of `ops` is outstanding, or `deadline`: false then.
  bool Await(std::initializer_list<Op> ops, absl::Time deadline);
  // After the stream broke (or was cancelled): waits for every outstanding
  // operation, then for the final status, and keeps it. `watchdog`, when
  // not OK, replaces the CANCELLED of a stream the watchdog cancelled.
  absl::Status Fail(absl::Status watchdog);
  // Waits (without deadline) for every outstanding operation; gRPC returns
  // them promptly once the call is cancelled or over.
  void DrainOutstanding();
  void Begin(Op op) { outstanding_[op] = true; }
  static void* Tag(Op op) { return reinterpret_cast<void*>(static_cast<intptr_t>(op) + 1); }

  std::unique_ptr<grpc::ClientContext> context_;
  grpc::CompletionQueue queue_;
  std::unique_ptr<AsyncReaderWriter> stream_;
  const absl::Duration step_deadline_;
  std::array<bool, kOpCount> outstanding_ = {};
  std::array<bool, kOpCount> succeeded_ = {};
  rbplan::v1::RunResponse read_buffer_;
  grpc::Status grpc_status_;
  rbplan::v1::RunResponse first_response_;
  int64_t step_ = 0;
  bool finished_ = false;
  absl::Status final_status_;
};

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_RUN_STREAM_H_
