// The Run stream over the wire: several steps on one stream, one stream per
// session, protocol errors, attach after close and delete_on_close.

#include <gtest/gtest.h>

#include <memory>
#include <string>
#include <vector>

#include "tests/integration/service_test_util.h"
#include "tests/integration/test_world.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using RunStream = grpc::ClientReaderWriter<v1::RunRequest, v1::RunResponse>;

class RunStreamTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_.Start({"--metrics-port=-1"}); }
  static void TearDownTestSuite() { server_.Stop(); }
  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    client_ = std::make_unique<PlanningClient>(server_->Channel());
  }

  // A stream with its own context (which must outlive it).
  struct Stream {
    grpc::ClientContext context;
    std::unique_ptr<RunStream> stream;
  };
  std::unique_ptr<Stream> Open() {
    auto stream = std::make_unique<Stream>();
    SetTimeout(&stream->context, kCallTimeout);
    stream->stream = client_->stub().Run(&stream->context);
    return stream;
  }

  static v1::RunRequest StartCreate(const v1::SessionConfig& config, bool delete_on_close = false) {
    v1::RunRequest request;
    *request.mutable_start()->mutable_create()->mutable_session_config() = config;
    request.mutable_start()->mutable_budget()->set_seconds(5);
    request.mutable_start()->set_delete_on_close(delete_on_close);
    return request;
  }
  static v1::RunRequest StartAttach(const std::string& name) {
    v1::RunRequest request;
    request.mutable_start()->set_name(name);
    request.mutable_start()->mutable_budget()->set_seconds(5);
    return request;
  }
  static v1::RunRequest Step(int action, const std::vector<double>& observation) {
    v1::RunRequest request;
    request.mutable_step()->set_action(action);
    for (const double value : observation) request.mutable_step()->add_observation(value);
    request.mutable_step()->mutable_budget()->set_seconds(5);
    return request;
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
};

SuiteServer RunStreamTest::server_;

TEST_F(RunStreamTest, SeveralStepsOnOneStreamThenAttachAgain) {
  std::unique_ptr<Stream> run = Open();
  ASSERT_TRUE(run->stream->Write(StartCreate(SmallConfig(17))));
  v1::RunResponse response;
  ASSERT_TRUE(run->stream->Read(&response));
  ASSERT_TRUE(response.has_session());
  const std::string name = response.session().name();
  EXPECT_EQ(response.session().step(), 0);
  EXPECT_FALSE(response.has_update());
  ASSERT_TRUE(response.has_plan());
  EXPECT_EQ(response.plan().step(), 0);

  TestWorld world(17);
  int action = response.plan().action();
  constexpr int kSteps = 5;
  for (int step = 0; step < kSteps; ++step) {
    ASSERT_TRUE(run->stream->Write(Step(action, world.Step(action))));
    ASSERT_TRUE(run->stream->Read(&response)) << "step " << step;
    EXPECT_FALSE(response.has_session());
    EXPECT_EQ(response.update().step(), step + 1);
    EXPECT_EQ(response.plan().step(), step + 1);
    EXPECT_GE(response.plan().action(), 0);
    EXPECT_LT(response.plan().action(), 6);
    action = response.plan().action();
  }

  // While the stream is attached, a second one is refused (and the first is
  // undisturbed).
  {
    std::unique_ptr<Stream> intruder = Open();
    ASSERT_TRUE(intruder->stream->Write(StartAttach(name)));
    v1::RunResponse ignored;
    EXPECT_FALSE(intruder->stream->Read(&ignored));
    const grpc::Status refused = intruder->stream->Finish();
    EXPECT_EQ(refused.error_code(), grpc::StatusCode::FAILED_PRECONDITION)
        << refused.error_message();
  }
  ASSERT_TRUE(run->stream->Write(Step(action, world.Step(action))));
  ASSERT_TRUE(run->stream->Read(&response));
  EXPECT_EQ(response.update().step(), kSteps + 1);

  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.step(), kSteps + 1);

  ASSERT_TRUE(run->stream->WritesDone());
  const grpc::Status closed = run->stream->Finish();
  EXPECT_TRUE(closed.ok()) << closed.error_message();

  // Closed: the session stays and can be attached again, from where it was.
  std::unique_ptr<Stream> again = Open();
  ASSERT_TRUE(again->stream->Write(StartAttach(name)));
  ASSERT_TRUE(again->stream->Read(&response));
  EXPECT_EQ(response.session().name(), name);
  EXPECT_EQ(response.session().step(), kSteps + 1);
  EXPECT_EQ(response.plan().step(), kSteps + 1);
  ASSERT_TRUE(again->stream->WritesDone());
  EXPECT_TRUE(again->stream->Finish().ok());
  EXPECT_TRUE(client_->Delete(name).ok());
}

