// What an operator relies on: the startup line, health (SERVING, then
// NOT_SERVING while draining on SIGTERM, in-flight calls finishing), server
// reflection, and the Prometheus endpoint with counters that move.

#include <gtest/gtest.h>
#include <signal.h>

#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "tests/integration/http_get.h"
#include "tests/integration/service_test_util.h"
#include "tests/support/redis_process.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using grpc::health::v1::Health;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;

// "127.0.0.1:<port>" with a port in [1, 65535]. (No std::regex: GCC 12
// warns inside <regex> under the sanitizers, and warnings are errors.)
bool IsLoopbackAddress(absl::string_view address) {
  constexpr absl::string_view kHost = "127.0.0.1:";
  int port = 0;
  return absl::StartsWith(address, kHost) &&
         absl::SimpleAtoi(address.substr(kHost.size()), &port) && port >= 1 && port <= 65535 &&
         address.substr(kHost.size()).front() != '0';
}

HealthCheckResponse::ServingStatus CheckHealth(Health::Stub& health, const std::string& service,
                                               grpc::Status* status_out = nullptr) {
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  HealthCheckRequest request;
  request.set_service(service);
  HealthCheckResponse response;
  const grpc::Status status = health.Check(&context, request, &response);
  if (status_out != nullptr) *status_out = status;
  return status.ok() ? response.status() : HealthCheckResponse::UNKNOWN;
}

TEST(StartupTest, FirstLineIsListeningOnHostAndPort) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start();
  ASSERT_TRUE(server.ok()) << server.status();
  const std::string& line = (*server)->first_line();
  EXPECT_TRUE(absl::StartsWith(line, "listening on ") &&
              IsLoopbackAddress(absl::string_view(line).substr(13)))
      << line;
  EXPECT_TRUE(IsLoopbackAddress((*server)->metrics_address())) << (*server)->metrics_address();
}

TEST(StartupTest, BadFlagsAreRefusedAtStart) {
  EXPECT_FALSE(ServerProcess::Start({"--max-particles=0"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--max-budget=-1s"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--metrics-port=-7"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--worker-nice=20"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--worker-idle-spin=-1ms"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--max-concurrent-streams=0"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--keepalive-timeout=inf"}).ok());
  EXPECT_FALSE(ServerProcess::Start({"--max-connection-idle=-1s"}).ok());
}

