// --max-sessions counts the store's sessions, not a process's: replicas on
// one store (two session managers, each with its own connection, as two
// rbplan-server processes have) refuse the (max + 1)-th session together,
// and concurrent creates through both never pass the limit. Against a real
// redis-server and a real SQLite file.

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/quadrature/rule_cache.h"
#include "server/session_manager.h"
#include "server/store/redis_session_backend.h"
#include "server/store/session_snapshot_codec.h"
#include "server/store/session_store_factory.h"
#include "tests/server/manager_test_util.h"
#include "tests/support/redis_process.h"

namespace rbplan::server {
namespace {

using testing::Await;

constexpr int kMaxSessions = 3;

SessionLimits Limits() {
  SessionLimits limits;
  limits.workers = 1;
  limits.max_sessions = kMaxSessions;
  limits.session_idle_ttl = absl::ZeroDuration();
  return limits;
}

std::shared_ptr<SessionStore> Open(const std::string& spec) {
  StoreOptions options;
  options.store = spec;
  absl::StatusOr<std::shared_ptr<SessionStore>> store =
      OpenSessionStore(options, Limits(), Limits().session_idle_ttl,
                       DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>()));
  EXPECT_TRUE(store.ok()) << store.status();
  return store.ok() ? *store : nullptr;
}

std::unique_ptr<SessionManager> Replica(const std::string& spec) {
  return std::make_unique<SessionManager>(Limits(), Open(spec),
                                          SessionManager::DefaultAgentFactory(), nullptr);
}

absl::Status Create(SessionManager& replica, const std::string& id) {
  v1::CreateSessionRequest request;
  request.set_session_id(id);
  request.mutable_session_config()->mutable_filter()->set_particles(4);
  return Await<v1::Session>([&](Reply<v1::Session> reply) {
           replica.CreateSession(request, CallContext{}, std::move(reply));
         })
      .status();
}

absl::Status Delete(SessionManager& replica, const std::string& id) {
  v1::DeleteSessionRequest request;
  request.set_name("sessions/" + id);
  return replica.DeleteSession(request);
}

void ExpectFull(const absl::Status& status) {
  EXPECT_EQ(status.code(), absl::StatusCode::kResourceExhausted) << status;
  EXPECT_NE(status.message().find(absl::StrCat("maximum of ", kMaxSessions, " sessions")),
            std::string::npos)
      << status;
  EXPECT_NE(status.message().find("--max-sessions"), std::string::npos) << status;
}

// Both replicas see one count: the places taken through either are gone for
// both, and one freed through either is free for both.
void ReplicasShareOneCount(const std::string& spec) {
  std::unique_ptr<SessionManager> a = Replica(spec);
  std::unique_ptr<SessionManager> b = Replica(spec);
  ASSERT_EQ(Create(*a, "robot-one"), absl::OkStatus());
  ASSERT_EQ(Create(*b, "robot-two"), absl::OkStatus());
  ASSERT_EQ(Create(*a, "robot-three"), absl::OkStatus());
  ExpectFull(Create(*a, "robot-four"));
  ExpectFull(Create(*b, "robot-four"));
  EXPECT_EQ(a->session_count().value(), kMaxSessions);
  EXPECT_EQ(b->session_count().value(), kMaxSessions);
  ASSERT_TRUE(Delete(*b, "robot-one").ok());
  ASSERT_TRUE(Create(*a, "robot-four").ok());
  ExpectFull(Create(*b, "robot-five"));
}

// Creates racing through both replicas: never more than the limit stored,
// every refusal the limit's.
void RacingCreatesNeverPassTheLimit(const std::string& spec) {
  std::unique_ptr<SessionManager> a = Replica(spec);
  std::unique_ptr<SessionManager> b = Replica(spec);
  std::atomic<int> created{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      SessionManager& replica = t % 2 == 0 ? *a : *b;
      for (int i = 0; i < 4; ++i) {
        const absl::Status status = Create(replica, absl::StrCat("race-", t, "-", i));
        if (status.ok()) {
          ++created;
        } else {
          EXPECT_EQ(status.code(), absl::StatusCode::kResourceExhausted) << status;
        }
      }
    });
  }
  for (std::thread& thread : threads) thread.join();
  EXPECT_EQ(created.load(), kMaxSessions);
  EXPECT_EQ(a->session_count().value(), kMaxSessions);
}

class RedisClusterLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<rbplan::testing::RedisProcess>> started =
        rbplan::testing::RedisProcess::Start();
    ASSERT_TRUE(started.ok()) << started.status();
    redis_ = *std::move(started);
  }
  std::string Spec() const { return absl::StrCat("redis://127.0.0.1:", redis_->port(), "/0"); }

  std::unique_ptr<rbplan::testing::RedisProcess> redis_;
};

TEST_F(RedisClusterLimitsTest, ReplicasShareOneCount) { ReplicasShareOneCount(Spec()); }

TEST_F(RedisClusterLimitsTest, RacingCreatesNeverPassTheLimit) {
  RacingCreatesNeverPassTheLimit(Spec());
}

// The backend's own atomic create, under the manager: two connections.
TEST_F(RedisClusterLimitsTest, TheBackendCountsAndWritesInOneStep) {
  RedisOptions options;
  options.host = redis_->host();
  options.port = redis_->port();
  absl::StatusOr<std::unique_ptr<RedisSessionBackend>> first =
      RedisSessionBackend::Connect(options);
  absl::StatusOr<std::unique_ptr<RedisSessionBackend>> second =
      RedisSessionBackend::Connect(options);
  ASSERT_TRUE(first.ok() && second.ok());
  ASSERT_TRUE((*first)->CreateWithin("sessions/a", "x", 2).ok());
  ASSERT_TRUE((*second)->CreateWithin("sessions/b", "x", 2).ok());
  EXPECT_EQ((*first)->CreateWithin("sessions/c", "x", 2).code(),
            absl::StatusCode::kResourceExhausted);
  // A taken name is ALREADY_EXISTS whatever the count.
  EXPECT_EQ((*second)->CreateWithin("sessions/a", "x", 2).code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ((*second)->Count().value(), 2);
  ASSERT_TRUE((*second)->Delete("sessions/a").ok());
  EXPECT_TRUE((*first)->CreateWithin("sessions/c", "x", 2).ok());
}

class SqliteClusterLimitsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = (std::filesystem::path(::testing::TempDir()) /
             absl::StrCat("cluster_limits_", ::testing::UnitTest::GetInstance()->random_seed(), "_",
                          getpid(), ".sqlite"))
                .string();
    std::filesystem::remove(path_);
  }
  void TearDown() override {
    for (const char* suffix : {"", "-wal", "-shm"}) std::filesystem::remove(path_ + suffix);
  }
  std::string Spec() const { return "sqlite:" + path_; }

  std::string path_;
};

TEST_F(SqliteClusterLimitsTest, ReplicasShareOneCount) { ReplicasShareOneCount(Spec()); }

TEST_F(SqliteClusterLimitsTest, RacingCreatesNeverPassTheLimit) {
  RacingCreatesNeverPassTheLimit(Spec());
}

}  // namespace
}  // namespace rbplan::server
