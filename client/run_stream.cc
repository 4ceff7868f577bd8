#include "client/run_stream.h"

#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/conversions.h"

namespace rbplan::client {

absl::StatusOr<std::unique_ptr<RunStream>> RunStream::Open(
    rbplan::v1::PlanningService::StubInterface* stub, std::unique_ptr<grpc::ClientContext> context,
    const rbplan::v1::RunStart& start, absl::Duration step_deadline) {
  std::unique_ptr<RunStream> run(new RunStream(std::move(context), step_deadline));
  // Corked: the initial metadata goes out with the start message, and
  // StartCall itself performs no operation (its tag never comes back).
  run->context_->set_initial_metadata_corked(true);
  run->stream_ = stub->PrepareAsyncRun(run->context_.get(), &run->queue_);
  run->stream_->StartCall(nullptr);
  rbplan::v1::RunRequest request;
  *request.mutable_start() = start;
  absl::StatusOr<rbplan::v1::RunResponse> first = run->Exchange(request, step_deadline, "start");
  if (!first.ok()) return first.status();
  run->first_response_ = *std::move(first);
  run->step_ = run->first_response_.session().step();
  return run;
}

RunStream::RunStream(std::unique_ptr<grpc::ClientContext> context, absl::Duration step_deadline)
    : context_(std::move(context)), step_deadline_(step_deadline) {}

RunStream::~RunStream() {
  if (stream_ != nullptr && !finished_) {
    // Finishing a stream the server may still be writing to could block;
    // cancelling first makes every operation return at once.
    context_->TryCancel();
    DrainOutstanding();
    Begin(kFinish);
    stream_->Finish(&grpc_status_, Tag(kFinish));
    Await({kFinish}, absl::InfiniteFuture());
  }
  // A completion queue must be shut down and drained before it goes.
  queue_.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (queue_.Next(&tag, &ok)) {
  }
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
  return Step(step, options.deadline);
}

absl::StatusOr<rbplan::v1::RunResponse> RunStream::Step(const rbplan::v1::RunStep& step,
                                                        std::optional<absl::Duration> deadline) {
  if (finished_) {
    return final_status_.ok() ? absl::FailedPreconditionError("the Run stream is finished")
                              : final_status_;
  }
  rbplan::v1::RunRequest request;
  *request.mutable_step() = step;
  // The step the answer would make, as the server counts them.
  const std::string what = step.has_expected_step()
                               ? absl::StrCat("step ", step.expected_step() + 1, " (expected_step ",
                                              step.expected_step(), ")")
                               : absl::StrCat("step ", step_ + 1);
  absl::StatusOr<rbplan::v1::RunResponse> response =
      Exchange(request, deadline.value_or(step_deadline_), what);
  if (response.ok() && response->has_update()) step_ = response->update().step();
  return response;
}

absl::Status RunStream::Finish() {
  if (finished_) return final_status_;
  const absl::Time until = absl::Now() + step_deadline_;
  // The server answers each step before reading the next, so after the
  // half-close nothing but the status is left to receive.
  Begin(kWritesDone);
  stream_->WritesDone(Tag(kWritesDone));
  Begin(kFinish);
  stream_->Finish(&grpc_status_, Tag(kFinish));
  if (!Await({kWritesDone, kFinish}, until)) {
    context_->TryCancel();
    DrainOutstanding();
    finished_ = true;
    final_status_ = absl::DeadlineExceededError(
        absl::StrCat("finish: no final status within ", absl::FormatDuration(step_deadline_),
                     " (the step deadline); the Run stream was cancelled"));
    return final_status_;
  }
  finished_ = true;
  final_status_ = FromGrpcStatus(grpc_status_);
  return final_status_;
}

void RunStream::Cancel() { context_->TryCancel(); }

absl::StatusOr<rbplan::v1::RunResponse> RunStream::Exchange(const rbplan::v1::RunRequest& request,
                                                            absl::Duration deadline,
                                                            absl::string_view what) {
  const absl::Time until = absl::Now() + deadline;
  Begin(kWrite);
  stream_->Write(request, Tag(kWrite));
  Begin(kRead);
  stream_->Read(&read_buffer_, Tag(kRead));
  if (!Await({kWrite, kRead}, until)) {
    // The watchdog: the answer did not come in time. Cancelling ends the
    // call at once on both sides, whatever the server is doing.
    context_->TryCancel();
    return Fail(absl::DeadlineExceededError(
        absl::StrCat(what, ": no answer within ", absl::FormatDuration(deadline),
                     " (the step deadline); the Run stream was cancelled")));
  }
  if (!succeeded_[kWrite] || !succeeded_[kRead]) return Fail(absl::OkStatus());
  return std::move(read_buffer_);
}

bool RunStream::Await(std::initializer_list<Op> ops, absl::Time deadline) {
  auto pending = [&] {
    for (Op op : ops) {
      if (outstanding_[op]) return true;
    }
    return false;
  };
  // absl::ToChronoTime saturates the infinite future, which gRPC reads as
  // "no deadline".
  const auto until = absl::ToChronoTime(deadline);
  while (pending()) {
    void* tag = nullptr;
    bool ok = false;
    const grpc::CompletionQueue::NextStatus next = queue_.AsyncNext(&tag, &ok, until);
    if (next == grpc::CompletionQueue::TIMEOUT) return false;
    if (next == grpc::CompletionQueue::SHUTDOWN) return true;  // only in the destructor
    const intptr_t op = reinterpret_cast<intptr_t>(tag) - 1;
    if (op < 0 || op >= kOpCount) continue;
    outstanding_[static_cast<size_t>(op)] = false;
    succeeded_[static_cast<size_t>(op)] = ok;
  }
  return true;
}

void RunStream::DrainOutstanding() {
  Await({kWrite, kRead, kWritesDone, kFinish}, absl::InfiniteFuture());
}

absl::Status RunStream::Fail(absl::Status watchdog) {
  DrainOutstanding();
  Begin(kFinish);
  stream_->Finish(&grpc_status_, Tag(kFinish));
  Await({kFinish}, absl::InfiniteFuture());
  finished_ = true;
  final_status_ = watchdog.ok() ? FromGrpcStatus(grpc_status_) : std::move(watchdog);
  if (final_status_.ok()) {
    // The server closed the stream cleanly without answering: a protocol
    // breach from our side of the wire, not a success.
    final_status_ = absl::InternalError("the server closed the Run stream without answering");
  }
  return final_status_;
}

}  // namespace rbplan::client
