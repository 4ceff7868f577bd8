// What a server with authentication shows to whom besides the planning
// service (issue 14, item 2): server reflection asks for the same
// credentials as every call unless --reflection=open (or is not served,
// --reflection=off), and with --metrics-auth=token /metrics answers only a
// scrape whose HTTP Basic password is a ROLE_METRICS or ROLE_ADMIN token. A
// ROLE_METRICS token calls nothing else. --metrics-host binds /metrics
// elsewhere than the gRPC port. And what a malformed client cannot do to
// reflection or with a request over --max-message-size.

#include <google/protobuf/descriptor.h>
#include <google/protobuf/descriptor.pb.h>
#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/escaping.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "rbplan/v1/planning_service.grpc.pb.h"
#include "tests/integration/http_get.h"
#include "tests/integration/service_test_util.h"
#include "tests/integration/test_tokens.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

namespace reflection = grpc::reflection::v1alpha;

// One reflection stream: each request written and its answer read, then
// the stream's status.
struct ReflectionExchange {
  grpc::Status status;
  std::vector<reflection::ServerReflectionResponse> responses;
};

ReflectionExchange Reflect(const std::shared_ptr<grpc::Channel>& channel,
                           const std::string& token,
                           const std::vector<reflection::ServerReflectionRequest>& requests) {
  auto stub = reflection::ServerReflection::NewStub(channel);
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  if (!token.empty()) context.AddMetadata("authorization", "Bearer " + token);
  auto stream = stub->ServerReflectionInfo(&context);
  ReflectionExchange exchange;
  for (const reflection::ServerReflectionRequest& request : requests) {
    reflection::ServerReflectionResponse response;
    if (!stream->Write(request) || !stream->Read(&response)) break;
    exchange.responses.push_back(response);
  }
  stream->WritesDone();
  exchange.status = stream->Finish();
  return exchange;
}

reflection::ServerReflectionRequest ListServices() {
  reflection::ServerReflectionRequest request;
  request.set_list_services("");
  return request;
}

reflection::ServerReflectionRequest FileContaining(const std::string& symbol) {
  reflection::ServerReflectionRequest request;
  request.set_file_containing_symbol(symbol);
  return request;
}

std::vector<std::string> ServiceNames(const reflection::ServerReflectionResponse& response) {
  std::vector<std::string> names;
  for (const auto& service : response.list_services_response().service()) {
    names.push_back(service.name());
  }
  return names;
}

class ExposureTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tokens_ = (std::filesystem::temp_directory_path() /
               absl::StrCat("rbplan-exposure-tokens-", getpid(), "-",
                            absl::ToUnixNanos(absl::Now()), ".json"))
                  .string();
    WriteTokenFile(tokens_, {{"alpha-secret-1", "alpha", ""},
                             {"scraper-secret-2", "prometheus", "ROLE_METRICS"},
                             {"ops-secret-3", "ops", "ROLE_ADMIN"}});
  }
  void TearDown() override { std::filesystem::remove(tokens_); }

  std::unique_ptr<ServerProcess> Start(std::vector<std::string> flags) {
    flags.push_back("--auth-tokens=" + tokens_);
    absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(flags);
    EXPECT_TRUE(server.ok()) << server.status();
    return server.ok() ? *std::move(server) : nullptr;
  }

  std::string tokens_;
};

TEST_F(ExposureTest, ReflectionAsksForTheSameCredentialsAsEveryCall) {
  std::unique_ptr<ServerProcess> server = Start({"--metrics-port=-1"});
  ASSERT_NE(server, nullptr);
  EXPECT_EQ(Reflect(server->Channel(), "", {ListServices()}).status.error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  EXPECT_EQ(Reflect(server->Channel(), "alpha-secret-X", {ListServices()}).status.error_code(),
            grpc::StatusCode::UNAUTHENTICATED);
  const ReflectionExchange alpha = Reflect(server->Channel(), "alpha-secret-1", {ListServices()});
  ASSERT_TRUE(alpha.status.ok()) << alpha.status.error_message();
  ASSERT_EQ(alpha.responses.size(), 1u);
  EXPECT_EQ(ServiceNames(alpha.responses[0]),
            (std::vector<std::string>{"rbplan.v1.PlanningService", "grpc.health.v1.Health",
                                      "grpc.reflection.v1alpha.ServerReflection"}));
  // A scraper's token is for /metrics only.
  EXPECT_EQ(Reflect(server->Channel(), "scraper-secret-2", {ListServices()}).status.error_code(),
            grpc::StatusCode::PERMISSION_DENIED);
  auto stub = v1::PlanningService::NewStub(server->Channel());
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  context.AddMetadata("authorization", "Bearer scraper-secret-2");
  v1::ListSessionsResponse listed;
  const grpc::Status status = stub->ListSessions(&context, v1::ListSessionsRequest(), &listed);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::PERMISSION_DENIED);
  EXPECT_TRUE(absl::StrContains(status.error_message(), "ROLE_METRICS")) << status.error_message();
  EXPECT_EQ(server->Stop(), 0);
}