TEST(HealthTest, ServingForTheServerAndTheService) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start();
  ASSERT_TRUE(server.ok()) << server.status();
  std::unique_ptr<Health::Stub> health = Health::NewStub((*server)->Channel());
  EXPECT_EQ(CheckHealth(*health, ""), HealthCheckResponse::SERVING);
  EXPECT_EQ(CheckHealth(*health, "rbplan.v1.PlanningService"), HealthCheckResponse::SERVING);
  grpc::Status unknown;
  CheckHealth(*health, "no.such.Service", &unknown);
  EXPECT_EQ(unknown.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST(ReflectionTest, ListsThePlanningService) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start();
  ASSERT_TRUE(server.ok()) << server.status();
  auto reflection = grpc::reflection::v1alpha::ServerReflection::NewStub((*server)->Channel());
  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  auto stream = reflection->ServerReflectionInfo(&context);
  grpc::reflection::v1alpha::ServerReflectionRequest request;
  request.set_list_services("");
  ASSERT_TRUE(stream->Write(request));
  grpc::reflection::v1alpha::ServerReflectionResponse response;
  ASSERT_TRUE(stream->Read(&response));
  std::vector<std::string> services;
  for (const auto& service : response.list_services_response().service()) {
    services.push_back(service.name());
  }
  EXPECT_NE(std::find(services.begin(), services.end(), "rbplan.v1.PlanningService"),
            services.end());
  EXPECT_NE(std::find(services.begin(), services.end(), "grpc.health.v1.Health"), services.end());

  // And it can describe the service's file, which is what grpcurl needs.
  request.set_file_containing_symbol("rbplan.v1.PlanningService");
  ASSERT_TRUE(stream->Write(request));
  ASSERT_TRUE(stream->Read(&response));
  EXPECT_GT(response.file_descriptor_response().file_descriptor_proto_size(), 0);
  stream->WritesDone();
  EXPECT_TRUE(stream->Finish().ok());
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST(MetricsTest, EndpointIsScrapedAndItsCountersMove) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start();
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->metrics_port();
  ASSERT_GT(port, 0);
  absl::StatusOr<std::string> before = HttpGet(port, "/metrics");
  ASSERT_TRUE(before.ok()) << before.status();
  EXPECT_NE(before->find("rbplan_sessions"), std::string::npos);
  const double plans_before =
      MetricValue(*before, "rbplan_rpcs_total", {"method=\"Plan\"", "code=\"OK\""}).value_or(0);

  PlanningClient client((*server)->Channel());
  const std::string name = client.MustCreate(SmallConfig(1));
  v1::PlanResponse planned;
  ASSERT_TRUE(client.PlanIterations(name, 10, &planned).ok());
  v1::PlanRequest unknown;
  unknown.set_name("sessions/nobody-here");
  EXPECT_FALSE(client.Plan(unknown, &planned).ok());
  v1::UpdateBeliefResponse updated;
  ASSERT_TRUE(
      client.Update(name, 0, std::vector<double>{10, 0, 10, 0, 10, 0, 10, 0}, 0, &updated).ok());

  absl::StatusOr<std::string> after = HttpGet(port, "/metrics");
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_EQ(MetricValue(*after, "rbplan_rpcs_total", {"method=\"Plan\"", "code=\"OK\""}),
            plans_before + 1);
  EXPECT_EQ(
      MetricValue(*after, "rbplan_rpc_errors_total", {"method=\"Plan\"", "code=\"NOT_FOUND\""}),
      1.0);
  EXPECT_EQ(MetricValue(*after, "rbplan_sessions"), 1.0);
  EXPECT_GE(MetricValue(*after, "rbplan_plan_latency_seconds_count").value_or(0), 1.0);
  EXPECT_GE(MetricValue(*after, "rbplan_plan_iterations_total").value_or(0), 1.0);
  EXPECT_GE(MetricValue(*after, "rbplan_filter_update_latency_seconds_count").value_or(0), 1.0);
  EXPECT_EQ((*server)->Stop(), 0);
}

// Refusals (RESOURCE_EXHAUSTED) are timed at the server, and only they.
TEST(MetricsTest, RefusalsAreTimedAtTheServer) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server =
      ServerProcess::Start({"--max-sessions=1"});
  ASSERT_TRUE(server.ok()) << server.status();
  const int port = (*server)->metrics_port();
  ASSERT_GT(port, 0);
  PlanningClient client((*server)->Channel());
  const std::string name = client.MustCreate(SmallConfig(1));
  v1::Session second;
  const grpc::Status refused = client.Create(SmallConfig(2), &second);
  EXPECT_EQ(refused.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED) << refused.error_message();
  v1::PlanResponse planned;
  ASSERT_TRUE(client.PlanIterations(name, 10, &planned).ok());

  absl::StatusOr<std::string> metrics = HttpGet(port, "/metrics");
  ASSERT_TRUE(metrics.ok()) << metrics.status();
  EXPECT_EQ(MetricValue(*metrics, "rbplan_refusal_latency_seconds_count"), 1.0);
  const std::optional<double> seconds = MetricValue(*metrics, "rbplan_refusal_latency_seconds_sum");
  ASSERT_TRUE(seconds.has_value());
  EXPECT_GT(*seconds, 0.0);
  EXPECT_EQ((*server)->Stop(), 0);
}

