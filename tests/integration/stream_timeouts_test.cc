// Run streams whose client goes quiet cannot pin their session (issue 12):
// a stream idle past --stream-idle-timeout ends with DEADLINE_EXCEEDED, a
// client that does not take its answers (its receive window never reopens)
// is cancelled after --stream-send-timeout, and either way the session can
// be attached again. Bounded waits only.

#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <string>
#include <vector>

#include "absl/time/clock.h"
#include "tests/integration/service_test_util.h"
#include "tests/integration/test_world.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using RunStream = grpc::ClientReaderWriter<v1::RunRequest, v1::RunResponse>;

class StreamTimeoutsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    server_.Start({"--metrics-port=-1", "--stream-idle-timeout=500ms",
                   "--stream-send-timeout=1s"});
  }
  static void TearDownTestSuite() { server_.Stop(); }
  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    client_ = std::make_unique<PlanningClient>(server_->Channel());
  }

  static v1::RunRequest StartCreate() {
    v1::RunRequest request;
    *request.mutable_start()->mutable_create()->mutable_session_config() = SmallConfig(41);
    request.mutable_start()->set_max_iterations(5);
    return request;
  }
  static v1::RunRequest StartAttach(const std::string& name) {
    v1::RunRequest request;
    request.mutable_start()->set_name(name);
    request.mutable_start()->set_max_iterations(5);
    return request;
  }

  // Whether a new stream can attach `name` (the old one let it go), polled
  // for up to `within`.
  bool CanAttach(const std::string& name, absl::Duration within) {
    const absl::Time give_up = absl::Now() + within;
    while (absl::Now() < give_up) {
      grpc::ClientContext context;
      SetTimeout(&context, kCallTimeout);
      std::unique_ptr<RunStream> stream = client_->stub().Run(&context);
      v1::RunResponse response;
      if (stream->Write(StartAttach(name)) && stream->Read(&response)) {
        stream->WritesDone();
        stream->Finish().ok();
        return true;
      }
      const grpc::Status refused = stream->Finish();
      if (refused.error_code() != grpc::StatusCode::FAILED_PRECONDITION) return false;
      absl::SleepFor(absl::Milliseconds(100));
    }
    return false;
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
};

SuiteServer StreamTimeoutsTest::server_;

TEST_F(StreamTimeoutsTest, AnIdleStreamEndsAndReleasesItsSession) {
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  std::unique_ptr<RunStream> stream = client_->stub().Run(&context);
  ASSERT_TRUE(stream->Write(StartCreate()));
  v1::RunResponse first;
  ASSERT_TRUE(stream->Read(&first));
  const std::string name = first.session().name();
  // Then nothing: the server ends the stream well before the call's own
  // 30 s deadline.
  const absl::Time start = absl::Now();
  v1::RunResponse none;
  EXPECT_FALSE(stream->Read(&none));
  const grpc::Status status = stream->Finish();
  EXPECT_LT(absl::Now() - start, absl::Seconds(20));
  EXPECT_EQ(status.error_code(), grpc::StatusCode::DEADLINE_EXCEEDED) << status.error_message();
  EXPECT_NE(status.error_message().find("--stream-idle-timeout"), std::string::npos)
      << status.error_message();
  EXPECT_TRUE(CanAttach(name, absl::Seconds(10)));
}

// A client whose stream window is 1 KiB and that never reads: after a few
// answers the server's write cannot complete. The server cancels the stream
// after the send timeout and releases the session, instead of holding both
// forever.
TEST_F(StreamTimeoutsTest, AClientThatDoesNotReadIsCancelledAndReleasesItsSession) {
  grpc::ChannelArguments arguments;
  arguments.SetInt("grpc.http2.lookahead_bytes", 1024);
  arguments.SetInt(GRPC_ARG_HTTP2_BDP_PROBE, 0);
  auto channel = grpc::CreateCustomChannel(server_->address(), grpc::InsecureChannelCredentials(),
                                           arguments);
  auto stub = v1::PlanningService::NewStub(channel);
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  std::unique_ptr<RunStream> stream = stub->Run(&context);
  ASSERT_TRUE(stream->Write(StartCreate()));
  v1::RunResponse first;
  ASSERT_TRUE(stream->Read(&first));  // the one answer it takes
  const std::string name = first.session().name();

  TestWorld world(42);
  int sent = 0;
  const absl::Time start = absl::Now();
  const absl::Time give_up = start + absl::Seconds(20);
  // Steps until the server stops taking them (it is stuck writing) or the
  // stream ends; the client never reads.
  while (absl::Now() < give_up && sent < 2000) {
    v1::RunRequest step;
    step.mutable_step()->set_action(0);
    for (const double value : world.Step(0)) step.mutable_step()->add_observation(value);
    step.mutable_step()->set_max_iterations(1);
    if (!stream->Write(step)) break;
    ++sent;
  }
  EXPECT_GT(sent, 0);
  // The writes stopped because the server cancelled the stream, long before
  // the call's own 30 s deadline would have.
  EXPECT_LT(absl::Now() - start, absl::Seconds(15)) << sent << " steps written";
  EXPECT_TRUE(CanAttach(name, absl::Seconds(10)));
  context.TryCancel();
  stream->Finish().ok();
}

}  // namespace
}  // namespace rbplan::testing