TEST_F(ExposureTest, ReflectionCanBeOpenOrOff) {
  std::unique_ptr<ServerProcess> open = Start({"--metrics-port=-1", "--reflection=open"});
  ASSERT_NE(open, nullptr);
  const ReflectionExchange anyone = Reflect(open->Channel(), "", {ListServices()});
  EXPECT_TRUE(anyone.status.ok()) << anyone.status.error_message();
  EXPECT_EQ(anyone.responses.size(), 1u);
  EXPECT_EQ(open->Stop(), 0);

  std::unique_ptr<ServerProcess> off = Start({"--metrics-port=-1", "--reflection=off"});
  ASSERT_NE(off, nullptr);
  EXPECT_EQ(Reflect(off->Channel(), "alpha-secret-1", {ListServices()}).status.error_code(),
            grpc::StatusCode::UNIMPLEMENTED);
  EXPECT_EQ(off->Stop(), 0);

  EXPECT_FALSE(ServerProcess::Start({"--metrics-port=-1", "--reflection=sometimes"}).ok());
}

// The files reflection sends for a symbol are enough to rebuild it: a pool
// built from them alone (no compiled-in descriptors) describes the service
// exactly as the test binary's own generated code does.
TEST_F(ExposureTest, ReflectionSendsEveryFileASymbolNeedsOnce) {
  std::unique_ptr<ServerProcess> server = Start({"--metrics-port=-1"});
  ASSERT_NE(server, nullptr);
  reflection::ServerReflectionRequest unknown = FileContaining("no.such.Thing");
  reflection::ServerReflectionRequest nothing;
  const ReflectionExchange exchange =
      Reflect(server->Channel(), "alpha-secret-1",
              {FileContaining("rbplan.v1.PlanningService"), FileContaining("rbplan.v1.Belief"),
               unknown, nothing});
  ASSERT_TRUE(exchange.status.ok()) << exchange.status.error_message();
  ASSERT_EQ(exchange.responses.size(), 4u);

  // The files in any order: build each once its imports are built.
  std::vector<google::protobuf::FileDescriptorProto> pending;
  for (const std::string& bytes :
       exchange.responses[0].file_descriptor_response().file_descriptor_proto()) {
    ASSERT_TRUE(pending.emplace_back().ParseFromString(bytes));
  }
  google::protobuf::DescriptorPool pool;
  bool progressed = true;
  while (!pending.empty() && progressed) {
    progressed = false;
    for (auto it = pending.begin(); it != pending.end();) {
      bool ready = true;
      for (const std::string& import : it->dependency()) {
        ready = ready && pool.FindFileByName(import) != nullptr;
      }
      if (!ready) {
        ++it;
        continue;
      }
      ASSERT_NE(pool.BuildFile(*it), nullptr) << it->name();
      it = pending.erase(it);
      progressed = true;
    }
  }
  ASSERT_TRUE(pending.empty()) << pending.front().name() << " lacks an import";
  const google::protobuf::ServiceDescriptor* rebuilt =
      pool.FindServiceByName("rbplan.v1.PlanningService");
  ASSERT_NE(rebuilt, nullptr);
  const google::protobuf::ServiceDescriptor* compiled = google::protobuf::DescriptorPool::generated_pool()->FindServiceByName(
      "rbplan.v1.PlanningService");
  ASSERT_NE(compiled, nullptr);
  ASSERT_EQ(rebuilt->method_count(), compiled->method_count());
  for (int i = 0; i < compiled->method_count(); ++i) {
    EXPECT_EQ(rebuilt->method(i)->name(), compiled->method(i)->name());
    EXPECT_EQ(rebuilt->method(i)->input_type()->full_name(),
              compiled->method(i)->input_type()->full_name());
    EXPECT_EQ(rebuilt->method(i)->input_type()->field_count(),
              compiled->method(i)->input_type()->field_count());
  }
  // rbplan.v1.Belief's file came with the service's imports: not sent again.
  EXPECT_EQ(exchange.responses[1].file_descriptor_response().file_descriptor_proto_size(), 0);
  EXPECT_FALSE(exchange.responses[1].has_error_response());
  EXPECT_EQ(exchange.responses[2].error_response().error_code(),
            static_cast<int>(grpc::StatusCode::NOT_FOUND));
  EXPECT_EQ(exchange.responses[3].error_response().error_code(),
            static_cast<int>(grpc::StatusCode::INVALID_ARGUMENT));
  EXPECT_EQ(server->Stop(), 0);
}

