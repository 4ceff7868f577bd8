// The C++ client library against a live rbplan-server (a child process on a
// free loopback port): every RPC, the status mapping, deadlines and the Run
// stream (and a search-and-rescue session's landmark_observation); and
// against a server of its own that it freezes (SIGSTOP): the Run stream's
// per-step watchdog and keepalive.

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <memory>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "client/rbplan_client.h"
#include "tests/clients/localization_observation.h"
#include "tests/support/server_process.h"

namespace rbplan::client {
namespace {

using ::rbplan::client_tests::CanonicalObservation;
using ::rbplan::testing::ServerProcess;
using ::rbplan::testing::SuiteServer;
using ::testing::HasSubstr;
using ::testing::StartsWith;

constexpr double kPi = 3.14159265358979323846;
constexpr int kParticles = 50;

// The observation of the initial belief's mean pose.
std::vector<double> StartObservation() { return CanonicalObservation(-10.0, -10.0, kPi / 4); }

class ClientLibraryTest : public ::testing::Test {
 protected:
  // One server for the suite: starting one per test would only add seconds.
  static void SetUpTestSuite() { server_.Start({"--metrics-port=-1"}); }
  static void TearDownTestSuite() { server_.Stop(); }

  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr) << "the server did not start";
    ClientOptions options;
    options.target = server_->address();
    options.default_deadline = absl::Seconds(20);
    absl::StatusOr<std::unique_ptr<PlanningClient>> client = PlanningClient::Connect(options);
    ASSERT_TRUE(client.ok()) << client.status();
    client_ = *std::move(client);
    ASSERT_TRUE(client_->WaitForReady(absl::Seconds(10)).ok());
  }

  // A small seeded session, deleted by the test.
  rbplan::v1::Session NewSession(uint64_t seed = 7) {
    SessionSettings settings;
    settings.particles = kParticles;
    settings.iterations = 20;
    settings.seed = seed;
    absl::StatusOr<rbplan::v1::SessionConfig> config = MakeSessionConfig(settings);
    EXPECT_TRUE(config.ok()) << config.status();
    absl::StatusOr<rbplan::v1::Session> session = client_->CreateSession(*config);
    EXPECT_TRUE(session.ok()) << session.status();
    return session.ok() ? *session : rbplan::v1::Session();
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
};

SuiteServer ClientLibraryTest::server_;

TEST_F(ClientLibraryTest, HealthIsServing) {
  absl::StatusOr<grpc::health::v1::HealthCheckResponse::ServingStatus> status =
      client_->CheckHealth();
  ASSERT_TRUE(status.ok()) << status.status();
  EXPECT_EQ(*status, grpc::health::v1::HealthCheckResponse::SERVING);
}

TEST_F(ClientLibraryTest, CreateGetListDelete) {
  const rbplan::v1::Session session = NewSession(/*seed=*/11);
  EXPECT_THAT(session.name(), StartsWith("sessions/"));
  EXPECT_EQ(session.step(), 0);
  EXPECT_EQ(session.config().seed(), 11u);
  EXPECT_EQ(session.config().filter().particles(), kParticles);
  EXPECT_EQ(session.config().planner().max_iterations(), 20);
  EXPECT_EQ(session.actions_size(), 6);
  EXPECT_EQ(session.observation_dim(), 8);

  // The bare id works as well as the full name.
  absl::StatusOr<rbplan::v1::Session> got = client_->GetSession(SessionId(session.name()));
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->name(), session.name());
  EXPECT_EQ(got->belief().particles(), kParticles);

  absl::StatusOr<std::vector<rbplan::v1::Session>> all = client_->ListAllSessions();
  ASSERT_TRUE(all.ok()) << all.status();
  EXPECT_TRUE(std::any_of(all->begin(), all->end(), [&](const rbplan::v1::Session& listed) {
    return listed.name() == session.name();
  }));

  ASSERT_TRUE(client_->DeleteSession(session.name()).ok());
  absl::StatusOr<rbplan::v1::Session> gone = client_->GetSession(session.name());
  EXPECT_TRUE(absl::IsNotFound(gone.status())) << gone.status();
  EXPECT_FALSE(gone.status().message().empty());
}

