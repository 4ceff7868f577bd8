// Requests that do not parse, over the wire: a string field that is not
// UTF-8 (sent with the plain stub, whose std::string fields take any bytes)
// is INVALID_ARGUMENT naming the field, on unary calls and on the Run
// stream; bytes that are no message are INVALID_ARGUMENT too (sent with the
// generic stub). Nothing is created, the server stays healthy, and it logs
// nothing about UTF-8 (gRPC's typed handlers answered UNIMPLEMENTED with no
// message and protobuf logged a line per request).
//
// The client's own protobuf logs a line for each bad string it serializes;
// those lines are the test's, not the server's.

#include <grpcpp/generic/generic_stub.h>
#include <gtest/gtest.h>

#include <future>
#include <memory>
#include <string>
#include <utility>

#include "absl/strings/match.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/integration/http_get.h"
#include "tests/integration/service_test_util.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

constexpr char kBadName[] = "sessions/\xff\xfe";  // byte 10 of 11 is bad
constexpr char kMethodPrefix[] = "/rbplan.v1.PlanningService/";

using RunStream = grpc::ClientReaderWriter<v1::RunRequest, v1::RunResponse>;

class RequestDecodingTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_.Start({}); }
  static void TearDownTestSuite() { server_.Stop(); }
  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    client_ = std::make_unique<PlanningClient>(server_->Channel());
    stderr_before_ = server_->stderr_text().size();
  }
  void TearDown() override {
    if (server_.get() == nullptr) return;
    // protobuf's line reads "String field '…' contains invalid UTF-8 data
    // when parsing a protocol buffer".
    const std::string logged = server_->stderr_text().substr(stderr_before_);
    EXPECT_FALSE(absl::StrContains(logged, "invalid UTF-8")) << logged;
    // Still serving, and still answering well-formed requests.
    EXPECT_EQ(client_->Get("sessions/nobody-here", &session_).error_code(),
              grpc::StatusCode::NOT_FOUND);
  }

  int SessionCount() {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    v1::ListSessionsResponse listed;
    EXPECT_TRUE(client_->stub().ListSessions(&context, v1::ListSessionsRequest(), &listed).ok());
    return listed.sessions_size();
  }

  // A unary call with `bytes` as the request, through the generic stub.
  grpc::Status CallWithBytes(const std::string& method, const std::string& bytes) {
    grpc::GenericStub stub(server_->Channel());
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    grpc::Slice slice(bytes);
    grpc::ByteBuffer request(&slice, 1);
    grpc::ByteBuffer response;
    std::promise<grpc::Status> done;
    stub.UnaryCall(&context, kMethodPrefix + method, grpc::StubOptions(), &request, &response,
                   [&done](grpc::Status status) { done.set_value(std::move(status)); });
    return done.get_future().get();
  }

  // Opens a Run stream, writes `first` and returns how the stream ended.
  grpc::Status RunWith(const v1::RunRequest& first) {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    std::unique_ptr<RunStream> stream = client_->stub().Run(&context);
    stream->Write(first);
    v1::RunResponse response;
    EXPECT_FALSE(stream->Read(&response));
    return stream->Finish();
  }

  // A Run stream on `context` attached to session `name`, its first answer
  // read.
  std::unique_ptr<RunStream> Attach(grpc::ClientContext* context, const std::string& name) {
    SetTimeout(context, kCallTimeout);
    std::unique_ptr<RunStream> stream = client_->stub().Run(context);
    v1::RunRequest attach;
    attach.mutable_start()->set_name(name);
    attach.mutable_start()->set_max_iterations(5);
    EXPECT_TRUE(stream->Write(attach));
    v1::RunResponse response;
    EXPECT_TRUE(stream->Read(&response));
    EXPECT_EQ(response.session().name(), name);
    return stream;
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
  size_t stderr_before_ = 0;
  v1::Session session_;
};

SuiteServer RequestDecodingTest::server_;

TEST_F(RequestDecodingTest, NameThatIsNotUtf8IsInvalidArgumentOnEveryMethod) {
  constexpr char kMessage[] = "name: not valid UTF-8 (byte 10 of 11); string fields must be UTF-8";
  grpc::Status status = client_->Get(kBadName, &session_);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), kMessage);

  // The answers on the worker pool (Plan, UpdateBelief, GetBelief) and on
  // gRPC's thread (DeleteSession) alike.
  v1::PlanRequest plan;
  plan.set_name(kBadName);
  v1::PlanResponse planned;
  status = client_->Plan(plan, &planned);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), kMessage);

  v1::UpdateBeliefResponse updated;
  status = client_->Update(kBadName, 0, std::vector<double>(8, 1.0), 0, &updated);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), kMessage);

  v1::Belief belief;
  status = client_->Belief(kBadName, &belief);  // "sessions/\xff\xfe/belief"
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StartsWith(status.error_message(), "name: not valid UTF-8 (byte 10 of 18)"))
      << status.error_message();

  status = client_->Delete(kBadName);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), kMessage);
}

TEST_F(RequestDecodingTest, CreateSessionNamesTheFieldAndCreatesNothing) {
  const int before = SessionCount();
  v1::Session created;

  grpc::Status status = client_->Create(SmallConfig(1), &created, "robot-\xc0\xaf");
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "session_id: not valid UTF-8 (byte 7 of 8); string fields must be UTF-8");

  v1::SessionConfig nested = SmallConfig(2);
  nested.mutable_planner()->set_preset("\xed\xa0\x80");  // a UTF-16 surrogate
  status = client_->Create(nested, &created);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StartsWith(status.error_message(),
                               "session_config.planner.preset: not valid UTF-8 (byte 1 of 3)"))
      << status.error_message();

  v1::SessionConfig repeated = SmallConfig(3);
  repeated.mutable_localization()->add_actions()->set_name("forward");
  repeated.mutable_localization()->add_actions()->set_name("left\xe2\x82");
  status = client_->Create(repeated, &created);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StartsWith(status.error_message(),
                               "session_config.localization.actions[1].name: not valid UTF-8"))
      << status.error_message();

  EXPECT_EQ(SessionCount(), before);
}