// A replica that cannot reach its shared store says so through health, so
// that a load balancer moves its sessions (docs/SCALING.md, Partitions);
// once the store answers again, SERVING again.
TEST(HealthTest, NotServingWhileTheStoreDoesNotAnswer) {
  absl::StatusOr<std::unique_ptr<RedisProcess>> redis = RedisProcess::Start();
  ASSERT_TRUE(redis.ok()) << redis.status();
  absl::StatusOr<std::unique_ptr<ServerProcess>> started = ServerProcess::Start(
      {absl::StrCat("--store=redis://", (*redis)->host(), ":", (*redis)->port(), "/0"),
       "--store-health-interval=100ms", "--store-timeout=300ms"});
  ASSERT_TRUE(started.ok()) << started.status();
  ServerProcess& server = **started;
  std::unique_ptr<Health::Stub> health = Health::NewStub(server.Channel());
  grpc::ClientContext watch_context;
  SetTimeout(&watch_context, kCallTimeout);
  auto watch = health->Watch(&watch_context, HealthCheckRequest());
  HealthCheckResponse watched;
  ASSERT_TRUE(watch->Read(&watched));
  EXPECT_EQ(watched.status(), HealthCheckResponse::SERVING);

  (*redis)->Kill();
  ASSERT_TRUE(watch->Read(&watched));
  EXPECT_EQ(watched.status(), HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(CheckHealth(*health, "rbplan.v1.PlanningService"), HealthCheckResponse::NOT_SERVING);
  absl::StatusOr<std::string> metrics = HttpGet(server.metrics_port(), "/metrics");
  ASSERT_TRUE(metrics.ok()) << metrics.status();
  EXPECT_EQ(MetricValue(*metrics, "rbplan_store_reachable"), 0.0);

  ASSERT_TRUE((*redis)->Restart().ok());
  ASSERT_TRUE(watch->Read(&watched));
  EXPECT_EQ(watched.status(), HealthCheckResponse::SERVING);
  PlanningClient client(server.Channel());
  EXPECT_FALSE(client.MustCreate(SmallConfig(1)).empty());
  watch_context.TryCancel();
  EXPECT_EQ(server.Stop(), 0);
}

TEST(ShutdownTest, SigtermDrainsThenExitsAfterInFlightCallsFinish) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> started =
      ServerProcess::Start({"--drain-delay=1500ms", "--shutdown-grace=20s", "--metrics-port=-1"});
  ASSERT_TRUE(started.ok()) << started.status();
  ServerProcess& server = **started;
  PlanningClient client(server.Channel());
  const std::string name = client.MustCreate(SmallConfig(1));
  std::unique_ptr<Health::Stub> health = Health::NewStub(server.Channel());

  // A watcher sees SERVING now and NOT_SERVING once the drain begins.
  grpc::ClientContext watch_context;
  SetTimeout(&watch_context, kCallTimeout);
  HealthCheckRequest watch_request;
  auto watch = health->Watch(&watch_context, watch_request);
  HealthCheckResponse watched;
  ASSERT_TRUE(watch->Read(&watched));
  EXPECT_EQ(watched.status(), HealthCheckResponse::SERVING);

  // A plan in flight across the signal: it must finish and answer.
  v1::PlanRequest long_plan;
  long_plan.set_name(name);
  long_plan.set_max_iterations(10000000);
  long_plan.mutable_budget()->set_seconds(2);
  grpc::Status in_flight_status;
  v1::PlanResponse in_flight;
  absl::Notification plan_done;
  std::thread planner([&] {
    in_flight_status = client.Plan(long_plan, &in_flight);
    plan_done.Notify();
  });
  // Give the plan a moment to reach the server. Should the signal win the
  // race, the plan arrives during the drain delay and is served all the same.
  absl::SleepFor(absl::Milliseconds(200));
  server.Signal(SIGTERM);

  ASSERT_TRUE(watch->Read(&watched));
  EXPECT_EQ(watched.status(), HealthCheckResponse::NOT_SERVING);
  // During the drain delay the server still answers, with NOT_SERVING.
  EXPECT_EQ(CheckHealth(*health, ""), HealthCheckResponse::NOT_SERVING);
  EXPECT_EQ(CheckHealth(*health, "rbplan.v1.PlanningService"), HealthCheckResponse::NOT_SERVING);

  ASSERT_TRUE(plan_done.WaitForNotificationWithTimeout(kCallTimeout));
  planner.join();
  EXPECT_TRUE(in_flight_status.ok()) << in_flight_status.error_message();
  EXPECT_GT(in_flight.statistics().iterations(), 0);

  watch_context.TryCancel();
  watch->Finish();
  const std::optional<int> exit_code = server.WaitForExit(absl::Seconds(30));
  ASSERT_TRUE(exit_code.has_value()) << "server did not exit";
  EXPECT_EQ(*exit_code, 0);
}

}  // namespace
}  // namespace rbplan::testing