// ListModels through the library: the served models in name order, and the
// listed localization model is what a session of the canonical problem is.
TEST_F(ClientLibraryTest, ListModelsListsTheServedModelsInNameOrder) {
  absl::StatusOr<rbplan::v1::ListModelsResponse> listed = client_->ListModels();
  ASSERT_TRUE(listed.ok()) << listed.status();
  std::vector<std::string> names;
  for (const rbplan::v1::ModelDescription& model : listed->models()) names.push_back(model.name());
  EXPECT_EQ(names, (std::vector<std::string>{"localization", "search_rescue"}));
  ASSERT_FALSE(listed->models().empty());
  const rbplan::v1::ModelDescription& localization = listed->models(0);
  EXPECT_EQ(localization.scenario_field(), "localization");
  const rbplan::v1::Session session = NewSession();
  EXPECT_EQ(localization.observation_dim(), session.observation_dim());
  ASSERT_EQ(localization.action_names_size(), session.actions_size());
  for (int i = 0; i < session.actions_size(); ++i) {
    EXPECT_EQ(localization.action_names(i), session.actions(i).name());
  }
  EXPECT_TRUE(client_->DeleteSession(session.name()).ok());
}

TEST_F(ClientLibraryTest, ChosenIdAndAlreadyExists) {
  const std::string id = absl::StrCat("client-test-", getpid());
  absl::StatusOr<rbplan::v1::Session> first = client_->CreateSession(DefaultSessionConfig(), id);
  ASSERT_TRUE(first.ok()) << first.status();
  EXPECT_EQ(first->name(), SessionName(id));
  absl::StatusOr<rbplan::v1::Session> second = client_->CreateSession(DefaultSessionConfig(), id);
  EXPECT_EQ(second.status().code(), absl::StatusCode::kAlreadyExists) << second.status();
  EXPECT_TRUE(client_->DeleteSession(id).ok());
}

TEST_F(ClientLibraryTest, InvalidConfigIsInvalidArgument) {
  rbplan::v1::SessionConfig config = DefaultSessionConfig();
  config.mutable_filter()->set_particles(-5);  // bypasses SessionSettings::Validate
  absl::StatusOr<rbplan::v1::Session> session = client_->CreateSession(config);
  EXPECT_TRUE(absl::IsInvalidArgument(session.status())) << session.status();
}

TEST_F(ClientLibraryTest, PlanThenUpdateWithRetryAndStepChecks) {
  const rbplan::v1::Session session = NewSession();
  PlanOptions plan_options;
  plan_options.max_iterations = 10;
  plan_options.budget = absl::Seconds(2);
  absl::StatusOr<rbplan::v1::PlanResponse> plan = client_->Plan(session.name(), plan_options);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_GE(plan->action(), 0);
  EXPECT_LT(plan->action(), session.actions_size());
  EXPECT_EQ(plan->action_parameters_size(), 2);
  EXPECT_EQ(plan->step(), 0);
  EXPECT_LE(plan->statistics().iterations(), 10);
  EXPECT_GT(plan->statistics().iterations(), 0);

  const std::vector<double> observation = StartObservation();
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update =
      client_->UpdateBelief(session.name(), plan->action(), observation, /*expected_step=*/0);
  ASSERT_TRUE(update.ok()) << update.status();
  EXPECT_EQ(update->step(), 1);
  EXPECT_FALSE(update->replayed());
  EXPECT_EQ(update->belief().particles(), kParticles);

  // The same update again is a retry: answered, not applied twice.
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> retry =
      client_->UpdateBelief(session.name(), plan->action(), observation, 0);
  ASSERT_TRUE(retry.ok()) << retry.status();
  EXPECT_TRUE(retry->replayed());
  EXPECT_EQ(retry->step(), 1);

  // A step the session is not at is refused, and changes nothing.
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> stale =
      client_->UpdateBelief(session.name(), plan->action(), observation, 5);
  EXPECT_EQ(stale.status().code(), absl::StatusCode::kFailedPrecondition) << stale.status();

  // So is an observation of the wrong length.
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> short_observation =
      client_->UpdateBelief(session.name(), 0, std::vector<double>{1.0, 2.0}, 1);
  EXPECT_TRUE(absl::IsInvalidArgument(short_observation.status())) << short_observation.status();

  absl::StatusOr<rbplan::v1::Session> after = client_->GetSession(session.name());
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_EQ(after->step(), 1);
  EXPECT_TRUE(client_->DeleteSession(session.name()).ok());
}

