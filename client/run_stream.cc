#include "client/run_stream.h"

#include <utility>

#include "client/conversions.h"

namespace rbplan::client {

RunStream::RunStream(std::unique_ptr<grpc::ClientContext> context,
                     std::unique_ptr<ReaderWriter> stream, rbplan::v1::RunResponse first_response)
    : context_(std::move(context)),
      stream_(std::move(stream)),
      first_response_(std::move(first_response)),
      step_(first_response_.session().step()) {}

RunStream::~RunStream() {
  if (finished_) return;
  // Finish() on a stream the server may still be writing to could block;
  // cancelling first makes it return at once.
  context_->TryCancel();
  stream_->Finish().IgnoreError();
}

absl::StatusOr<rbplan::v1::RunResponse> RunStream::Step(int32_t action,
                                                        absl::Span<const double> observation,
                                                        const RunStepOptions& options) {
  rbplan::v1::RunStep step;
  step.set_action(action);
  step.mutable_observation()->Add(observation.begin(), observation.end());
  if (options.check_step) step.set_expected_step(step_);
  if (options.budget) *step.mutable_budget() = ToProtoDuration(*options.budget);
  if (options.max_iterations) step.set_max_iterations(*options.max_iterations);
  return Step(step);
}

absl::StatusOr<rbplan::v1::RunResponse> RunStream::Step(const rbplan::v1::RunStep& step) {
  if (finished_) {
    return final_status_.ok() ? absl::FailedPreconditionError("the Run stream is finished")
                              : final_status_;
  }
  rbplan::v1::RunRequest request;
  *request.mutable_step() = step;
  if (!stream_->Write(request)) return Fail();
  rbplan::v1::RunResponse response;
  if (!stream_->Read(&response)) return Fail();
  if (response.has_update()) step_ = response.update().step();
  return response;
}

absl::Status RunStream::Finish() {
  if (finished_) return final_status_;
  stream_->WritesDone();
  // The server answers each step before reading the next, so after a
  // half-close nothing but the status is left; drain defensively all the same.
  rbplan::v1::RunResponse ignored;
  while (stream_->Read(&ignored)) {
  }
  final_status_ = FromGrpcStatus(stream_->Finish());
  finished_ = true;
  return final_status_;
}

void RunStream::Cancel() { context_->TryCancel(); }

absl::Status RunStream::Fail() {
  final_status_ = FromGrpcStatus(stream_->Finish());
  finished_ = true;
  if (final_status_.ok()) {
    // The server closed the stream cleanly without answering: a protocol
    // breach from our side of the wire, not a success.
    final_status_ = absl::InternalError("the server closed the Run stream without answering");
  }
  return final_status_;
}

}  // namespace rbplan::client
