// TLS on the gRPC port (issue 14, item 1), with certificates made by the
// openssl CLI at test time: a client that trusts the server's CA is served;
// plaintext, a wrong CA and an expired server certificate are refused; under
// mutual TLS a client without a certificate, with one from another CA or an
// expired one is refused; a renewed certificate is served without a restart;
// plaintext on an address other than loopback does not start without
// --insecure.

#include <grpcpp/grpcpp.h>
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/tls_credentials.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "rbplan/v1/planning_service.grpc.pb.h"
#include "tests/integration/test_pki.h"
#include "tests/support/server_process.h"

namespace rbplan {
namespace {

using testing::Pki;
using testing::ServerProcess;

// A channel to `address` with `files` (empty ca_path: plaintext).
std::shared_ptr<grpc::Channel> Channel(const std::string& address, const client::TlsFiles& files,
                                       bool plaintext = false) {
  if (plaintext) return grpc::CreateChannel(address, grpc::InsecureChannelCredentials());
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      client::TlsChannelCredentials(files);
  EXPECT_TRUE(credentials.ok()) << credentials.status();
  return grpc::CreateChannel(address, *credentials);
}

// One health check within 5 s: OK when the handshake and the call succeed.
grpc::Status Check(const std::shared_ptr<grpc::Channel>& channel) {
  auto stub = grpc::health::v1::Health::NewStub(channel);
  grpc::ClientContext context;
  testing::SetTimeout(&context, absl::Seconds(5));
  grpc::health::v1::HealthCheckRequest request;
  grpc::health::v1::HealthCheckResponse response;
  return stub->Check(&context, request, &response);
}

class TlsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    pki_.MakeCa("ca");
    pki_.MakeCa("other-ca");
    pki_.MakeCert("server", "ca");
    pki_.MakeCert("client", "ca");
    pki_.MakeCert("stranger", "other-ca");
  }
  std::vector<std::string> ServerFlags(bool mutual) const {
    std::vector<std::string> flags = {"--metrics-port=-1", "--tls-cert=" + pki_.Path("server.pem"),
                                      "--tls-key=" + pki_.Path("server.key"),
                                      "--tls-reload-interval=1s"};
    if (mutual) flags.push_back("--tls-client-ca=" + pki_.Path("ca.pem"));
    return flags;
  }
  client::TlsFiles Trusting(const std::string& ca) const { return {pki_.Path(ca + ".pem"), "", ""}; }
  client::TlsFiles As(const std::string& name, const std::string& ca = "ca") const {
    return {pki_.Path(ca + ".pem"), pki_.Path(name + ".pem"), pki_.Path(name + ".key")};
  }

  Pki pki_;
};