TEST_F(ClientLibraryTest, LandmarkObservationUpdatesASearchRescueSession) {
  // The default four rooms; the first, at (4, 3), is 5 m from the start
  // pose (0, 0, 0) and within the 6 m sensing range.
  rbplan::v1::SessionConfig config;
  config.mutable_search_rescue();
  config.mutable_filter()->set_particles(kParticles);
  config.set_seed(3);
  absl::StatusOr<rbplan::v1::Session> session = client_->CreateSession(config);
  ASSERT_TRUE(session.ok()) << session.status();
  ASSERT_EQ(session->belief().landmarks_size(), 4);
  const double prior_xx = session->belief().landmarks(0).covariance(0);

  rbplan::v1::LandmarkObservation observation;
  rbplan::v1::LandmarkObservation::Reading* reading = observation.add_readings();
  reading->set_landmark(0);
  reading->set_range(5.0);
  reading->set_bearing(std::atan2(3.0, 4.0));
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update =
      client_->UpdateBelief(session->name(), /*action=*/0, observation, /*expected_step=*/0);
  ASSERT_TRUE(update.ok()) << update.status();
  EXPECT_EQ(update->step(), 1);
  ASSERT_EQ(update->belief().landmarks_size(), 4);
  EXPECT_LT(update->belief().landmarks(0).covariance(0), prior_xx / 2);  // the room was read

  // An empty observation (nothing read) is sent as one, and taken.
  update = client_->UpdateBelief(session->name(), 0, rbplan::v1::LandmarkObservation(), 1);
  ASSERT_TRUE(update.ok()) << update.status();
  EXPECT_EQ(update->step(), 2);

  // A landmark the map does not have: refused, naming the reading.
  reading->set_landmark(9);
  update = client_->UpdateBelief(session->name(), 0, observation, 2);
  EXPECT_TRUE(absl::IsInvalidArgument(update.status())) << update.status();
  EXPECT_THAT(std::string(update.status().message()),
              ::testing::HasSubstr("landmark_observation.readings[0].landmark"));
  EXPECT_TRUE(client_->DeleteSession(session->name()).ok());
}

TEST_F(ClientLibraryTest, BeliefHasNormalizedParticles) {
  const rbplan::v1::Session session = NewSession();
  absl::StatusOr<rbplan::v1::Belief> belief = client_->GetBelief(session.name());
  ASSERT_TRUE(belief.ok()) << belief.status();
  EXPECT_EQ(belief->name(), absl::StrCat(session.name(), "/belief"));
  ASSERT_EQ(belief->particles_size(), kParticles);
  double total = 0.0;
  for (const rbplan::v1::Particle& particle : belief->particles()) {
    total += particle.weight();
    EXPECT_EQ(particle.sampled_size(), 1);     // θ
    EXPECT_EQ(particle.mean_size(), 2);        // (ξ, η)
    EXPECT_EQ(particle.covariance_size(), 4);  // 2×2, row-major
  }
  EXPECT_NEAR(total, 1.0, 1e-9);
  EXPECT_TRUE(client_->DeleteSession(session.name()).ok());
}

TEST_F(ClientLibraryTest, UnknownSessionIsNotFoundEverywhere) {
  const std::string name = "sessions/0123456789abcdef0123456789abcdef";
  EXPECT_TRUE(absl::IsNotFound(client_->GetSession(name).status()));
  EXPECT_TRUE(absl::IsNotFound(client_->GetBelief(name).status()));
  EXPECT_TRUE(absl::IsNotFound(client_->Plan(name).status()));
  EXPECT_TRUE(absl::IsNotFound(client_->DeleteSession(name)));
  EXPECT_TRUE(absl::IsNotFound(client_->UpdateBelief(name, 0, StartObservation(), 0).status()));
}

TEST_F(ClientLibraryTest, ExpiredDeadlineIsDeadlineExceeded) {
  const rbplan::v1::Session session = NewSession();
  CallOptions call;
  // Already past: gRPC rounds deadlines up to the millisecond, so a tiny
  // positive one could still see a fast answer, and the server shortens a
  // plan's budget to fit a short deadline rather than overrunning it.
  call.deadline = -absl::Seconds(1);
  absl::StatusOr<rbplan::v1::PlanResponse> plan = client_->Plan(session.name(), {}, call);
  EXPECT_TRUE(absl::IsDeadlineExceeded(plan.status())) << plan.status();
  EXPECT_TRUE(client_->DeleteSession(session.name()).ok());
}

