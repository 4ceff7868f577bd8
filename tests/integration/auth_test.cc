// Authenticated callers and sessions owned by them (issue 14, items 2 and 3):
// with a token file every call but the health check needs a valid bearer
// token (missing, wrong and revoked ones are UNAUTHENTICATED); a session
// belongs to the principal that made it, and every RPC of another principal
// on it is NOT_FOUND, as for a missing one, and ListSessions shows one's own
// only; an admin lists and deletes all. Under mutual TLS without tokens the
// principal is the client certificate's common name.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/tls_credentials.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "rbplan/v1/planning_service.grpc.pb.h"
#include "tests/integration/test_pki.h"
#include "tests/integration/test_tokens.h"
#include "tests/support/server_process.h"

namespace rbplan {
namespace {

using testing::Pki;
using testing::Sha256Hex;
using testing::TokenEntry;
using testing::WriteTokenFile;
using testing::ServerProcess;

// A client with `token` (empty: none) on `channel`.
class Caller {
 public:
  Caller(std::shared_ptr<grpc::Channel> channel, std::string token)
      : stub_(v1::PlanningService::NewStub(channel)),
        health_(grpc::health::v1::Health::NewStub(channel)),
        token_(std::move(token)) {}

  grpc::StatusCode Create(const std::string& id, std::string* name = nullptr) {
    v1::CreateSessionRequest request;
    request.set_session_id(id);
    request.mutable_session_config()->mutable_filter()->set_particles(20);
    v1::Session session;
    auto context = Context();
    const grpc::Status status = stub_->CreateSession(context.get(), request, &session);
    if (name != nullptr) *name = session.name();
    return status.error_code();
  }
  grpc::StatusCode Get(const std::string& name) {
    v1::GetSessionRequest request;
    request.set_name(name);
    v1::Session session;
    auto context = Context();
    return stub_->GetSession(context.get(), request, &session).error_code();
  }
  grpc::StatusCode Update(const std::string& name) {
    v1::UpdateBeliefRequest request;
    request.set_name(name);
    request.set_action(0);
    for (int i = 0; i < 8; ++i) request.add_observation(i % 2 == 0 ? 5.0 : 0.1);
    request.set_expected_step(0);
    v1::UpdateBeliefResponse response;
    auto context = Context();
    return stub_->UpdateBelief(context.get(), request, &response).error_code();
  }
  grpc::StatusCode Plan(const std::string& name) {
    v1::PlanRequest request;
    request.set_name(name);
    request.set_max_iterations(50);
    v1::PlanResponse response;
    auto context = Context();
    return stub_->Plan(context.get(), request, &response).error_code();
  }
  grpc::StatusCode Belief(const std::string& name) {
    v1::GetBeliefRequest request;
    request.set_name(name + "/belief");
    v1::Belief belief;
    auto context = Context();
    return stub_->GetBelief(context.get(), request, &belief).error_code();
  }
  grpc::StatusCode Delete(const std::string& name) {
    v1::DeleteSessionRequest request;
    request.set_name(name);
    google::protobuf::Empty empty;
    auto context = Context();
    return stub_->DeleteSession(context.get(), request, &empty).error_code();
  }
  // The first answer of a Run stream attaching `name` (its code).
  grpc::StatusCode Attach(const std::string& name) {
    auto context = Context();
    auto stream = stub_->Run(context.get());
    v1::RunRequest start;
    start.mutable_start()->set_name(name);
    start.mutable_start()->set_max_iterations(20);
    stream->Write(start);
    stream->WritesDone();
    v1::RunResponse response;
    while (stream->Read(&response)) {
    }
    return stream->Finish().error_code();
  }
  // Names listed, every page.
  std::set<std::string> List(grpc::StatusCode* code = nullptr) {
    std::set<std::string> names;
    std::string token;
    do {
      v1::ListSessionsRequest request;
      request.set_page_size(1);
      request.set_page_token(token);
      v1::ListSessionsResponse response;
      auto context = Context();
      const grpc::Status status = stub_->ListSessions(context.get(), request, &response);
      if (code != nullptr) *code = status.error_code();
      if (!status.ok()) break;
      for (const v1::Session& session : response.sessions()) names.insert(session.name());
      token = response.next_page_token();
    } while (!token.empty());
    return names;
  }
  grpc::StatusCode Health() {
    grpc::ClientContext context;  // no token: probes have none
    testing::SetTimeout(&context, absl::Seconds(5));
    grpc::health::v1::HealthCheckRequest request;
    grpc::health::v1::HealthCheckResponse response;
    return health_->Check(&context, request, &response).error_code();
  }

