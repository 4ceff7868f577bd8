// The shutdown sequence (docs/OPERATIONS.md, "Shutdown"): on SIGTERM health
// reports NOT_SERVING through the drain delay while calls are still served,
// idle Run streams close at once, plans still running when the grace ends
// answer with their partial result (stop reason CANCELLED, status OK),
// queued calls answer UNAVAILABLE (retry elsewhere), and with the default timing the whole drain
// fits in a container runtime's 10 s stop timeout.

#include <gtest/gtest.h>
#include <signal.h>

#include <memory>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/match.h"
#include "absl/synchronization/notification.h"
#include "absl/time/clock.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "tests/integration/service_test_util.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using grpc::health::v1::Health;
using grpc::health::v1::HealthCheckRequest;
using grpc::health::v1::HealthCheckResponse;
using RunStream = grpc::ClientReaderWriter<v1::RunRequest, v1::RunResponse>;

std::unique_ptr<ServerProcess> MustStart(std::vector<std::string> flags,
                                         bool server_default_drain = false) {
  ServerProcess::Options options;
  options.flags = std::move(flags);
  options.flags.push_back("--metrics-port=-1");
  options.server_default_drain = server_default_drain;
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(options);
  EXPECT_TRUE(server.ok()) << server.status();
  return server.ok() ? *std::move(server) : nullptr;
}

HealthCheckResponse::ServingStatus HealthStatus(ServerProcess& server) {
  grpc::ClientContext context;
  SetTimeout(&context, absl::Seconds(5));
  HealthCheckResponse response;
  const grpc::Status status =
      Health::NewStub(server.Channel())->Check(&context, HealthCheckRequest(), &response);
  return status.ok() ? response.status() : HealthCheckResponse::UNKNOWN;
}

// A plan that would search for `budget` (no iteration cap), answered on a
// thread.
class PlanInFlight {
 public:
  PlanInFlight(PlanningClient& client, const std::string& session, absl::Duration budget) {
    v1::PlanRequest request;
    request.set_name(session);
    *request.mutable_budget() = DurationProto(budget);
    // No iteration cap: the budget (or the shutdown) ends it.
    request.set_max_iterations(0);
    thread_ = std::thread([this, &client, request] {
      status_ = client.Plan(request, &response_);
      answered_at_ = absl::Now();
      done_.Notify();
    });
  }
  ~PlanInFlight() {
    if (thread_.joinable()) thread_.join();
  }
  bool Wait(absl::Duration timeout) {
    const bool done = done_.WaitForNotificationWithTimeout(timeout);
    if (done) thread_.join();
    return done;
  }
  const grpc::Status& status() const { return status_; }
  const v1::PlanResponse& response() const { return response_; }
  absl::Time answered_at() const { return answered_at_; }

  static google::protobuf::Duration DurationProto(absl::Duration d) {
    google::protobuf::Duration proto;
    proto.set_seconds(absl::ToInt64Seconds(d));
    proto.set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(d % absl::Seconds(1))));
    return proto;
  }

 private:
  std::thread thread_;
  grpc::Status status_;
  v1::PlanResponse response_;
  absl::Time answered_at_;
  absl::Notification done_;
};

// A Run stream that has created its session and read the first answer.
struct OpenStream {
  grpc::ClientContext context;
  std::unique_ptr<RunStream> stream;
  v1::RunResponse first;
};

std::unique_ptr<OpenStream> MustOpenStream(PlanningClient& client) {
  auto open = std::make_unique<OpenStream>();
  SetTimeout(&open->context, kCallTimeout);
  open->stream = client.stub().Run(&open->context);
  v1::RunRequest start;
  *start.mutable_start()->mutable_create()->mutable_session_config() = SmallConfig(3);
  start.mutable_start()->set_max_iterations(10);
  EXPECT_TRUE(open->stream->Write(start));
  EXPECT_TRUE(open->stream->Read(&open->first));
  return open;
}

// Waits for a plan to be running: the server's answer to another call on an
// idle worker would otherwise race the signal.
void LetItStart() { absl::SleepFor(absl::Milliseconds(300)); }

// The server exits 0 within `bound` of `signalled`; returns when it did.
absl::Duration ExpectCleanExitWithin(ServerProcess& server, absl::Time signalled,
                                     absl::Duration bound) {
  const std::optional<int> exit_code = server.WaitForExit(absl::Seconds(30));
  const absl::Duration exited = absl::Now() - signalled;
  EXPECT_TRUE(exit_code.has_value()) << "the server did not exit";
  EXPECT_EQ(exit_code.value_or(-1), 0);
  EXPECT_LT(exited, bound);
  return exited;
}