// Parsed by rbplan's own walker: INVALID_ARGUMENT naming the field, and
// nothing in the server's log (gRPC's plugin logged a protobuf error line).
TEST_F(ExposureTest, AReflectionRequestThatIsNotUtf8IsInvalidArgument) {
  std::unique_ptr<ServerProcess> server = Start({"--metrics-port=-1"});
  ASSERT_NE(server, nullptr);
  // (This client's protobuf logs that it serializes a bad string; the
  // server's must not.)
  const ReflectionExchange exchange =
      Reflect(server->Channel(), "alpha-secret-1", {FileContaining("rbplan.v1.\xff\xfe")});
  EXPECT_EQ(exchange.status.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_TRUE(absl::StrContains(exchange.status.error_message(), "file_containing_symbol"))
      << exchange.status.error_message();
  EXPECT_EQ(server->Stop(), 0);
  EXPECT_FALSE(absl::StrContains(server->stderr_text(), "UTF-8")) << server->stderr_text();
}

std::string BasicAuthorization(const std::string& user, const std::string& password) {
  return absl::StrCat("Authorization: Basic ", absl::Base64Escape(user + ":" + password), "\r\n");
}

TEST_F(ExposureTest, MetricsWithTokenAuthAnswerOnlyTheScraperAndAdmins) {
  std::unique_ptr<ServerProcess> server = Start({"--metrics-auth=token"});
  ASSERT_NE(server, nullptr);
  const int port = server->metrics_port();
  ASSERT_GT(port, 0);
  for (const std::string& headers :
       {std::string(), BasicAuthorization("prometheus", "scraper-secret-X"),
        BasicAuthorization("alpha", "alpha-secret-1")}) {
    const absl::StatusOr<std::string> refused = HttpGet(port, "/metrics", headers);
    ASSERT_FALSE(refused.ok()) << headers;
    EXPECT_TRUE(absl::StrContains(refused.status().message(), " 401 ")) << refused.status();
  }
  for (const char* password : {"scraper-secret-2", "ops-secret-3"}) {
    const absl::StatusOr<std::string> scraped =
        HttpGet(port, "/metrics", BasicAuthorization("any-user", password));
    ASSERT_TRUE(scraped.ok()) << scraped.status();
    EXPECT_TRUE(absl::StrContains(*scraped, "rbplan_sessions")) << password;
  }
  EXPECT_EQ(server->Stop(), 0);
  // Token auth without a token file has nothing to check against.
  EXPECT_FALSE(ServerProcess::Start({"--metrics-auth=token"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--metrics-auth=basic"}).ok());
}

TEST(MetricsHostTest, MetricsListenWhereTheFlagSays) {
  // 127.0.0.2 is loopback too (127/8), but another address than the gRPC
  // port's 127.0.0.1.
  absl::StatusOr<std::unique_ptr<ServerProcess>> server =
      ServerProcess::Start({"--metrics-host=127.0.0.2"});
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_TRUE(absl::StartsWith((*server)->metrics_address(), "127.0.0.2:"))
      << (*server)->metrics_address();
  const absl::StatusOr<std::string> on_grpc_host = HttpGet((*server)->metrics_port(), "/metrics");
  EXPECT_FALSE(on_grpc_host.ok());
  EXPECT_TRUE(absl::StrContains(on_grpc_host.status().message(), "cannot connect"))
      << on_grpc_host.status();
  EXPECT_EQ((*server)->Stop(), 0);
}

// A client cannot make the server take in more than --max-message-size:
// gRPC refuses the request before rbplan parses it, and the session is as
// it was.
TEST(MessageSizeTest, ARequestOverTheMaximumIsRefusedAndChangesNothing) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server =
      ServerProcess::Start({"--metrics-port=-1", "--max-message-size=65536"});
  ASSERT_TRUE(server.ok()) << server.status();
  PlanningClient client((*server)->Channel());
  const std::string name = client.MustCreate(SmallConfig(1));
  auto stub = v1::PlanningService::NewStub((*server)->Channel());
  v1::UpdateBeliefRequest request;
  request.set_name(name);
  request.set_action(0);
  for (int i = 0; i < 10000; ++i) request.add_observation(1.0);  // 80 kB of doubles
  ASSERT_GT(request.ByteSizeLong(), 65536u);
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  v1::UpdateBeliefResponse response;
  const grpc::Status status = stub->UpdateBelief(&context, request, &response);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << status.error_message();
  grpc::ClientContext get_context;
  SetTimeout(&get_context, kCallTimeout);
  v1::GetSessionRequest get;
  get.set_name(name);
  v1::Session session;
  ASSERT_TRUE(stub->GetSession(&get_context, get, &session).ok());
  EXPECT_EQ(session.step(), 0);
  EXPECT_EQ((*server)->Stop(), 0);
}

}  // namespace
}  // namespace rbplan::testing
