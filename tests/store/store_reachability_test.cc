// The store's reachability check and the probe that turns it into gRPC
// health (server/store/store_reachability_probe.h): against a real SQLite
// file with faults injected into its reads, and a real redis-server killed
// and restarted. The probe must report each change once, in order, and
// nothing while the answer stays the same.

#include <gtest/gtest.h>
#include <stdlib.h>

#include <condition_variable>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "absl/strings/match.h"
#include "absl/time/clock.h"
#include "core/quadrature/rule_cache.h"
#include "server/admission/session_limits.h"
#include "server/store/durable_session_store.h"
#include "server/store/in_memory_session_store.h"
#include "server/store/redis_session_backend.h"
#include "server/store/session_snapshot_codec.h"
#include "server/store/sqlite_session_backend.h"
#include "server/store/store_reachability_probe.h"
#include "tests/support/fault_injecting_backend.h"
#include "tests/support/redis_process.h"
#include "tests/support/scoped_temp_directory.h"

namespace rbplan::server {
namespace {

using rbplan::testing::FaultInjectingBackend;
using rbplan::testing::RedisProcess;
using Fault = FaultInjectingBackend::Fault;
using Operation = FaultInjectingBackend::Operation;

SessionSnapshotCodec Codec() {
  return SessionSnapshotCodec(SessionLimits(),
                              DefaultAgentRestorer(std::make_shared<QuadratureRuleCache>()));
}

// What the probe reported, in order; waits for the n-th report with a bound.
class Reports {
 public:
  StoreReachabilityProbe::Listener Listener() {
    return [this](const absl::Status& status) {
      {
        std::lock_guard lock(mutex_);
        reports_.push_back(status);
      }
      changed_.notify_all();
    };
  }
  // The first `count` reports, or fewer if they do not come within 20 s.
  std::vector<absl::Status> WaitFor(size_t count) {
    std::unique_lock lock(mutex_);
    changed_.wait_for(lock, std::chrono::seconds(20), [&] { return reports_.size() >= count; });
    return reports_;
  }
  std::vector<absl::Status> Now() {
    std::lock_guard lock(mutex_);
    return reports_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::vector<absl::Status> reports_;
};

class SqliteReachabilityTest : public ::testing::Test {
 protected:
  void SetUp() override {
    SqliteOptions options;
    options.path = directory_.File("sessions.sqlite");
    absl::StatusOr<std::unique_ptr<SqliteSessionBackend>> engine =
        SqliteSessionBackend::Open(options);
    ASSERT_TRUE(engine.ok()) << engine.status();
    auto injector = std::make_unique<FaultInjectingBackend>(*std::move(engine));
    injector_ = injector.get();
    store_ = std::make_shared<DurableSessionStore>(std::move(injector), Codec());
  }

  rbplan::testing::ScopedTempDirectory directory_{"rbplan-reachability"};
  FaultInjectingBackend* injector_ = nullptr;
  std::shared_ptr<DurableSessionStore> store_;
};

TEST_F(SqliteReachabilityTest, TheCheckIsTheStoresReadAndFailsAsItDoes) {
  EXPECT_TRUE(store_->CheckReachable().ok());
  injector_->Inject(Operation::kVersion, 1, Fault::kFailBefore);
  const absl::Status failed = store_->CheckReachable();
  EXPECT_TRUE(absl::IsUnavailable(failed)) << failed;
  EXPECT_TRUE(store_->CheckReachable().ok());
  EXPECT_EQ(injector_->faults_met(), 1);
  // The in-memory store has no engine to lose.
  EXPECT_TRUE(InMemorySessionStore().CheckReachable().ok());
}

TEST_F(SqliteReachabilityTest, TheProbeReportsEachChangeOnceInOrder) {
  // Checks 3 to 5 fail, the rest succeed: one report of the failure, one of
  // the recovery, and none for the checks that repeat an answer.
  for (int nth = 3; nth <= 5; ++nth)
    injector_->Inject(Operation::kVersion, nth, Fault::kFailBefore);
  Reports reports;
  {
    StoreReachabilityProbe probe(store_, absl::Milliseconds(5), reports.Listener());
    const std::vector<absl::Status> two = reports.WaitFor(2);
    ASSERT_EQ(two.size(), 2u);
    EXPECT_TRUE(absl::IsUnavailable(two[0])) << two[0];
    EXPECT_TRUE(two[1].ok()) << two[1];
    // Some more checks (all answered): still only those two.
    absl::SleepFor(absl::Milliseconds(50));
  }
  EXPECT_EQ(injector_->faults_met(), 3);
  EXPECT_EQ(reports.Now().size(), 2u);
}

TEST_F(SqliteReachabilityTest, AProbeStopsAtOnceThoughItsIntervalIsLong) {
  Reports reports;
  // The destructor must not wait out the hour; the test's own timeout is
  // the bound.
  { StoreReachabilityProbe probe(store_, absl::Hours(1), reports.Listener()); }
  EXPECT_TRUE(reports.Now().empty());
}

TEST(RedisReachabilityTest, AKilledRedisIsUnreachableUntilItIsBack) {
  absl::StatusOr<std::unique_ptr<RedisProcess>> redis = RedisProcess::Start();
  ASSERT_TRUE(redis.ok()) << redis.status();
  RedisOptions options;
  options.host = (*redis)->host();
  options.port = (*redis)->port();
  options.timeout = absl::Milliseconds(500);
  absl::StatusOr<std::unique_ptr<RedisSessionBackend>> backend =
      RedisSessionBackend::Connect(options);
  ASSERT_TRUE(backend.ok()) << backend.status();
  auto store = std::make_shared<DurableSessionStore>(*std::move(backend), Codec());
  ASSERT_TRUE(store->CheckReachable().ok());

  Reports reports;
  StoreReachabilityProbe probe(store, absl::Milliseconds(20), reports.Listener());
  (*redis)->Kill();
  const std::vector<absl::Status> down = reports.WaitFor(1);
  ASSERT_EQ(down.size(), 1u);
  EXPECT_TRUE(absl::IsUnavailable(down[0])) << down[0];
  EXPECT_TRUE(absl::StrContains(down[0].message(), "redis://")) << down[0];
  ASSERT_TRUE((*redis)->Restart().ok());
  const std::vector<absl::Status> back = reports.WaitFor(2);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_TRUE(back[1].ok()) << back[1];
}

}  // namespace
}  // namespace rbplan::server