// A plan the shutdown cut off answers OK with what it found.
void ExpectPartialResult(const PlanInFlight& plan) {
  EXPECT_TRUE(plan.status().ok()) << plan.status().error_code() << " "
                                  << plan.status().error_message();
  EXPECT_EQ(plan.response().statistics().stop_reason(), v1::PLAN_STOP_REASON_CANCELLED);
  EXPECT_GT(plan.response().statistics().iterations(), 0);
}

TEST(ShutdownTest, HealthIsNotServingThroughTheDrainDelayWhileCallsAreServed) {
  std::unique_ptr<ServerProcess> server =
      MustStart({"--drain-delay=2s", "--shutdown-grace=1s"});
  ASSERT_NE(server, nullptr);
  PlanningClient client(server->Channel());
  ASSERT_EQ(HealthStatus(*server), HealthCheckResponse::SERVING);
  const absl::Time signalled = absl::Now();
  server->Signal(SIGTERM);
  absl::SleepFor(absl::Milliseconds(200));
  // Within the drain delay: NOT_SERVING, and new calls still succeed.
  for (int i = 0; i < 5; ++i) {
    EXPECT_EQ(HealthStatus(*server), HealthCheckResponse::NOT_SERVING);
    v1::Session session;
    EXPECT_TRUE(client.Create(SmallConfig(1), &session).ok());
    absl::SleepFor(absl::Milliseconds(200));
  }
  EXPECT_LT(absl::Now() - signalled, absl::Seconds(2));
  EXPECT_GE(ExpectCleanExitWithin(*server, signalled, absl::Seconds(4)), absl::Seconds(2));
}