TEST_F(ClientLibraryTest, RunStreamPlaysStepsAndDeletesOnClose) {
  rbplan::v1::RunStart start;
  SessionSettings settings;
  settings.particles = kParticles;
  settings.seed = 3;
  absl::StatusOr<rbplan::v1::SessionConfig> config = MakeSessionConfig(settings);
  ASSERT_TRUE(config.ok());
  *start.mutable_create()->mutable_session_config() = *config;
  start.set_max_iterations(10);
  start.set_delete_on_close(true);

  absl::StatusOr<std::unique_ptr<RunStream>> stream = client_->StartRun(start);
  ASSERT_TRUE(stream.ok()) << stream.status();
  RunStream& run = **stream;
  const std::string name = run.session().name();
  EXPECT_THAT(name, StartsWith("sessions/"));
  EXPECT_EQ(run.step(), 0);
  EXPECT_EQ(run.first_plan().action_parameters_size(), 2);

  int action = run.first_plan().action();
  RunStepOptions step_options;
  step_options.max_iterations = 10;
  for (int k = 1; k <= 3; ++k) {
    absl::StatusOr<rbplan::v1::RunResponse> response =
        run.Step(action, StartObservation(), step_options);
    ASSERT_TRUE(response.ok()) << "step " << k << ": " << response.status();
    EXPECT_EQ(response->update().step(), k);
    EXPECT_EQ(run.step(), k);
    EXPECT_EQ(response->plan().step(), k);
    action = response->plan().action();
  }
  EXPECT_TRUE(run.Finish().ok());
  EXPECT_TRUE(run.finished());

  // delete_on_close: the session goes with the stream (give the server a
  // moment, the deletion may trail the stream's status).
  absl::Status status;
  for (int attempt = 0; attempt < 50; ++attempt) {
    status = client_->GetSession(name).status();
    if (absl::IsNotFound(status)) break;
    absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_TRUE(absl::IsNotFound(status)) << status;
}

TEST_F(ClientLibraryTest, RunStreamReportsAStepMismatch) {
  const rbplan::v1::Session session = NewSession();
  rbplan::v1::RunStart start;
  start.set_name(session.name());
  start.set_max_iterations(5);
  absl::StatusOr<std::unique_ptr<RunStream>> stream = client_->StartRun(start);
  ASSERT_TRUE(stream.ok()) << stream.status();
  rbplan::v1::RunStep step;
  step.set_action(0);
  for (double value : StartObservation()) step.add_observation(value);
  step.set_expected_step(42);
  absl::StatusOr<rbplan::v1::RunResponse> response = (*stream)->Step(step);
  EXPECT_FALSE(response.ok());
  EXPECT_EQ(response.status().code(), absl::StatusCode::kFailedPrecondition) << response.status();
  EXPECT_TRUE((*stream)->finished());
  // Once failed, the stream keeps answering with the same status.
  EXPECT_EQ((*stream)->Step(0, StartObservation()).status(), response.status());
  stream->reset();
  EXPECT_TRUE(client_->DeleteSession(session.name()).ok());
}

// Against a server of its own, which the tests freeze with SIGSTOP (and
// always thaw again).
class FrozenServerTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<ServerProcess>> server =
        ServerProcess::Start({"--metrics-port=-1"});
    ASSERT_TRUE(server.ok()) << server.status();
    server_ = *std::move(server);
  }
  void TearDown() override {
    if (server_ == nullptr) return;
    server_->Signal(SIGCONT);
    server_->Stop();
  }

  std::unique_ptr<PlanningClient> Connect(ClientOptions options) {
    options.target = server_->address();
    absl::StatusOr<std::unique_ptr<PlanningClient>> client = PlanningClient::Connect(options);
    EXPECT_TRUE(client.ok()) << client.status();
    return client.ok() ? *std::move(client) : nullptr;
  }

  // SIGSTOP now, SIGCONT when the guard goes. kill() returns before every
  // thread of the server has stopped (one may still answer a call for a
  // moment), so the guard waits until /proc shows them all stopped.
  struct Frozen {
    explicit Frozen(ServerProcess* frozen) : server(frozen) {
      server->Signal(SIGSTOP);
      WaitUntilServerStopped();
    }
    ~Frozen() { server->Signal(SIGCONT); }
    ServerProcess* server;
  };

  // Every thread of this test's rbplan-server children in state T, or 5 s.
  static void WaitUntilServerStopped() {
    const absl::Time deadline = absl::Now() + absl::Seconds(5);
    while (absl::Now() < deadline) {
      bool all_stopped = true;
      for (const auto& process : std::filesystem::directory_iterator("/proc")) {
        const std::string name = process.path().filename().string();
        if (name.empty() || name.find_first_not_of("0123456789") != std::string::npos) continue;
        const std::string stat = ReadFile(process.path() / "stat");
        // "pid (comm) state ppid ...": comm may hold spaces, so split at ')'.
        const size_t close = stat.rfind(')');
        if (close == std::string::npos || stat.find("(rbplan-server)") == std::string::npos) {
          continue;
        }
        std::istringstream rest(stat.substr(close + 1));
        char state = 0;
        pid_t parent = 0;
        rest >> state >> parent;
        if (parent != getpid() || state == 'Z') continue;
        std::error_code error;
        for (const auto& task :
             std::filesystem::directory_iterator(process.path() / "task", error)) {
          const std::string task_stat = ReadFile(task.path() / "stat");
          const size_t task_close = task_stat.rfind(')');
          if (task_close == std::string::npos || task_close + 2 >= task_stat.size()) continue;
          if (task_stat[task_close + 2] != 'T') all_stopped = false;
        }
      }
      if (all_stopped) return;
      absl::SleepFor(absl::Milliseconds(5));
    }
  }

  static std::string ReadFile(const std::filesystem::path& path) {
    std::ifstream file(path);
    return std::string(std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>());
  }

  std::unique_ptr<ServerProcess> server_;
};

