// The SQLite store (issue 13, item 2) on real database files: versioned
// compare-and-set, two servers on one file racing for a step (exactly one
// applies it), decoding only what another writer changed, refusals that name
// the file; and a server restarted on the file resuming every session bit
// for bit as the uninterrupted one (for both filters and every planner),
// answering a retried last update from the store, and refusing a damaged
// value with DATA_LOSS while changing nothing.

#include <gtest/gtest.h>
#include <sqlite3.h>
#include <unistd.h>

#include <google/protobuf/util/message_differencer.h>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "server/store/in_memory_session_store.h"
#include "server/session_manager.h"
#include "server/store/durable_session_store.h"
#include "server/store/session_store_factory.h"
#include "server/store/redis_session_backend.h"
#include "server/store/sqlite_session_backend.h"
#include "tests/server/manager_test_util.h"
#include "tests/support/redis_process.h"
#include "tests/support/scoped_temp_directory.h"
#include "tests/store/store_test_util.h"

namespace rbplan::server {
namespace {

using google::protobuf::util::MessageDifferencer;
using testing::Await;

// A fresh folder per test, removed after it.
class TempDir : public rbplan::testing::ScopedTempDirectory {
 public:
  TempDir() : ScopedTempDirectory("rbplan-store") {}
};

std::unique_ptr<SqliteSessionBackend> OpenSqlite(const std::string& path) {
  SqliteOptions options;
  options.path = path;
  absl::StatusOr<std::unique_ptr<SqliteSessionBackend>> backend =
      SqliteSessionBackend::Open(options);
  EXPECT_TRUE(backend.ok()) << backend.status();
  return backend.ok() ? *std::move(backend) : nullptr;
}

// ---- the backend ------------------------------------------------------------

TEST(SqliteSessionBackendTest, VersionedWritesAreCompareAndSet) {
  TempDir dir;
  std::unique_ptr<SqliteSessionBackend> db = OpenSqlite(dir.File("s.db"));
  ASSERT_NE(db, nullptr);
  const std::string value("a\0b", 3);  // binary, with a NUL
  ASSERT_TRUE(db->Create("sessions/a", value).ok());
  EXPECT_EQ(db->Create("sessions/a", "x").code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(db->Version("sessions/a").value_or(-1), 1);
  EXPECT_EQ(db->Read("sessions/a")->bytes, value);

  EXPECT_EQ(db->Write("sessions/a", "v2", 1).value_or(-1), 2);
  absl::StatusOr<int64_t> stale = db->Write("sessions/a", "stale", 1);
  EXPECT_EQ(stale.status().code(), absl::StatusCode::kAborted);
  EXPECT_NE(stale.status().message().find("at version 2, expected 1"), std::string::npos);
  EXPECT_EQ(db->Read("sessions/a")->bytes, "v2");
  EXPECT_EQ(db->Read("sessions/a")->version, 2);

  ASSERT_TRUE(db->Delete("sessions/a").ok());
  EXPECT_EQ(db->Delete("sessions/a").code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(db->Version("sessions/a").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(db->Write("sessions/a", "v3", 2).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(db->Count().value_or(-1), 0);
}

TEST(SqliteSessionBackendTest, ListPagesInNameOrderAndCounts) {
  TempDir dir;
  std::unique_ptr<SqliteSessionBackend> db = OpenSqlite(dir.File("s.db"));
  ASSERT_NE(db, nullptr);
  for (const char* name : {"sessions/c", "sessions/a", "sessions/e", "sessions/b", "sessions/d"}) {
    ASSERT_TRUE(db->Create(name, name).ok());
  }
  EXPECT_EQ(db->Count().value_or(-1), 5);
  absl::StatusOr<NamePage> first = db->List(2, "");
  ASSERT_TRUE(first.ok());
  EXPECT_EQ(first->names, (std::vector<std::string>{"sessions/a", "sessions/b"}));
  EXPECT_TRUE(first->more);
  absl::StatusOr<NamePage> last = db->List(2, "sessions/d");
  EXPECT_EQ(last->names, std::vector<std::string>{"sessions/e"});
  EXPECT_FALSE(last->more);
  absl::StatusOr<NamePage> exact = db->List(5, "");
  EXPECT_EQ(exact->names.size(), 5u);
  EXPECT_FALSE(exact->more);
}

TEST(SqliteSessionBackendTest, WhatIsWrittenSurvivesReopening) {
  TempDir dir;
  {
    std::unique_ptr<SqliteSessionBackend> db = OpenSqlite(dir.File("s.db"));
    ASSERT_TRUE(db->Create("sessions/a", "one").ok());
    ASSERT_TRUE(db->Write("sessions/a", "two", 1).ok());
  }
  std::unique_ptr<SqliteSessionBackend> reopened = OpenSqlite(dir.File("s.db"));
  EXPECT_EQ(reopened->Read("sessions/a")->bytes, "two");
  EXPECT_EQ(reopened->Read("sessions/a")->version, 2);
}

// Two servers on one file (two connections), eight writers each, all at the
// same version: exactly one write lands, and every other is ABORTED.
TEST(SqliteSessionBackendTest, RacingWritersOnOneFileApplyExactlyOne) {
  TempDir dir;
  std::unique_ptr<SqliteSessionBackend> first = OpenSqlite(dir.File("s.db"));
  std::unique_ptr<SqliteSessionBackend> second = OpenSqlite(dir.File("s.db"));
  ASSERT_TRUE(first->Create("sessions/a", "v1").ok());
  for (int round = 0; round < 20; ++round) {
    const int64_t version = first->Version("sessions/a").value();
    std::atomic<int> applied{0};
    std::atomic<int> aborted{0};
    std::vector<std::thread> writers;
    for (int w = 0; w < 16; ++w) {
      SqliteSessionBackend* db = (w % 2 == 0 ? first : second).get();
      writers.emplace_back([&, db, w] {
        absl::StatusOr<int64_t> written =
            db->Write("sessions/a", "writer " + std::to_string(w), version);
        if (written.ok()) {
          ++applied;
        } else if (absl::IsAborted(written.status())) {
          ++aborted;
        } else {
          ADD_FAILURE() << written.status();
        }
      });
    }
    for (std::thread& writer : writers) writer.join();
    EXPECT_EQ(applied.load(), 1) << "round " << round;
    EXPECT_EQ(aborted.load(), 15) << "round " << round;
    EXPECT_EQ(second->Version("sessions/a").value(), version + 1);
  }
}

TEST(SqliteSessionBackendTest, AFileThatCannotBeOpenedIsUnavailableNamingIt) {
  TempDir dir;
  SqliteOptions options;
  options.path = dir.File("missing-folder/s.db");
  absl::StatusOr<std::unique_ptr<SqliteSessionBackend>> opened =
      SqliteSessionBackend::Open(options);
  ASSERT_EQ(opened.status().code(), absl::StatusCode::kUnavailable);
  EXPECT_NE(opened.status().message().find(options.path), std::string::npos) << opened.status();

  // A file that is not a database.
  options.path = dir.File("text.db");
  std::ofstream(options.path) << "this is not an SQLite database, only text long enough to tell\n";
  opened = SqliteSessionBackend::Open(options);
  ASSERT_FALSE(opened.ok());
  EXPECT_EQ(opened.status().code(), absl::StatusCode::kUnavailable) << opened.status();
  EXPECT_NE(opened.status().message().find("text.db"), std::string::npos) << opened.status();
}

// ---- the --store flag -------------------------------------------------------

TEST(StoreSpecTest, ParsesEachFormAndRefusesOthersNamingTheFlag) {
  const auto parse = [](const std::string& store) {
    StoreOptions options;
    options.store = store;
    return ParseStoreSpec(options, absl::Minutes(3));
  };
  EXPECT_TRUE(std::holds_alternative<MemoryStoreSpec>(*parse("memory")));
  EXPECT_EQ(std::get<SqliteOptions>(*parse("sqlite:/var/lib/rbplan/s.db")).path,
            "/var/lib/rbplan/s.db");
  const RedisOptions redis = std::get<RedisOptions>(*parse("redis://10.0.0.7:6380/2"));
  EXPECT_EQ(redis.host, "10.0.0.7");
  EXPECT_EQ(redis.port, 6380);
  EXPECT_EQ(redis.database, 2);
  EXPECT_EQ(redis.idle_ttl, absl::Minutes(3));
  const RedisOptions defaults = std::get<RedisOptions>(*parse("redis://cache"));
  EXPECT_EQ(defaults.port, 6379);
  EXPECT_EQ(defaults.database, 0);
  const RedisOptions v6 = std::get<RedisOptions>(*parse("redis://[::1]:7000"));
  EXPECT_EQ(v6.host, "::1");
  EXPECT_EQ(v6.port, 7000);
  for (const char* bad : {"", "disk", "sqlite:", "redis://", "redis://h:0", "redis://h:x",
                          "redis://h:6379/-1", "redis://[::1", "redis://[::1]6379"}) {
    absl::StatusOr<StoreSpec> spec = parse(bad);
    ASSERT_FALSE(spec.ok()) << bad;
    EXPECT_EQ(spec.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_EQ(spec.status().message().rfind("--store: ", 0), 0u) << spec.status();
  }
}

// ---- sessions through the manager -------------------------------------------

SessionLimits Limits() {
  SessionLimits limits;
  limits.workers = 1;
  return limits;
}

std::shared_ptr<SessionStore> SqliteStore(const std::string& path) {
  StoreOptions options;
  options.store = "sqlite:" + path;
  absl::StatusOr<std::shared_ptr<SessionStore>> store =
      OpenSessionStore(options, Limits(), Limits().session_idle_ttl, DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>()));
  EXPECT_TRUE(store.ok()) << store.status();
  return store.ok() ? *store : nullptr;
}

std::unique_ptr<SessionManager> Manager(std::shared_ptr<SessionStore> store) {
  return std::make_unique<SessionManager>(Limits(), std::move(store),
                                          SessionManager::DefaultAgentFactory(), nullptr);
}

absl::StatusOr<v1::Session> Create(SessionManager& manager, const v1::SessionConfig& config) {
  v1::CreateSessionRequest request;
  request.set_session_id("robot-1");
  *request.mutable_session_config() = config;
  return Await<v1::Session>([&](Reply<v1::Session> reply) {
    manager.CreateSession(request, CallContext{}, std::move(reply));
  });
}

absl::StatusOr<v1::UpdateBeliefResponse> Update(SessionManager& manager, int64_t step, int action,
                                                const std::vector<double>& observation) {
  return Await<v1::UpdateBeliefResponse>([&](Reply<v1::UpdateBeliefResponse> reply) {
    manager.UpdateBelief(testing::UpdateRequest("sessions/robot-1", action, observation, step),
                         CallContext{}, std::move(reply));
  });
}

// A plan with the session's iteration cap; the timings cleared, since they
// are the one thing allowed to differ.
absl::StatusOr<v1::PlanResponse> Plan(SessionManager& manager) {
  v1::PlanRequest request;
  request.set_name("sessions/robot-1");
  absl::StatusOr<v1::PlanResponse> plan = Await<v1::PlanResponse>(
      [&](Reply<v1::PlanResponse> reply) { manager.Plan(request, CallContext{}, std::move(reply)); });
  if (plan.ok()) {
    plan->mutable_statistics()->clear_elapsed();
    plan->mutable_statistics()->clear_effective_budget();
    plan->mutable_statistics()->clear_queue_wait();
  }
  return plan;
}

// One session driven on two servers, one in memory and never stopped, one on
// SQLite that is stopped (its manager and store destroyed, as a killed
// process loses them) after 4 steps and started again on the same file.
class RestartTest : public ::testing::TestWithParam<testing::FilterAndPlanner> {};

TEST_P(RestartTest, ARestartedServerResumesBitForBit) {
  TempDir dir;
  const v1::SessionConfig config = testing::SmallConfig(GetParam());
  std::unique_ptr<SessionManager> reference = Manager(std::make_shared<InMemorySessionStore>());
  std::unique_ptr<SessionManager> durable = Manager(SqliteStore(dir.File("sessions.db")));
  ASSERT_TRUE(Create(*reference, config).ok());
  ASSERT_TRUE(Create(*durable, config).ok());
  testing::TrueWorld world(SessionSettingsFromProto(config, Limits(), 0)->agent);

  int64_t step = 0;
  std::vector<double> last_observation;
  int last_action = 0;
  const auto drive = [&](int steps) {
    for (int t = 0; t < steps; ++t, ++step) {
      absl::StatusOr<v1::PlanResponse> a = Plan(*reference);
      absl::StatusOr<v1::PlanResponse> b = Plan(*durable);
      ASSERT_TRUE(a.ok() && b.ok()) << a.status() << b.status();
      EXPECT_TRUE(MessageDifferencer::Equals(*a, *b)) << "plan at step " << step;
      last_action = a->action();
      last_observation = world.Step(last_action);
      absl::StatusOr<v1::UpdateBeliefResponse> x =
          Update(*reference, step, last_action, last_observation);
      absl::StatusOr<v1::UpdateBeliefResponse> y =
          Update(*durable, step, last_action, last_observation);
      ASSERT_TRUE(x.ok() && y.ok()) << x.status() << y.status();
      EXPECT_TRUE(MessageDifferencer::Equals(*x, *y)) << "update at step " << step;
    }
  };
  drive(4);
  const absl::StatusOr<v1::Session> before = durable->GetSession([] {
    v1::GetSessionRequest request;
    request.set_name("sessions/robot-1");
    return request;
  }());
  ASSERT_TRUE(before.ok());

  durable.reset();  // the process is gone: nothing of it but the file
  durable = Manager(SqliteStore(dir.File("sessions.db")));
  v1::GetSessionRequest get;
  get.set_name("sessions/robot-1");
  const absl::StatusOr<v1::Session> after = durable->GetSession(get);
  ASSERT_TRUE(after.ok()) << after.status();
  EXPECT_TRUE(MessageDifferencer::Equals(*before, *after));

  // The client did not hear the last answer and sends it again: answered
  // from the store, not applied twice.
  absl::StatusOr<v1::UpdateBeliefResponse> replay =
      Update(*durable, step - 1, last_action, last_observation);
  ASSERT_TRUE(replay.ok()) << replay.status();
  EXPECT_TRUE(replay->replayed());
  EXPECT_EQ(replay->step(), step);

  drive(4);
}

INSTANTIATE_TEST_SUITE_P(EveryFilterAndPlanner, RestartTest,
                         ::testing::ValuesIn(testing::EveryFilterAndPlanner()),
                         testing::CaseTestName);

// Two replicas on one file: each decodes a session again only when the other
// wrote it since, and sees the other's step.
TEST(DurableSessionStoreTest, AReplicaDecodesOnlyWhatAnotherWrote) {
  TempDir dir;
  auto one = std::make_shared<DurableSessionStore>(
      OpenSqlite(dir.File("s.db")),
      SessionSnapshotCodec(Limits(), DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>())));
  auto two = std::make_shared<DurableSessionStore>(
      OpenSqlite(dir.File("s.db")),
      SessionSnapshotCodec(Limits(), DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>())));
  std::unique_ptr<SessionManager> first = Manager(one);
  std::unique_ptr<SessionManager> second = Manager(two);
  const v1::SessionConfig config =
      testing::SmallConfig({v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCPOW});
  ASSERT_TRUE(Create(*first, config).ok());
  testing::TrueWorld world(SessionSettingsFromProto(config, Limits(), 0)->agent);
  ASSERT_TRUE(Update(*first, 0, 0, world.Step(0)).ok());
  ASSERT_TRUE(Plan(*first).ok());
  EXPECT_EQ(one->decodes(), 0);  // its own writes are kept as they are

  ASSERT_TRUE(Update(*second, 1, 1, world.Step(1)).ok());
  const int64_t second_decodes = two->decodes();
  EXPECT_EQ(second_decodes, 1);
  ASSERT_TRUE(Plan(*second).ok());
  EXPECT_EQ(two->decodes(), second_decodes);

  // Back on the first: it sees step 2 (the second's) and goes on from it.
  absl::StatusOr<v1::UpdateBeliefResponse> stale = Update(*first, 1, 1, world.Step(1));
  EXPECT_EQ(stale.status().code(), absl::StatusCode::kFailedPrecondition) << stale.status();
  EXPECT_TRUE(Update(*first, 2, 2, world.Step(2)).ok());
  EXPECT_EQ(one->decodes(), 1);
}

std::shared_ptr<SessionStore> RedisStore(const rbplan::testing::RedisProcess& redis) {
  StoreOptions options;
  options.store = absl::StrCat("redis://127.0.0.1:", redis.port(), "/0");
  absl::StatusOr<std::shared_ptr<SessionStore>> store =
      OpenSessionStore(options, Limits(), Limits().session_idle_ttl,
                       DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>()));
  EXPECT_TRUE(store.ok()) << store.status();
  return store.ok() ? *store : nullptr;
}

// A Redis failover can lose an acknowledged write: the promoted replica
// never had it, and the next write, by another server, takes the lost one's
// version with other bytes. The server that wrote the lost one must not
// take its decoded copy for the stored value because the versions agree.
TEST(DurableSessionStoreTest, AWriteAFailoverLostIsNotServedFromTheDecodedCopy) {
  absl::StatusOr<std::unique_ptr<rbplan::testing::RedisProcess>> redis = rbplan::testing::RedisProcess::Start();
  ASSERT_TRUE(redis.ok()) << redis.status();
  std::shared_ptr<SessionStore> one = RedisStore(**redis);
  std::shared_ptr<SessionStore> two = RedisStore(**redis);
  ASSERT_TRUE(one != nullptr && two != nullptr);
  std::unique_ptr<SessionManager> first = Manager(one);
  std::unique_ptr<SessionManager> second = Manager(two);
  const v1::SessionConfig config =
      testing::SmallConfig({v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCPOW});
  ASSERT_TRUE(Create(*first, config).ok());
  RedisOptions raw_options;
  raw_options.host = "127.0.0.1";
  raw_options.port = (*redis)->port();
  absl::StatusOr<std::unique_ptr<RedisSessionBackend>> raw = RedisSessionBackend::Connect(raw_options);
  ASSERT_TRUE(raw.ok()) << raw.status();
  const std::string name = "sessions/robot-1";
  const absl::StatusOr<VersionedBytes> created = (*raw)->Read(name);
  const absl::StatusOr<ValueStamp> created_stamp = (*raw)->Stamp(name);
  ASSERT_TRUE(created.ok() && created_stamp.ok() && created_stamp->checksum.has_value());

  testing::TrueWorld world(SessionSettingsFromProto(config, Limits(), 0)->agent);
  const std::vector<double> observation = world.Step(0);
  ASSERT_TRUE(Update(*first, 0, 0, observation).ok());  // version 2, lost below
  // The failover: the store is back at version 1.
  ASSERT_TRUE((*redis)
                  ->Command({"HSET", "rbplan:session:" + name, "version", "1", "value",
                             created->bytes, "checksum", absl::StrCat(*created_stamp->checksum)})
                  .ok());
  // The client retries on the second server, which applies another step:
  // version 2 again, other bytes.
  ASSERT_TRUE(Update(*second, 0, 1, observation).ok());

  v1::GetSessionRequest get;
  get.set_name(name);
  const absl::StatusOr<v1::Session> seen_by_first = first->GetSession(get);
  const absl::StatusOr<v1::Session> seen_by_second = second->GetSession(get);
  ASSERT_TRUE(seen_by_first.ok() && seen_by_second.ok());
  EXPECT_TRUE(MessageDifferencer::Equals(*seen_by_first, *seen_by_second))
      << "first: " << seen_by_first->belief().DebugString()
      << "\nsecond: " << seen_by_second->belief().DebugString();
  EXPECT_EQ(std::dynamic_pointer_cast<DurableSessionStore>(one)->decodes(), 1);
}

// A replica started on a store that holds sessions counts them (memory
// budget, idle TTL) and lists them from a parse of their values: it decodes
// no belief until a session is used, so that a start costs a store read,
// not a rebuild of every agent.
TEST(DurableSessionStoreTest, AStartedReplicaDecodesNoBeliefUntilASessionIsUsed) {
  TempDir dir;
  const v1::SessionConfig config =
      testing::SmallConfig({v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCPOW});
  SessionLimits limits = Limits();
  {
    std::unique_ptr<SessionManager> writer = Manager(SqliteStore(dir.File("s.db")));
    for (const char* id : {"robot-1", "robot-2", "robot-3"}) {
      v1::CreateSessionRequest request;
      request.set_session_id(id);
      *request.mutable_session_config() = config;
      ASSERT_TRUE(Await<v1::Session>([&](Reply<v1::Session> reply) {
                    writer->CreateSession(request, CallContext{}, std::move(reply));
                  }).ok());
    }
    // Three sessions on one map and a half: their field once, their own
    // bytes each.
    const AgentMemoryEstimate memory =
        EstimateAgentMemory(SessionSettingsFromProto(config, limits, 0)->agent);
    limits.session_memory_budget_bytes =
        memory.table_bytes + 3 * memory.own_bytes + memory.own_bytes / 2;
  }
  std::shared_ptr<SessionStore> store = SqliteStore(dir.File("s.db"));
  auto* durable = dynamic_cast<DurableSessionStore*>(store.get());
  ASSERT_NE(durable, nullptr);
  SessionManager manager(limits, store, SessionManager::DefaultAgentFactory(), nullptr);
  EXPECT_EQ(durable->decodes(), 0);
  EXPECT_EQ(durable->cached_sessions(), 0);

  absl::StatusOr<v1::ListSessionsResponse> listed =
      manager.ListSessions(v1::ListSessionsRequest(), Principal());
  ASSERT_TRUE(listed.ok()) << listed.status();
  ASSERT_EQ(listed->sessions_size(), 3);
  EXPECT_EQ(listed->sessions(1).name(), "sessions/robot-2");
  EXPECT_EQ(durable->decodes(), 0);

  // The three stored ones fill the budget: a fourth is refused.
  v1::CreateSessionRequest fourth;
  fourth.set_session_id("robot-4");
  *fourth.mutable_session_config() = config;
  const absl::StatusOr<v1::Session> refused = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager.CreateSession(fourth, CallContext{}, std::move(reply)); });
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted) << refused.status();