TEST(ShutdownTest, AnIdleRunStreamIsClosedAtOnceAndDoesNotDelayTheExit) {
  std::unique_ptr<ServerProcess> server =
      MustStart({"--drain-delay=1s", "--shutdown-grace=20s"});
  ASSERT_NE(server, nullptr);
  PlanningClient client(server->Channel());
  std::unique_ptr<OpenStream> open = MustOpenStream(client);
  const absl::Time signalled = absl::Now();
  server->Signal(SIGTERM);
  // Closed when the drain starts, not when it ends.
  v1::RunResponse more;
  EXPECT_FALSE(open->stream->Read(&more));
  const grpc::Status ended = open->stream->Finish();
  EXPECT_LT(absl::Now() - signalled, absl::Milliseconds(900));
  EXPECT_EQ(ended.error_code(), grpc::StatusCode::UNAVAILABLE) << ended.error_message();
  EXPECT_TRUE(absl::StrContains(ended.error_message(), "shutting down")) << ended.error_message();
  // A stream opened during the drain is closed as soon as it waits too.
  {
    grpc::ClientContext context;
    SetTimeout(&context, kCallTimeout);
    auto late = client.stub().Run(&context);
    EXPECT_FALSE(late->Read(&more));
    EXPECT_EQ(late->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  }
  // The drain delay and no more: the stream held nothing up (the grace is
  // 20 s).
  ExpectCleanExitWithin(*server, signalled, absl::Seconds(3));
}

TEST(ShutdownTest, APlanRunningAtTheGraceAnswersWithItsPartialResult) {
  std::unique_ptr<ServerProcess> server =
      MustStart({"--drain-delay=0", "--shutdown-grace=1s", "--max-budget=60s"});
  ASSERT_NE(server, nullptr);
  PlanningClient client(server->Channel());
  const std::string name = client.MustCreate(SmallConfig(1));
  PlanInFlight plan(client, name, absl::Seconds(30));
  LetItStart();
  const absl::Time signalled = absl::Now();
  server->Signal(SIGTERM);
  ASSERT_TRUE(plan.Wait(absl::Seconds(20)));
  ExpectPartialResult(plan);
  // At the grace, not before and not much after.
  EXPECT_GE(plan.answered_at() - signalled, absl::Milliseconds(900));
  EXPECT_LT(plan.answered_at() - signalled, absl::Seconds(3));
  ExpectCleanExitWithin(*server, signalled, absl::Seconds(4));
}

// Not CANCELLED: the client did not give up, the server dropped the call,
// and UNAVAILABLE is what clients and load balancers retry elsewhere.
TEST(ShutdownTest, QueuedCallsAnswerUnavailableAtTheGrace) {
  // One worker: the second session's plan waits behind the first's.
  std::unique_ptr<ServerProcess> server =
      MustStart({"--drain-delay=0", "--shutdown-grace=1s", "--workers=1"});
  ASSERT_NE(server, nullptr);
  PlanningClient client(server->Channel());
  const std::string running = client.MustCreate(SmallConfig(1));
  const std::string queued = client.MustCreate(SmallConfig(2));
  PlanInFlight first(client, running, absl::Seconds(8));
  LetItStart();
  PlanInFlight second(client, queued, absl::Seconds(1));
  absl::SleepFor(absl::Milliseconds(200));
  server->Signal(SIGTERM);
  const absl::Time signalled = absl::Now();
  ASSERT_TRUE(first.Wait(absl::Seconds(20)));
  ASSERT_TRUE(second.Wait(absl::Seconds(20)));
  ExpectPartialResult(first);
  EXPECT_EQ(second.status().error_code(), grpc::StatusCode::UNAVAILABLE)
      << second.status().error_code() << " " << second.status().error_message();
  EXPECT_NE(second.status().error_message().find("the server is shutting down"),
            std::string::npos)
      << second.status().error_message();
  ExpectCleanExitWithin(*server, signalled, absl::Seconds(4));
}

TEST(ShutdownTest, AStreamStepRunningAtTheGraceIsAnsweredThenTheStreamCloses) {
  std::unique_ptr<ServerProcess> server =
      MustStart({"--drain-delay=0", "--shutdown-grace=1s", "--max-budget=60s"});
  ASSERT_NE(server, nullptr);
  PlanningClient client(server->Channel());
  std::unique_ptr<OpenStream> open = MustOpenStream(client);
  v1::RunRequest step;
  step.mutable_step()->set_action(open->first.plan().action());
  for (int i = 0; i < 4; ++i) {
    step.mutable_step()->add_observation(10);
    step.mutable_step()->add_observation(0);
  }
  step.mutable_step()->set_expected_step(0);
  *step.mutable_step()->mutable_budget() = PlanInFlight::DurationProto(absl::Seconds(30));
  step.mutable_step()->set_max_iterations(0);
  ASSERT_TRUE(open->stream->Write(step));
  LetItStart();
  const absl::Time signalled = absl::Now();
  server->Signal(SIGTERM);
  v1::RunResponse answer;
  ASSERT_TRUE(open->stream->Read(&answer));
  EXPECT_EQ(answer.update().step(), 1);
  EXPECT_EQ(answer.plan().statistics().stop_reason(), v1::PLAN_STOP_REASON_CANCELLED);
  EXPECT_GE(absl::Now() - signalled, absl::Milliseconds(900));
  EXPECT_FALSE(open->stream->Read(&answer));
  EXPECT_EQ(open->stream->Finish().error_code(), grpc::StatusCode::UNAVAILABLE);
  ExpectCleanExitWithin(*server, signalled, absl::Seconds(4));
}

TEST(ShutdownTest, WithTheDefaultTimingTheDrainFitsInTenSeconds) {
  // Defaults: 3 s drain delay, 5 s grace. A plan that would run 9.5 s and an
  // idle stream must not stretch it.
  std::unique_ptr<ServerProcess> server = MustStart({}, /*server_default_drain=*/true);
  ASSERT_NE(server, nullptr);
  PlanningClient client(server->Channel());
  std::unique_ptr<OpenStream> open = MustOpenStream(client);
  const std::string name = client.MustCreate(SmallConfig(1));
  PlanInFlight plan(client, name, absl::Milliseconds(9500));
  LetItStart();
  const absl::Time signalled = absl::Now();
  server->Signal(SIGTERM);
  absl::SleepFor(absl::Milliseconds(500));
  EXPECT_EQ(HealthStatus(*server), HealthCheckResponse::NOT_SERVING);
  absl::SleepFor(absl::Seconds(2));
  // Still draining (and answering) near the end of the delay.
  EXPECT_EQ(HealthStatus(*server), HealthCheckResponse::NOT_SERVING);
  ASSERT_TRUE(plan.Wait(absl::Seconds(30)));
  ExpectPartialResult(plan);
  const absl::Duration answered = plan.answered_at() - signalled;
  EXPECT_GE(answered, absl::Seconds(7));
  EXPECT_LT(answered, absl::Seconds(9));
  const absl::Duration exited = ExpectCleanExitWithin(*server, signalled, absl::Seconds(10));
  std::cerr << "default shutdown: plan answered after " << answered << ", exit after " << exited
            << "\n";
  open->context.TryCancel();
  open->stream->Finish();
}

TEST(ShutdownTest, ASecondSignalCutsTheDrainAndTheGraceShort) {
  std::unique_ptr<ServerProcess> server =
      MustStart({"--drain-delay=20s", "--shutdown-grace=20s", "--max-budget=60s"});
  ASSERT_NE(server, nullptr);
  PlanningClient client(server->Channel());
  const std::string name = client.MustCreate(SmallConfig(1));
  PlanInFlight plan(client, name, absl::Seconds(30));
  LetItStart();
  const absl::Time signalled = absl::Now();
  server->Signal(SIGTERM);
  absl::SleepFor(absl::Milliseconds(500));
  server->Signal(SIGTERM);
  ASSERT_TRUE(plan.Wait(absl::Seconds(30)));
  ExpectPartialResult(plan);
  ExpectCleanExitWithin(*server, signalled, absl::Seconds(3));
}

}  // namespace
}  // namespace rbplan::testing