 private:
  std::unique_ptr<grpc::ClientContext> Context() const {
    auto context = std::make_unique<grpc::ClientContext>();
    testing::SetTimeout(context.get(), absl::Seconds(10));
    if (!token_.empty()) context->AddMetadata("authorization", "Bearer " + token_);
    return context;
  }
  std::unique_ptr<v1::PlanningService::Stub> stub_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_;
  std::string token_;
};

class AuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    tokens_ = (std::filesystem::temp_directory_path() /
               absl::StrCat("rbplan-tokens-", getpid(), "-", absl::ToUnixNanos(absl::Now()),
                            ".json"))
                  .string();
    WriteTokenFile(tokens_, kEntries);
    absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(
        {"--metrics-port=-1", "--auth-tokens=" + tokens_, "--auth-reload-interval=100ms"});
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
  }
  void TearDown() override {
    if (server_ != nullptr) {
      EXPECT_EQ(server_->Stop(), 0);
    }
    std::filesystem::remove(tokens_);
  }
  Caller As(const std::string& token) const { return Caller(server_->Channel(), token); }

  const std::vector<TokenEntry> kEntries = {{"alpha-secret-1", "alpha", ""},
                                            {"beta-secret-2", "beta", ""},
                                            {"ops-secret-3", "ops", "ROLE_ADMIN"}};
  std::string tokens_;
  std::unique_ptr<ServerProcess> server_;
};

