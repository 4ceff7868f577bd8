// The server's paths through a store that fails (tests/support's
// FaultInjectingBackend around a real SQLite file): every injected fault
// gives the client the store's status, applies nothing by half, and leaves
// the session readable after; an update whose answer was lost is replayed on
// retry, never applied twice; a torn or corrupted value is DATA_LOSS naming
// the session, never a belief. Each belief is compared bit for bit with an
// undisturbed run of the same session on an in-memory store.

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>
#include <stdlib.h>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/quadrature/rule_cache.h"
#include "server/session_manager.h"
#include "server/store/durable_session_store.h"
#include "server/store/in_memory_session_store.h"
#include "server/store/session_snapshot_codec.h"
#include "server/store/sqlite_session_backend.h"
#include "tests/server/manager_test_util.h"
#include "tests/store/store_test_util.h"
#include "tests/support/fault_injecting_backend.h"
#include "tests/support/scoped_temp_directory.h"
#include "wire/config_conversion.h"

namespace rbplan::server {
namespace {

using google::protobuf::util::MessageDifferencer;
using rbplan::testing::FaultInjectingBackend;
using Fault = FaultInjectingBackend::Fault;
using Operation = FaultInjectingBackend::Operation;
using testing::Await;

constexpr char kName[] = "sessions/robot-1";

SessionLimits Limits() {
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::ZeroDuration();
  return limits;
}

std::unique_ptr<SessionManager> Manager(std::shared_ptr<SessionStore> store) {
  return std::make_unique<SessionManager>(Limits(), std::move(store),
                                          SessionManager::DefaultAgentFactory(), nullptr);
}

absl::StatusOr<v1::Session> Create(SessionManager& manager, const std::string& id = "robot-1") {
  v1::CreateSessionRequest request;
  request.set_session_id(id);
  *request.mutable_session_config() =
      testing::SmallConfig({v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCPOW});
  return Await<v1::Session>([&](Reply<v1::Session> reply) {
    manager.CreateSession(request, CallContext{}, std::move(reply));
  });
}

absl::StatusOr<v1::UpdateBeliefResponse> Update(SessionManager& manager, int64_t step, int action,
                                                const std::vector<double>& observation) {
  return Await<v1::UpdateBeliefResponse>([&](Reply<v1::UpdateBeliefResponse> reply) {
    manager.UpdateBelief(testing::UpdateRequest(kName, action, observation, step), CallContext{},
                         std::move(reply));
  });
}

absl::StatusOr<v1::Session> Get(SessionManager& manager) {
  v1::GetSessionRequest request;
  request.set_name(kName);
  return manager.GetSession(request);
}

absl::StatusOr<v1::PlanResponse> Plan(SessionManager& manager) {
  v1::PlanRequest request;
  request.set_name(kName);
  absl::StatusOr<v1::PlanResponse> plan =
      Await<v1::PlanResponse>([&](Reply<v1::PlanResponse> reply) {
        manager.Plan(request, CallContext{}, std::move(reply));
      });
  if (plan.ok()) {
    plan->mutable_statistics()->clear_elapsed();
    plan->mutable_statistics()->clear_effective_budget();
    plan->mutable_statistics()->clear_queue_wait();
  }
  return plan;
}

class FaultInjectionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    injector_ = OpenInjected();
    manager_ = Manager(store_);
    reference_ = Manager(std::make_shared<InMemorySessionStore>());
  }
  void TearDown() override {
    manager_.reset();
  }

  // A store on the test's SQLite file behind a fault injector (a replica of
  // its own: its own connection and decoded sessions).
  FaultInjectingBackend* OpenInjected() {
    SqliteOptions options;
    options.path = directory_.File("sessions.sqlite");
    absl::StatusOr<std::unique_ptr<SqliteSessionBackend>> engine =
        SqliteSessionBackend::Open(options);
    EXPECT_TRUE(engine.ok()) << engine.status();
    auto injector = std::make_unique<FaultInjectingBackend>(*std::move(engine));
    FaultInjectingBackend* raw = injector.get();
    store_ = std::make_shared<DurableSessionStore>(
        std::move(injector),
        SessionSnapshotCodec(Limits(),
                             DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>())));
    return raw;
  }

  // The session on both managers after `steps` undisturbed steps.
  void CreateAndStep(int steps) {
    ASSERT_TRUE(Create(*manager_).ok());
    ASSERT_TRUE(Create(*reference_).ok());
    for (int k = 0; k < steps; ++k) Step(k);
  }
  // Step k on both, undisturbed.
  void Step(int k) {
    const std::vector<double> z = world_.Step(k % 3);
    last_observation_ = z;
    ASSERT_TRUE(Update(*reference_, k, k % 3, z).ok());
    ASSERT_TRUE(Update(*manager_, k, k % 3, z).ok());
  }
  // The faulty store's session equals the undisturbed one: resource and plan.
  void ExpectSameAsReference() {
    absl::StatusOr<v1::Session> faulty = Get(*manager_);
    absl::StatusOr<v1::Session> reference = Get(*reference_);
    ASSERT_TRUE(faulty.ok()) << faulty.status();
    ASSERT_TRUE(reference.ok()) << reference.status();
    EXPECT_EQ(faulty->step(), reference->step());
    EXPECT_TRUE(MessageDifferencer::Equals(faulty->belief(), reference->belief()));
    absl::StatusOr<v1::PlanResponse> faulty_plan = Plan(*manager_);
    absl::StatusOr<v1::PlanResponse> reference_plan = Plan(*reference_);
    ASSERT_TRUE(faulty_plan.ok()) << faulty_plan.status();
    ASSERT_TRUE(reference_plan.ok()) << reference_plan.status();
    EXPECT_TRUE(MessageDifferencer::Equals(*faulty_plan, *reference_plan));
  }

  rbplan::testing::ScopedTempDirectory directory_{"rbplan-faults"};
  std::shared_ptr<SessionStore> store_;
  FaultInjectingBackend* injector_ = nullptr;
  std::unique_ptr<SessionManager> manager_;
  std::unique_ptr<SessionManager> reference_;
  testing::TrueWorld world_{AgentConfig()};
  std::vector<double> last_observation_;
};