TEST_F(RequestDecodingTest, RunStreamNamesTheStreamsField) {
  const int before = SessionCount();
  v1::RunRequest attach;
  attach.mutable_start()->set_name(kBadName);
  grpc::Status status = RunWith(attach);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "start.name: not valid UTF-8 (byte 10 of 11); string fields must be UTF-8");

  v1::RunRequest create;
  *create.mutable_start()->mutable_create()->mutable_session_config() = SmallConfig(4);
  create.mutable_start()->mutable_create()->set_session_id("robot-\xff");
  status = RunWith(create);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StartsWith(status.error_message(), "start.create.session_id: not valid UTF-8"))
      << status.error_message();
  EXPECT_EQ(SessionCount(), before);
}

TEST_F(RequestDecodingTest, BadMessageOnAnOpenStreamEndsItAndReleasesTheSession) {
  const std::string name = client_->MustCreate(SmallConfig(5));
  {
    grpc::ClientContext context;
    std::unique_ptr<RunStream> stream = Attach(&context, name);
    v1::RunRequest bad;
    bad.mutable_start()->set_name(kBadName);
    stream->Write(bad);
    v1::RunResponse response;
    EXPECT_FALSE(stream->Read(&response));
    const grpc::Status status = stream->Finish();
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
    EXPECT_TRUE(absl::StartsWith(status.error_message(), "start.name: not valid UTF-8"))
        << status.error_message();
  }
  // The stream let go of the session: it can be attached again.
  grpc::ClientContext context;
  std::unique_ptr<RunStream> stream = Attach(&context, name);
  ASSERT_TRUE(stream->WritesDone());
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_TRUE(client_->Delete(name).ok());
}

TEST_F(RequestDecodingTest, BytesThatAreNoMessageAreInvalidArgument) {
  const std::string garbage = "\xff\xff\xff";  // a varint that never ends
  grpc::Status status = CallWithBytes("GetSession", garbage);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "the request is not a well-formed rbplan.v1.GetSessionRequest");

  // A name that claims more bytes than there are.
  status = CallWithBytes("CreateSession", "\x12\x10robot");
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(),
            "the request is not a well-formed rbplan.v1.CreateSessionRequest");

  // An empty request is a well-formed message with every field unset.
  status = CallWithBytes("GetSession", "");
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StartsWith(status.error_message(), "name: required")) << status.error_message();
}

TEST_F(RequestDecodingTest, BytesThatAreNoMessageEndTheRunStream) {
  grpc::GenericStub stub(server_->Channel());
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  grpc::CompletionQueue queue;
  const auto await = [&queue] {
    void* tag = nullptr;
    bool ok = false;
    EXPECT_TRUE(queue.Next(&tag, &ok));
    return ok;
  };
  std::unique_ptr<grpc::GenericClientAsyncReaderWriter> call =
      stub.PrepareCall(&context, std::string(kMethodPrefix) + "Run", &queue);
  call->StartCall(nullptr);
  ASSERT_TRUE(await());
  grpc::Slice slice(std::string("\x0a\x05\x12\x09sessions/"));  // start claims 5 of 12 bytes
  grpc::ByteBuffer request(&slice, 1);
  call->Write(request, nullptr);
  await();  // may fail if the server has ended the stream already
  grpc::ByteBuffer response;
  call->Read(&response, nullptr);
  EXPECT_FALSE(await());
  grpc::Status status;
  call->Finish(&status, nullptr);
  EXPECT_TRUE(await());
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(status.error_message(), "the request is not a well-formed rbplan.v1.RunRequest");
  queue.Shutdown();
  void* tag = nullptr;
  bool ok = false;
  while (queue.Next(&tag, &ok)) {
  }
}

TEST_F(RequestDecodingTest, RefusalsAreCountedAsInvalidArgument) {
  const int port = server_->metrics_port();
  ASSERT_GT(port, 0);
  const auto count = [port] {
    absl::StatusOr<std::string> metrics = HttpGet(port, "/metrics");
    EXPECT_TRUE(metrics.ok()) << metrics.status();
    return MetricValue(metrics.value_or(""), "rbplan_rpc_errors_total",
                       {"method=\"GetSession\"", "code=\"INVALID_ARGUMENT\""})
        .value_or(0);
  };
  const double before = count();
  EXPECT_EQ(client_->Get(kBadName, &session_).error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(CallWithBytes("GetSession", "\xff").error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(count(), before + 2);
}

// grpc.health.v1 is gRPC's own service (grpc::EnableDefaultHealthCheckService),
// which decodes its request itself; a service name that is not UTF-8 is
// refused there without a log line either.
TEST_F(RequestDecodingTest, HealthCheckWithAServiceNameThatIsNotUtf8) {
  std::unique_ptr<grpc::health::v1::Health::Stub> health =
      grpc::health::v1::Health::NewStub(server_->Channel());
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  grpc::health::v1::HealthCheckRequest request;
  request.set_service("rbplan.v1.\xff");
  grpc::health::v1::HealthCheckResponse response;
  const grpc::Status status = health->Check(&context, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();

  grpc::ClientContext again;
  SetTimeout(&again, kCallTimeout);
  request.set_service("");
  ASSERT_TRUE(health->Check(&again, request, &response).ok());
  EXPECT_EQ(response.status(), grpc::health::v1::HealthCheckResponse::SERVING);
}

}  // namespace
}  // namespace rbplan::testing
