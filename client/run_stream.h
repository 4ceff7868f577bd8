#ifndef RBPLAN_CLIENT_RUN_STREAM_H_
#define RBPLAN_CLIENT_RUN_STREAM_H_

// The client side of PlanningService.Run: one stream carries a whole control
// loop, each RunStep (action taken, observation) answered by the belief update
// and the next action. The server answers every message with exactly one
// response, in order, so the class is a simple write-then-read loop.

#include <grpcpp/client_context.h>
#include <grpcpp/support/sync_stream.h>

#include <cstdint>
#include <memory>
#include <optional>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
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
};

// Not thread-safe: one episode, one thread (as the protocol is sequential).
class RunStream {
 public:
  using ReaderWriter = grpc::ClientReaderWriter<rbplan::v1::RunRequest, rbplan::v1::RunResponse>;

  // Made by PlanningClient::StartRun, which has already exchanged the start
  // message and its answer.
  RunStream(std::unique_ptr<grpc::ClientContext> context, std::unique_ptr<ReaderWriter> stream,
            rbplan::v1::RunResponse first_response);
  RunStream(const RunStream&) = delete;
  RunStream& operator=(const RunStream&) = delete;
  // Cancels a stream that was not finished, so that the server lets the
  // session go (and deletes it when the start asked for delete_on_close).
  ~RunStream();

  // Reports the action taken and the observation that followed; returns the
  // update it made and the next plan. After an error the stream is over and
  // every later call returns the same status.
  absl::StatusOr<rbplan::v1::RunResponse> Step(int32_t action, absl::Span<const double> observation,
                                               const RunStepOptions& options = {});
  // The same with a message the caller built (expected_step as given).
  absl::StatusOr<rbplan::v1::RunResponse> Step(const rbplan::v1::RunStep& step);

  // Half-closes the stream and returns the server's final status.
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

 private:
  // Closes the stream after a failed write or read and keeps its status.
  absl::Status Fail();

  std::unique_ptr<grpc::ClientContext> context_;
  std::unique_ptr<ReaderWriter> stream_;
  rbplan::v1::RunResponse first_response_;
  int64_t step_ = 0;
  bool finished_ = false;
  absl::Status final_status_;
};

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_RUN_STREAM_H_