TEST_F(FrozenServerTest, RunStepWatchdogCancelsTheStreamAndTheStepCanBeResent) {
  ClientOptions options;
  options.default_step_deadline = absl::Seconds(1);
  std::unique_ptr<PlanningClient> client = Connect(options);
  ASSERT_NE(client, nullptr);
  SessionSettings settings;
  settings.particles = kParticles;
  settings.seed = 9;
  absl::StatusOr<rbplan::v1::SessionConfig> config = MakeSessionConfig(settings);
  ASSERT_TRUE(config.ok());
  rbplan::v1::RunStart start;
  *start.mutable_create()->mutable_session_config() = *config;
  start.set_max_iterations(10);
  absl::StatusOr<std::unique_ptr<RunStream>> stream = client->StartRun(start);
  ASSERT_TRUE(stream.ok()) << stream.status();
  const std::string name = (*stream)->session().name();
  RunStepOptions step_options;
  step_options.max_iterations = 10;
  absl::StatusOr<rbplan::v1::RunResponse> first =
      (*stream)->Step((*stream)->first_plan().action(), StartObservation(), step_options);
  ASSERT_TRUE(first.ok()) << first.status();
  const int action = first->plan().action();

  {
    Frozen frozen(server_.get());
    const absl::Time began = absl::Now();
    absl::StatusOr<rbplan::v1::RunResponse> lost =
        (*stream)->Step(action, StartObservation(), step_options);
    const absl::Duration waited = absl::Now() - began;
    EXPECT_TRUE(absl::IsDeadlineExceeded(lost.status())) << lost.status();
    EXPECT_THAT(lost.status().message(), HasSubstr("step 2 (expected_step 1)"));
    EXPECT_THAT(lost.status().message(), HasSubstr("no answer within 1s"));
    EXPECT_GE(waited, absl::Milliseconds(900));
    EXPECT_LT(waited, absl::Seconds(3)) << "the step deadline is 1 s";
    EXPECT_TRUE((*stream)->finished());
  }
  stream->reset();

  // The server is back: the same step with the same expected_step on a new
  // stream. The cancelled stream may hold the session until the server has
  // seen the cancellation.
  std::unique_ptr<RunStream> resumed;
  for (int attempt = 0; attempt < 100 && resumed == nullptr; ++attempt) {
    rbplan::v1::RunStart attach;
    attach.set_name(name);
    attach.set_max_iterations(1);
    absl::StatusOr<std::unique_ptr<RunStream>> opened = client->StartRun(attach);
    if (opened.ok()) {
      resumed = *std::move(opened);
    } else {
      ASSERT_EQ(opened.status().code(), absl::StatusCode::kFailedPrecondition) << opened.status();
      absl::SleepFor(absl::Milliseconds(100));
    }
  }
  ASSERT_NE(resumed, nullptr);
  const int64_t at = resumed->session().step();
  ASSERT_TRUE(at == 1 || at == 2) << at;
  rbplan::v1::RunStep again;
  again.set_action(action);
  for (double value : StartObservation()) again.add_observation(value);
  again.set_expected_step(1);
  again.set_max_iterations(10);
  absl::StatusOr<rbplan::v1::RunResponse> answer = resumed->Step(again);
  ASSERT_TRUE(answer.ok()) << answer.status();
  EXPECT_EQ(answer->update().step(), 2);
  // Applied before the freeze cut the answer off: replayed, not applied twice.
  EXPECT_EQ(answer->update().replayed(), at == 2);
  EXPECT_TRUE(resumed->Finish().ok());
  EXPECT_TRUE(client->DeleteSession(name).ok());
}