TEST_F(RunStreamTest, DeleteOnCloseRemovesTheSession) {
  std::unique_ptr<Stream> run = Open();
  ASSERT_TRUE(run->stream->Write(StartCreate(SmallConfig(2), /*delete_on_close=*/true)));
  v1::RunResponse response;
  ASSERT_TRUE(run->stream->Read(&response));
  const std::string name = response.session().name();
  ASSERT_TRUE(run->stream->WritesDone());
  EXPECT_TRUE(run->stream->Finish().ok());
  v1::Session session;
  EXPECT_EQ(client_->Get(name, &session).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(RunStreamTest, FirstMessageMustBeStart) {
  std::unique_ptr<Stream> run = Open();
  ASSERT_TRUE(run->stream->Write(Step(0, std::vector<double>(8, 1.0))));
  v1::RunResponse response;
  EXPECT_FALSE(run->stream->Read(&response));
  const grpc::Status status = run->stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("start", 0), 0u) << status.error_message();
}

TEST_F(RunStreamTest, AttachingAnUnknownSessionIsNotFound) {
  std::unique_ptr<Stream> run = Open();
  ASSERT_TRUE(run->stream->Write(StartAttach("sessions/nobody-here")));
  v1::RunResponse response;
  EXPECT_FALSE(run->stream->Read(&response));
  const grpc::Status status = run->stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::NOT_FOUND);
  // The field is the stream's: start.name (docs/API.md), not the unary "name".
  EXPECT_EQ(status.error_message().rfind("start.name: ", 0), 0u) << status.error_message();
}

TEST_F(RunStreamTest, StepMismatchNamesTheStepField) {
  std::unique_ptr<Stream> run = Open();
  ASSERT_TRUE(run->stream->Write(StartCreate(SmallConfig(9))));
  v1::RunResponse response;
  ASSERT_TRUE(run->stream->Read(&response));
  v1::RunRequest ahead = Step(0, std::vector<double>(8, 5.0));
  ahead.mutable_step()->set_expected_step(7);  // the session is at step 0
  ASSERT_TRUE(run->stream->Write(ahead));
  EXPECT_FALSE(run->stream->Read(&response));
  const grpc::Status status = run->stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::FAILED_PRECONDITION) << status.error_message();
  EXPECT_EQ(status.error_message().rfind("step.expected_step: ", 0), 0u) << status.error_message();
}

TEST_F(RunStreamTest, BadStepEndsTheStreamAndLeavesTheBelief) {
  std::unique_ptr<Stream> run = Open();
  ASSERT_TRUE(run->stream->Write(StartCreate(SmallConfig(9))));
  v1::RunResponse response;
  ASSERT_TRUE(run->stream->Read(&response));
  const std::string name = response.session().name();
  const v1::Belief before = client_->MustBelief(name);

  ASSERT_TRUE(run->stream->Write(Step(0, std::vector<double>(7, 1.0))));  // one value short
  EXPECT_FALSE(run->stream->Read(&response));
  const grpc::Status status = run->stream->Finish();
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message().rfind("step.observation", 0), 0u) << status.error_message();

  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.step(), 0);
  EXPECT_EQ(client_->MustBelief(name).SerializeAsString(), before.SerializeAsString());
  // The failed stream released the session.
  std::unique_ptr<Stream> again = Open();
  ASSERT_TRUE(again->stream->Write(StartAttach(name)));
  ASSERT_TRUE(again->stream->Read(&response));
  ASSERT_TRUE(again->stream->WritesDone());
  EXPECT_TRUE(again->stream->Finish().ok());
}

}  // namespace
}  // namespace rbplan::testing