  v1::GetSessionRequest get;
  get.set_name("sessions/robot-2");
  const absl::StatusOr<v1::Session> used = manager.GetSession(get, Principal());
  ASSERT_TRUE(used.ok()) << used.status();
  EXPECT_TRUE(MessageDifferencer::Equals(*used, listed->sessions(1)));
  EXPECT_EQ(durable->decodes(), 1);
}

// The decoded cache is bounded in stored bytes: the least recently used
// session is dropped (and counted), the one in use stays, and a dropped
// session is decoded again, whole, at its next use.
TEST(DurableSessionStoreTest, TheDecodedCacheKeepsItsBoundDroppingTheLeastRecentlyUsed) {
  TempDir dir;
  const v1::SessionConfig config =
      testing::SmallConfig({v1::FILTER_KIND_RBPF, v1::PLANNER_ALGORITHM_RB_POMCPOW});
  const auto create = [&](SessionManager& manager, const std::string& id) {
    v1::CreateSessionRequest request;
    request.set_session_id(id);
    *request.mutable_session_config() = config;
    return Await<v1::Session>([&](Reply<v1::Session> reply) {
      manager.CreateSession(request, CallContext{}, std::move(reply));
    });
  };
  // What the first session holds (its own bytes and its map's field) and
  // what a second on the same map adds (its own: the field is shared), from
  // an unbounded store, against the estimate they are counted by.
  int64_t first_session = 0;
  int64_t next_session = 0;
  {
    auto unbounded = std::make_shared<DurableSessionStore>(
        OpenSqlite(dir.File("size.db")),
        SessionSnapshotCodec(Limits(),
                             DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>())));
    std::unique_ptr<SessionManager> manager = Manager(unbounded);
    ASSERT_TRUE(create(*manager, "robot-a").ok());
    first_session = unbounded->cached_bytes();
    ASSERT_TRUE(create(*manager, "robot-b").ok());
    next_session = unbounded->cached_bytes() - first_session;
  }
  const AgentMemoryEstimate estimate =
      EstimateAgentMemory(SessionSettingsFromProto(config, Limits(), 0)->agent);
  ASSERT_GT(estimate.table_bytes, 0);  // the small config's map has obstacles
  EXPECT_EQ(first_session, estimate.own_bytes + estimate.table_bytes);
  EXPECT_EQ(next_session, estimate.own_bytes);
  int evictions = 0;
  int64_t reported = -1;
  DurableStoreObserver observer;
  observer.on_cache_eviction = [&] { ++evictions; };
  observer.on_cache_bytes = [&](int64_t bytes) { reported = bytes; };
  // Room for two sessions on the map and a half.
  const int64_t bound = first_session + next_session * 3 / 2;
  auto store = std::make_shared<DurableSessionStore>(
      OpenSqlite(dir.File("s.db")),
      SessionSnapshotCodec(Limits(), DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>())),
      observer, bound);
  std::unique_ptr<SessionManager> manager = Manager(store);
  for (const char* id : {"robot-a", "robot-b", "robot-c", "robot-d"}) {
    ASSERT_TRUE(create(*manager, id).ok()) << id;
    EXPECT_LE(store->cached_bytes(), bound) << id;
    EXPECT_EQ(reported, store->cached_bytes());
  }
  EXPECT_EQ(store->cached_sessions(), 2);
  EXPECT_EQ(evictions, 2);
  // robot-a and robot-b were dropped: reading one decodes it again from the
  // file, whole, and it works; robot-c (least recent now) makes room.
  const int64_t decodes_before = store->decodes();
  absl::StatusOr<VersionedRecord> again = store->Get("sessions/robot-a");
  ASSERT_TRUE(again.ok()) << again.status();
  EXPECT_EQ(again->record->resource.name(), "sessions/robot-a");
  EXPECT_EQ(store->decodes(), decodes_before + 1);
  EXPECT_EQ(evictions, 3);
  // The one just used is held: a second Get decodes nothing.
  ASSERT_TRUE(store->Get("sessions/robot-a").ok());
  EXPECT_EQ(store->decodes(), decodes_before + 1);
  ASSERT_TRUE(store->Get("sessions/robot-d").ok());
  EXPECT_EQ(store->decodes(), decodes_before + 1);
}