TEST_F(AuthTest, EveryCallButHealthNeedsAValidToken) {
  Caller nobody = As("");
  Caller forger = As("alpha-secret-X");
  EXPECT_EQ(nobody.Health(), grpc::StatusCode::OK);
  for (Caller* caller : {&nobody, &forger}) {
    EXPECT_EQ(caller->Create("unauth-1"), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(caller->Get("sessions/unauth-1"), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(caller->Plan("sessions/unauth-1"), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(caller->Update("sessions/unauth-1"), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(caller->Belief("sessions/unauth-1"), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(caller->Delete("sessions/unauth-1"), grpc::StatusCode::UNAUTHENTICATED);
    EXPECT_EQ(caller->Attach("sessions/unauth-1"), grpc::StatusCode::UNAUTHENTICATED);
    grpc::StatusCode listed;
    caller->List(&listed);
    EXPECT_EQ(listed, grpc::StatusCode::UNAUTHENTICATED);
  }
  // Nothing was created by them.
  EXPECT_TRUE(As("ops-secret-3").List().empty());
}

TEST_F(AuthTest, ASessionIsItsCreatorsAndInvisibleToOthers) {
  Caller alpha = As("alpha-secret-1");
  Caller beta = As("beta-secret-2");
  Caller ops = As("ops-secret-3");
  std::string mine;
  ASSERT_EQ(alpha.Create("alpha-robot", &mine), grpc::StatusCode::OK);
  std::string theirs;
  ASSERT_EQ(beta.Create("beta-robot", &theirs), grpc::StatusCode::OK);

  // Beta cannot tell alpha's session from a missing one, on any RPC.
  for (const std::string& name : {mine, std::string("sessions/no-such-robot")}) {
    EXPECT_EQ(beta.Get(name), grpc::StatusCode::NOT_FOUND) << name;
    EXPECT_EQ(beta.Update(name), grpc::StatusCode::NOT_FOUND) << name;
    EXPECT_EQ(beta.Plan(name), grpc::StatusCode::NOT_FOUND) << name;
    EXPECT_EQ(beta.Belief(name), grpc::StatusCode::NOT_FOUND) << name;
    EXPECT_EQ(beta.Attach(name), grpc::StatusCode::NOT_FOUND) << name;
    EXPECT_EQ(beta.Delete(name), grpc::StatusCode::NOT_FOUND) << name;
  }
  EXPECT_EQ(beta.List(), std::set<std::string>{theirs});
  EXPECT_EQ(alpha.List(), std::set<std::string>{mine});

  // Alpha's session is untouched and alpha drives it.
  EXPECT_EQ(alpha.Get(mine), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Update(mine), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Plan(mine), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Belief(mine), grpc::StatusCode::OK);

  // The admin lists and reads all and deletes any; it does not drive them.
  EXPECT_EQ(ops.List(), (std::set<std::string>{mine, theirs}));
  EXPECT_EQ(ops.Get(mine), grpc::StatusCode::OK);
  EXPECT_EQ(ops.Plan(mine), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(ops.Delete(theirs), grpc::StatusCode::OK);
  EXPECT_EQ(beta.Get(theirs), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(alpha.Delete(mine), grpc::StatusCode::OK);
}

TEST_F(AuthTest, ARevokedTokenIsRefusedOnceTheFileIsReread) {
  Caller alpha = As("alpha-secret-1");
  ASSERT_EQ(alpha.Create("revoked-robot"), grpc::StatusCode::OK);
  WriteTokenFile(tokens_, {kEntries[1], kEntries[2]});
  const absl::Time deadline = absl::Now() + absl::Seconds(10);
  grpc::StatusCode code = grpc::StatusCode::OK;
  while (code != grpc::StatusCode::UNAUTHENTICATED && absl::Now() < deadline) {
    code = alpha.Get("sessions/revoked-robot");
    if (code != grpc::StatusCode::UNAUTHENTICATED) absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_EQ(code, grpc::StatusCode::UNAUTHENTICATED);
  // The others' tokens still work; a token added to the file works too.
  EXPECT_EQ(As("beta-secret-2").List().size(), 0u);
  WriteTokenFile(tokens_, {kEntries[1], kEntries[2], {"gamma-secret-4", "gamma", ""}});
  const absl::Time added = absl::Now() + absl::Seconds(10);
  Caller gamma = As("gamma-secret-4");
  while (gamma.Create("gamma-robot") != grpc::StatusCode::OK && absl::Now() < added) {
    absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_EQ(gamma.Get("sessions/gamma-robot"), grpc::StatusCode::OK);
}

// Quotas per principal, hit exactly at their limit.
class QuotaTest : public AuthTest {
 protected:
  void SetUp() override {
    tokens_ = (std::filesystem::temp_directory_path() /
               absl::StrCat("rbplan-quota-tokens-", getpid(), ".json"))
                  .string();
    WriteTokenFile(tokens_, kEntries);
    // Two plans at once, then one every 2 s: no test machine is slow enough
    // to refill a token between the calls below.
    absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(
        {"--metrics-port=-1", "--auth-tokens=" + tokens_, "--principal-max-sessions=2",
         "--principal-max-streams=1", "--principal-plans-per-second=0.5",
         "--principal-burst=4s"});
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
  }
};

TEST_F(QuotaTest, SessionsPerPrincipalStopAtTheirMaximum) {
  Caller alpha = As("alpha-secret-1");
  Caller beta = As("beta-secret-2");
  EXPECT_EQ(alpha.Create("quota-a1"), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Create("quota-a2"), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Create("quota-a3"), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_EQ(beta.Create("quota-b1"), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Delete("sessions/quota-a1"), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Create("quota-a3"), grpc::StatusCode::OK);
}

TEST_F(QuotaTest, PlansPerPrincipalStopAtTheirRate) {
  Caller alpha = As("alpha-secret-1");
  Caller beta = As("beta-secret-2");
  std::string mine, theirs;
  ASSERT_EQ(alpha.Create("rate-a", &mine), grpc::StatusCode::OK);
  ASSERT_EQ(beta.Create("rate-b", &theirs), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Plan(mine), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Plan(mine), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Plan(mine), grpc::StatusCode::RESOURCE_EXHAUSTED);
  // Beta's share is its own.
  EXPECT_EQ(beta.Plan(theirs), grpc::StatusCode::OK);
}

TEST_F(QuotaTest, StreamsPerPrincipalStopAtTheirMaximum) {
  Caller alpha = As("alpha-secret-1");
  std::string first, second;
  ASSERT_EQ(alpha.Create("stream-a1", &first), grpc::StatusCode::OK);
  ASSERT_EQ(alpha.Create("stream-a2", &second), grpc::StatusCode::OK);
  // One stream held open, attached to the first session.
  auto stub = v1::PlanningService::NewStub(server_->Channel());
  grpc::ClientContext context;
  testing::SetTimeout(&context, absl::Seconds(20));
  context.AddMetadata("authorization", "Bearer alpha-secret-1");
  auto stream = stub->Run(&context);
  v1::RunRequest start;
  start.mutable_start()->set_name(first);
  start.mutable_start()->set_max_iterations(20);
  ASSERT_TRUE(stream->Write(start));
  v1::RunResponse response;
  ASSERT_TRUE(stream->Read(&response));
  // A second one, on the other session, is over the maximum.
  EXPECT_EQ(alpha.Attach(second), grpc::StatusCode::RESOURCE_EXHAUSTED);
  stream->WritesDone();
  while (stream->Read(&response)) {
  }
  ASSERT_TRUE(stream->Finish().ok());
  // Closed, the share is free again (the server releases it when the stream
  // ends: bounded wait).
  const absl::Time deadline = absl::Now() + absl::Seconds(10);
  grpc::StatusCode code = grpc::StatusCode::RESOURCE_EXHAUSTED;
  while (code == grpc::StatusCode::RESOURCE_EXHAUSTED && absl::Now() < deadline) {
    code = alpha.Attach(second);
    if (code == grpc::StatusCode::RESOURCE_EXHAUSTED) absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_EQ(code, grpc::StatusCode::OK);
}

TEST(AuthStartTest, ABadTokenFileStopsTheStart) {
  const std::string path =
      (std::filesystem::temp_directory_path() / absl::StrCat("rbplan-bad-tokens-", getpid()))
          .string();
  for (const std::string& content :
       {std::string("{\"tokens\": [{\"sha256\": \"abc\", \"principal\": \"x\"}]}"),
        std::string("{\"tokens\": [{\"sha256\": \"") + Sha256Hex("t") + "\"}]}",
        std::string("not json"), std::string("{\"tokenz\": []}")}) {
    std::ofstream(path) << content;
    EXPECT_FALSE(
        ServerProcess::Start({"--metrics-port=-1", "--auth-tokens=" + path}).ok())
        << content;
  }
  std::filesystem::remove(path);
  EXPECT_FALSE(ServerProcess::Start({"--metrics-port=-1", "--auth-tokens=" + path}).ok())
      << "a missing file";
}

// Mutual TLS without tokens: the certificate's common name is the principal.
TEST(CertificatePrincipalTest, TheClientCertificateNamesThePrincipal) {
  Pki pki;
  pki.MakeCa("ca");
  pki.MakeCert("server", "ca");
  pki.MakeCert("alpha", "ca");
  pki.MakeCert("beta", "ca");
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(
      {"--metrics-port=-1", "--tls-cert=" + pki.Path("server.pem"),
       "--tls-key=" + pki.Path("server.key"), "--tls-client-ca=" + pki.Path("ca.pem")});
  ASSERT_TRUE(server.ok()) << server.status();
  auto channel_as = [&](const std::string& who) {
    client::TlsFiles files{pki.Path("ca.pem"), pki.Path(who + ".pem"), pki.Path(who + ".key")};
    return grpc::CreateChannel((*server)->address(), *client::TlsChannelCredentials(files));
  };
  Caller alpha(channel_as("alpha"), "");
  Caller beta(channel_as("beta"), "");
  std::string name;
  ASSERT_EQ(alpha.Create("cert-robot", &name), grpc::StatusCode::OK);
  EXPECT_EQ(alpha.Plan(name), grpc::StatusCode::OK);
  EXPECT_EQ(beta.Plan(name), grpc::StatusCode::NOT_FOUND);
  EXPECT_TRUE(beta.List().empty());
  EXPECT_EQ(alpha.List(), std::set<std::string>{name});
  EXPECT_EQ((*server)->Stop(), 0);
}

}  // namespace
}  // namespace rbplan