TEST_F(TlsTest, AClientTrustingTheCaIsServedAndOthersAreNot) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(ServerFlags(false));
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string address = (*server)->address();

  const grpc::Status trusted = Check(Channel(address, Trusting("ca")));
  EXPECT_TRUE(trusted.ok()) << trusted.error_message();
  // A real call over it too.
  auto stub = v1::PlanningService::NewStub(Channel(address, Trusting("ca")));
  grpc::ClientContext context;
  testing::SetTimeout(&context, absl::Seconds(10));
  v1::CreateSessionRequest request;
  v1::Session session;
  EXPECT_TRUE(stub->CreateSession(&context, request, &session).ok());

  EXPECT_EQ(Check(Channel(address, {}, /*plaintext=*/true)).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ(Check(Channel(address, Trusting("other-ca"))).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST_F(TlsTest, AnExpiredServerCertificateIsRefusedByTheClient) {
  pki_.MakeCert("expired-server", "ca", /*days=*/0);
  absl::SleepFor(absl::Milliseconds(1100));
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(
      {"--metrics-port=-1", "--tls-cert=" + pki_.Path("expired-server.pem"),
       "--tls-key=" + pki_.Path("expired-server.key")});
  ASSERT_TRUE(server.ok()) << server.status();
  EXPECT_EQ(Check(Channel((*server)->address(), Trusting("ca"))).error_code(),
            grpc::StatusCode::UNAVAILABLE);
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST_F(TlsTest, MutualTlsServesOnlyClientsWithACertificateFromItsCa) {
  pki_.MakeCert("expired-client", "ca", /*days=*/0);
  absl::SleepFor(absl::Milliseconds(1100));
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(ServerFlags(true));
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string address = (*server)->address();

  const grpc::Status with_certificate = Check(Channel(address, As("client")));
  EXPECT_TRUE(with_certificate.ok()) << with_certificate.error_message();
  EXPECT_EQ(Check(Channel(address, Trusting("ca"))).error_code(), grpc::StatusCode::UNAVAILABLE)
      << "no client certificate";
  EXPECT_EQ(Check(Channel(address, As("stranger"))).error_code(), grpc::StatusCode::UNAVAILABLE)
      << "a certificate from another CA";
  EXPECT_EQ(Check(Channel(address, As("expired-client"))).error_code(),
            grpc::StatusCode::UNAVAILABLE)
      << "an expired certificate";
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST_F(TlsTest, ARenewedCertificateIsServedWithoutARestart) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(ServerFlags(false));
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string address = (*server)->address();
  ASSERT_TRUE(Check(Channel(address, Trusting("ca"))).ok());

  // The operator renews the certificate, now from another CA, in place.
  pki_.MakeCert("renewed", "other-ca");
  std::filesystem::copy_file(pki_.Path("renewed.key"), pki_.Path("server.key"),
                             std::filesystem::copy_options::overwrite_existing);
  std::filesystem::copy_file(pki_.Path("renewed.pem"), pki_.Path("server.pem"),
                             std::filesystem::copy_options::overwrite_existing);
  // Read again within the 1 s reload interval (bounded: 15 s).
  const absl::Time deadline = absl::Now() + absl::Seconds(15);
  bool renewed = false;
  while (!renewed && absl::Now() < deadline) {
    renewed = Check(Channel(address, Trusting("other-ca"))).ok();
    if (!renewed) absl::SleepFor(absl::Milliseconds(200));
  }
  EXPECT_TRUE(renewed) << "the renewed certificate was not served within 15 s";
  EXPECT_EQ(Check(Channel(address, Trusting("ca"))).error_code(), grpc::StatusCode::UNAVAILABLE)
      << "new connections no longer get the old certificate";
  EXPECT_EQ((*server)->Stop(), 0);
}

// docker/healthcheck.sh (the image's HEALTHCHECK) against a TLS server: the
// exit code of one run with `environment` set.
int RunHealthcheck(const std::string& address, const std::string& environment) {
  const std::string cli = RBPLAN_CLI_BINARY;
  const std::string command = absl::StrCat(
      "RBPLAN_HEALTH_ADDR=", address, " RBPLAN_HEALTH_TIMEOUT=3s ", environment,
      " PATH=", cli.substr(0, cli.rfind('/')), ":$PATH /bin/sh ", RBPLAN_HEALTHCHECK_SCRIPT,
      " >/dev/null 2>&1");
  const int status = std::system(command.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST_F(TlsTest, TheContainerHealthCheckSpeaksTls) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(ServerFlags(true));
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string address = (*server)->address();
  const std::string tls = absl::StrCat("RBPLAN_TLS_CERT=", pki_.Path("server.pem"),
                                       " RBPLAN_HEALTH_TLS_CA=", pki_.Path("ca.pem"));
  EXPECT_EQ(RunHealthcheck(address, absl::StrCat(tls, " RBPLAN_HEALTH_TLS_CERT=",
                                                 pki_.Path("client.pem"),
                                                 " RBPLAN_HEALTH_TLS_KEY=", pki_.Path("client.key"))),
            0);
  // Without its client certificate, or in plaintext, the check fails.
  EXPECT_EQ(RunHealthcheck(address, tls), 1);
  EXPECT_EQ(RunHealthcheck(address, ""), 1);
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST_F(TlsTest, PlaintextBeyondLoopbackNeedsInsecure) {
  // Refused before anything is bound.
  absl::StatusOr<std::unique_ptr<ServerProcess>> server =
      ServerProcess::Start({"--metrics-port=-1", "--host=0.0.0.0"});
  ASSERT_FALSE(server.ok());
  EXPECT_NE(std::string(server.status().message()).find("exit"), std::string::npos)
      << server.status();
  // The flags that do not fit are refused too.
  for (const std::vector<std::string>& flags :
       {std::vector<std::string>{"--tls-cert=" + pki_.Path("server.pem")},
        std::vector<std::string>{"--tls-client-ca=" + pki_.Path("ca.pem")},
        std::vector<std::string>{"--tls-cert=" + pki_.Path("missing.pem"),
                                 "--tls-key=" + pki_.Path("server.key")},
        std::vector<std::string>{"--tls-cert=" + pki_.Path("server.ext"),
                                 "--tls-key=" + pki_.Path("server.key")}}) {
    std::vector<std::string> all = {"--metrics-port=-1"};
    all.insert(all.end(), flags.begin(), flags.end());
    EXPECT_FALSE(ServerProcess::Start(all).ok()) << flags[0];
  }
}

}  // namespace
}  // namespace rbplan