// A damaged value: DATA_LOSS on every call that needs it, the bytes left as
// they were, and the other sessions served.
TEST(DurableSessionStoreTest, ADamagedValueIsDataLossAndChangesNothing) {
  TempDir dir;
  const std::string path = dir.File("s.db");
  {
    std::unique_ptr<SessionManager> manager = Manager(SqliteStore(path));
    const v1::SessionConfig config =
        testing::SmallConfig({v1::FILTER_KIND_SIRPF, v1::PLANNER_ALGORITHM_POMCPOW});
    ASSERT_TRUE(Create(*manager, config).ok());
    v1::CreateSessionRequest other;
    other.set_session_id("robot-2");
    *other.mutable_session_config() = config;
    ASSERT_TRUE(Await<v1::Session>([&](Reply<v1::Session> reply) {
                  manager->CreateSession(other, CallContext{}, std::move(reply));
                }).ok());
  }
  // Cut robot-1's value in half behind the server's back.
  std::string damaged;
  {
    sqlite3* db = nullptr;
    ASSERT_EQ(sqlite3_open(path.c_str(), &db), SQLITE_OK);
    ASSERT_EQ(sqlite3_exec(db,
                           "UPDATE rbplan_sessions SET value = substr(value, 1, length(value) / 2) "
                           "WHERE name = 'sessions/robot-1'",
                           nullptr, nullptr, nullptr),
              SQLITE_OK);
    sqlite3_close(db);
    damaged = OpenSqlite(path)->Read("sessions/robot-1")->bytes;
  }
  std::unique_ptr<SessionManager> manager = Manager(SqliteStore(path));
  v1::GetSessionRequest get;
  get.set_name("sessions/robot-1");
  absl::StatusOr<v1::Session> session = manager->GetSession(get);
  ASSERT_EQ(session.status().code(), absl::StatusCode::kDataLoss) << session.status();
  EXPECT_NE(session.status().message().find("stored session is not usable"), std::string::npos)
      << session.status();
  absl::StatusOr<v1::UpdateBeliefResponse> update = Update(*manager, 0, 0, {1, 2, 3, 4, 5, 6, 7, 8});
  EXPECT_EQ(update.status().code(), absl::StatusCode::kDataLoss) << update.status();
  EXPECT_EQ(Plan(*manager).status().code(), absl::StatusCode::kDataLoss);
  EXPECT_EQ(OpenSqlite(path)->Read("sessions/robot-1")->bytes, damaged);
  EXPECT_EQ(OpenSqlite(path)->Read("sessions/robot-1")->version, 1);
  get.set_name("sessions/robot-2");
  EXPECT_TRUE(manager->GetSession(get).ok());
}

}  // namespace
}  // namespace rbplan::server