TEST_F(FaultInjectionTest, ACreateThatFailsBeforeItIsStoredLeavesNothing) {
  injector_->Inject(Operation::kCreate, 1, Fault::kFailBefore);
  absl::StatusOr<v1::Session> created = Create(*manager_);
  EXPECT_EQ(created.status().code(), absl::StatusCode::kUnavailable) << created.status();
  EXPECT_EQ(Get(*manager_).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(manager_->session_count().value(), 0);
  // Its place and memory came back: the retry is served.
  ASSERT_TRUE(Create(*manager_).ok());
  ASSERT_TRUE(Create(*reference_).ok());
  EXPECT_EQ(injector_->faults_met(), 1);
  ExpectSameAsReference();
}

TEST_F(FaultInjectionTest, ACreateWhoseAnswerIsLostIsThereAndKeepsItsPlace) {
  // A memory budget of exactly one such session, so that whether the lost
  // create kept its reservation shows.
  SessionLimits one_session = Limits();
  absl::StatusOr<SessionSettings> settings = SessionSettingsFromProto(
      testing::SmallConfig({v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCPOW}), one_session,
      0);
  ASSERT_TRUE(settings.ok()) << settings.status();
  one_session.session_memory_budget_bytes = EstimatedAgentMemoryBytes(settings->agent);
  manager_ = std::make_unique<SessionManager>(one_session, store_,
                                              SessionManager::DefaultAgentFactory(), nullptr);
  injector_->Inject(Operation::kCreate, 1, Fault::kFailAfter);
  EXPECT_EQ(Create(*manager_).status().code(), absl::StatusCode::kUnavailable);
  // The store applied it: the session is there, a retry finds it taken...
  ASSERT_TRUE(Get(*manager_).ok());
  EXPECT_EQ(Create(*manager_).status().code(), absl::StatusCode::kAlreadyExists);
  // ...and it kept its memory: the budget is full.
  absl::StatusOr<v1::Session> another = Create(*manager_, "robot-2");
  EXPECT_EQ(another.status().code(), absl::StatusCode::kResourceExhausted) << another.status();
  ASSERT_TRUE(Create(*reference_).ok());
  ExpectSameAsReference();
}

TEST_F(FaultInjectionTest, AnUpdateThatFailsBeforeItIsAppliedChangesNothing) {
  CreateAndStep(2);
  const std::vector<double> z = world_.Step(2);
  injector_->Inject(Operation::kWrite, 1, Fault::kFailBefore);
  absl::StatusOr<v1::UpdateBeliefResponse> failed = Update(*manager_, 2, 2, z);
  EXPECT_EQ(failed.status().code(), absl::StatusCode::kUnavailable) << failed.status();
  EXPECT_EQ(Get(*manager_)->step(), 2);
  // The retry applies it once.
  ASSERT_TRUE(Update(*reference_, 2, 2, z).ok());
  absl::StatusOr<v1::UpdateBeliefResponse> retried = Update(*manager_, 2, 2, z);
  ASSERT_TRUE(retried.ok()) << retried.status();
  EXPECT_FALSE(retried->replayed());
  ExpectSameAsReference();
}

TEST_F(FaultInjectionTest, AnUpdateWhoseAnswerIsLostIsReplayedNotAppliedTwice) {
  CreateAndStep(2);
  const std::vector<double> z = world_.Step(2);
  injector_->Inject(Operation::kWrite, 1, Fault::kFailAfter);
  EXPECT_EQ(Update(*manager_, 2, 2, z).status().code(), absl::StatusCode::kUnavailable);
  // Applied: the session is at step 3, and the client's retry (the same
  // expected_step and observation) is answered as a replay.
  EXPECT_EQ(Get(*manager_)->step(), 3);
  absl::StatusOr<v1::UpdateBeliefResponse> reference = Update(*reference_, 2, 2, z);
  ASSERT_TRUE(reference.ok());
  absl::StatusOr<v1::UpdateBeliefResponse> retried = Update(*manager_, 2, 2, z);
  ASSERT_TRUE(retried.ok()) << retried.status();
  EXPECT_TRUE(retried->replayed());
  EXPECT_TRUE(MessageDifferencer::Equals(retried->belief(), reference->belief()));
  ExpectSameAsReference();
  Step(3);  // and the episode goes on as if nothing had happened
  ExpectSameAsReference();
}

TEST_F(FaultInjectionTest, ATornOrCorruptedValueIsDataLossNamingTheSessionNeverABelief) {
  for (const Fault fault : {Fault::kTear, Fault::kCorrupt}) {
    SCOPED_TRACE(fault == Fault::kTear ? "torn" : "corrupted");
    manager_.reset();
    std::filesystem::remove_all(directory_.path() / "sessions.sqlite");
    injector_ = OpenInjected();
    manager_ = Manager(store_);
    ASSERT_TRUE(Create(*manager_).ok());
    injector_->Inject(Operation::kWrite, 1, fault);
    // The engine reports success, so this process answers from what it
    // wrote; another replica (or this one restarted) reads the file.
    ASSERT_TRUE(Update(*manager_, 0, 0, world_.Step(0)).ok());
    manager_.reset();
    OpenInjected();
    manager_ = Manager(store_);
    absl::StatusOr<v1::Session> read = Get(*manager_);
    EXPECT_EQ(read.status().code(), absl::StatusCode::kDataLoss) << read.status();
    EXPECT_NE(read.status().message().find(kName), std::string::npos) << read.status();
    EXPECT_EQ(Plan(*manager_).status().code(), absl::StatusCode::kDataLoss);
    // The server goes on: the unusable session can be deleted.
    v1::DeleteSessionRequest remove;
    remove.set_name(kName);
    EXPECT_TRUE(manager_->DeleteSession(remove).ok());
    EXPECT_EQ(Get(*manager_).status().code(), absl::StatusCode::kNotFound);
  }
}

TEST_F(FaultInjectionTest, AFailedReadIsUnavailableAndTheSessionIsReadableAfter) {
  CreateAndStep(2);
  // A replica that has not decoded the session yet reads it from the file.
  // Its first read of the value fails (the scan of the store at start), then
  // the first version read of a call.
  manager_.reset();
  injector_ = OpenInjected();
  injector_->Inject(Operation::kRead, 1, Fault::kFailBefore);
  manager_ = Manager(store_);
  injector_->Inject(Operation::kVersion, 1, Fault::kFailBefore);
  EXPECT_EQ(Get(*manager_).status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(injector_->faults_met(), 2);
  ExpectSameAsReference();
  Step(2);
  ExpectSameAsReference();
}

TEST_F(FaultInjectionTest, ASlowStoreDelaysButChangesNothing) {
  CreateAndStep(1);
  injector_->Inject(Operation::kWrite, 1, Fault::kSlow);
  injector_->Inject(Operation::kVersion, 1, Fault::kSlow);
  Step(1);
  EXPECT_EQ(injector_->faults_met(), 2);
  ExpectSameAsReference();
}

TEST_F(FaultInjectionTest, ADeleteWhoseAnswerIsLostHasDeleted) {
  CreateAndStep(1);
  injector_->Inject(Operation::kDelete, 1, Fault::kFailAfter);
  v1::DeleteSessionRequest remove;
  remove.set_name(kName);
  EXPECT_EQ(manager_->DeleteSession(remove).code(), absl::StatusCode::kUnavailable);
  // Gone all the same: the retry finds nothing to delete.
  EXPECT_EQ(manager_->DeleteSession(remove).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(Get(*manager_).status().code(), absl::StatusCode::kNotFound);
}

TEST_F(FaultInjectionTest, AFailedListOrCountIsUnavailableAndChangesNothing) {
  CreateAndStep(1);
  v1::ListSessionsRequest list;
  injector_->Inject(Operation::kList, 1, Fault::kFailBefore);
  EXPECT_EQ(manager_->ListSessions(list).status().code(), absl::StatusCode::kUnavailable);
  absl::StatusOr<v1::ListSessionsResponse> listed = manager_->ListSessions(list);
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->sessions_size(), 1);
  EXPECT_EQ(listed->sessions(0).name(), kName);
  // A create checks the store's count first: refused with the store's
  // status, nothing built.
  injector_->Inject(Operation::kCount, 1, Fault::kFailBefore);
  EXPECT_EQ(Create(*manager_, "robot-2").status().code(), absl::StatusCode::kUnavailable);
  EXPECT_EQ(manager_->session_count().value(), 1);
  ASSERT_TRUE(Create(*manager_, "robot-2").ok());
  EXPECT_EQ(injector_->faults_met(), 2);
  ExpectSameAsReference();
}

}  // namespace
}  // namespace rbplan::server