TEST_F(FrozenServerTest, FinishWaitsAtMostTheStepDeadline) {
  ClientOptions options;
  options.default_step_deadline = absl::Seconds(1);
  std::unique_ptr<PlanningClient> client = Connect(options);
  ASSERT_NE(client, nullptr);
  rbplan::v1::RunStart start;
  *start.mutable_create()->mutable_session_config() = DefaultSessionConfig();
  start.set_max_iterations(5);
  start.set_delete_on_close(true);
  absl::StatusOr<std::unique_ptr<RunStream>> stream = client->StartRun(start);
  ASSERT_TRUE(stream.ok()) << stream.status();
  Frozen frozen(server_.get());
  const absl::Time began = absl::Now();
  const absl::Status finished = (*stream)->Finish();
  EXPECT_TRUE(absl::IsDeadlineExceeded(finished)) << finished;
  EXPECT_LT(absl::Now() - began, absl::Seconds(3));
}

TEST_F(FrozenServerTest, KeepaliveFailsACallToAFrozenServerLongBeforeItsDeadline) {
  ClientOptions options;
  options.default_deadline = absl::Seconds(60);
  options.keepalive.time = absl::Seconds(1);
  options.keepalive.timeout = absl::Seconds(1);
  std::unique_ptr<PlanningClient> client = Connect(options);
  ASSERT_NE(client, nullptr);
  absl::StatusOr<rbplan::v1::Session> session = client->CreateSession(DefaultSessionConfig());
  ASSERT_TRUE(session.ok()) << session.status();
  {
    Frozen frozen(server_.get());
    const absl::Time began = absl::Now();
    absl::StatusOr<rbplan::v1::Session> got = client->GetSession(session->name());
    const absl::Duration waited = absl::Now() - began;
    EXPECT_EQ(got.status().code(), absl::StatusCode::kUnavailable)
        << got.status() << " after " << waited;
    // About keepalive time + timeout (2 s), far below the 60 s deadline.
    EXPECT_LT(waited, absl::Seconds(15)) << waited;
  }
  // Cleaned up on a client with the default keepalive: this one's 1 s
  // timeout is too short for a server catching up after the freeze on a
  // busy machine.
  std::unique_ptr<PlanningClient> cleaner = Connect(ClientOptions{});
  ASSERT_NE(cleaner, nullptr);
  CallOptions reconnect;
  reconnect.wait_for_ready = true;
  const absl::Status deleted = cleaner->DeleteSession(session->name(), reconnect);
  EXPECT_TRUE(deleted.ok()) << deleted;
}

// Not against the suite's server: a port nobody listens on.
TEST(ClientLibraryNoServerTest, UnreachableServerIsUnavailable) {
  // Bind a free port, then close it, so that a connect is refused.
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(bind(fd, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  socklen_t length = sizeof address;
  ASSERT_EQ(getsockname(fd, reinterpret_cast<sockaddr*>(&address), &length), 0);
  const int port = ntohs(address.sin_port);
  close(fd);

  ClientOptions options;
  options.target = absl::StrCat("127.0.0.1:", port);
  options.default_deadline = absl::Seconds(5);
  absl::StatusOr<std::unique_ptr<PlanningClient>> client = PlanningClient::Connect(options);
  ASSERT_TRUE(client.ok());
  absl::StatusOr<rbplan::v1::Session> session = (*client)->GetSession("sessions/abcd");
  EXPECT_EQ(session.status().code(), absl::StatusCode::kUnavailable) << session.status();
  EXPECT_TRUE((*client)->WaitForReady(absl::Milliseconds(200)).code() ==
              absl::StatusCode::kDeadlineExceeded);
}

}  // namespace
}  // namespace rbplan::client
