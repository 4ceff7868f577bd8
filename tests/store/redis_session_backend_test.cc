// RedisSessionBackend against a real redis-server of each test's own on a
// loopback port (tests/support/redis_process.h): the compare-and-set, binary
// values, listing, key prefixes, the idle TTL, racing writers, and Redis
// killed, paused, restarted or busy under a live backend.

#include "server/store/redis_session_backend.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "server/store/crc32c.h"
#include "server/store/session_store.h"
#include "tests/support/redis_process.h"

namespace rbplan::server {
namespace {

using ::testing::HasSubstr;
using ::testing::IsEmpty;

class RedisSessionBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<rbplan::testing::RedisProcess>> started =
        rbplan::testing::RedisProcess::Start();
    ASSERT_TRUE(started.ok()) << started.status();
    redis_ = *std::move(started);
  }

  RedisOptions Options() const {
    RedisOptions options;
    options.host = redis_->host();
    options.port = redis_->port();
    options.key_prefix = "test:";
    options.timeout = absl::Milliseconds(500);
    return options;
  }

  std::unique_ptr<RedisSessionBackend> Connect(const RedisOptions& options) {
    absl::StatusOr<std::unique_ptr<RedisSessionBackend>> backend =
        RedisSessionBackend::Connect(options);
    EXPECT_TRUE(backend.ok()) << backend.status();
    return backend.ok() ? *std::move(backend) : nullptr;
  }

  std::string Redis(const std::vector<std::string>& args) const {
    absl::StatusOr<std::string> reply = redis_->Command(args);
    EXPECT_TRUE(reply.ok()) << reply.status();
    return reply.ok() ? *reply : "";
  }

  std::string Address() const { return absl::StrCat("redis://127.0.0.1:", redis_->port(), "/0"); }

  std::unique_ptr<rbplan::testing::RedisProcess> redis_;
};

std::string RandomBytes(size_t size, uint32_t seed) {
  std::mt19937 random(seed);
  std::string bytes(size, '\0');
  for (char& byte : bytes) byte = static_cast<char>(random() & 0xff);
  return bytes;
}

TEST_F(RedisSessionBackendTest, CreateReadVersionWriteDelete) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  EXPECT_EQ(backend->Describe(), Address());
  EXPECT_FALSE(backend->ExpiresIdleValues());
  const std::string name = "sessions/a";

  ASSERT_TRUE(backend->Create(name, "one").ok());
  EXPECT_EQ(backend->Version(name).value(), 1);
  absl::StatusOr<VersionedBytes> read = backend->Read(name);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->bytes, "one");
  EXPECT_EQ(read->version, 1);

  EXPECT_EQ(backend->Create(name, "again"), SessionAlreadyExists(name));
  EXPECT_EQ(backend->Read(name)->bytes, "one");

  EXPECT_EQ(backend->Write(name, "two", 1).value(), 2);
  EXPECT_EQ(backend->Write(name, "stale", 1).status(), SessionModifiedConcurrently(name, 2, 1));
  EXPECT_EQ(backend->Write(name, "ahead", 7).status().code(), absl::StatusCode::kAborted);
  read = backend->Read(name);
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->bytes, "two");
  EXPECT_EQ(read->version, 2);
  EXPECT_EQ(backend->Write(name, "three", 2).value(), 3);
  EXPECT_EQ(backend->Version(name).value(), 3);

  ASSERT_TRUE(backend->Delete(name).ok());
  EXPECT_EQ(backend->Version(name).status(), SessionNotFound(name));
  EXPECT_EQ(backend->Read(name).status(), SessionNotFound(name));
  EXPECT_EQ(backend->Write(name, "four", 3).status(), SessionNotFound(name));
  EXPECT_EQ(backend->Delete(name), SessionNotFound(name));
  EXPECT_EQ(backend->Count().value(), 0);
  // Deleted for good: created again from version 1.
  ASSERT_TRUE(backend->Create(name, "new").ok());
  EXPECT_EQ(backend->Version(name).value(), 1);
}

TEST_F(RedisSessionBackendTest, KeysAreTheDocumentedOnes) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  ASSERT_TRUE(backend->Create("sessions/k", "value").ok());
  EXPECT_EQ(Redis({"HGET", "test:session:sessions/k", "version"}), "1");
  EXPECT_EQ(Redis({"HGET", "test:session:sessions/k", "value"}), "value");
  EXPECT_EQ(Redis({"ZSCORE", "test:names", "sessions/k"}), "0");
  // No idle TTL: no expiry on the hash, no expiry set.
  EXPECT_EQ(Redis({"PTTL", "test:session:sessions/k"}), "-1");
  EXPECT_EQ(Redis({"EXISTS", "test:expiry"}), "0");
  ASSERT_TRUE(backend->Delete("sessions/k").ok());
  EXPECT_EQ(Redis({"EXISTS", "test:session:sessions/k", "test:names"}), "0");
}

// Each write stores the CRC32C of its value beside it, and Stamp reads it
// with the version: what tells two values of one version apart after a
// failover lost a write. A value written before checksums were kept has
// none.
TEST_F(RedisSessionBackendTest, StampsCarryTheChecksumOfTheValue) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  const std::string first = RandomBytes(3000, 1);
  const std::string second = RandomBytes(3000, 2);
  ASSERT_TRUE(backend->Create("sessions/c", first).ok());
  absl::StatusOr<ValueStamp> stamp = backend->Stamp("sessions/c");
  ASSERT_TRUE(stamp.ok()) << stamp.status();
  EXPECT_EQ(stamp->version, 1);
  EXPECT_EQ(stamp->checksum, Crc32cPortable(first));
  ASSERT_TRUE(backend->Write("sessions/c", second, 1).ok());
  stamp = backend->Stamp("sessions/c");
  ASSERT_TRUE(stamp.ok()) << stamp.status();
  EXPECT_EQ(stamp->version, 2);
  EXPECT_EQ(stamp->checksum, Crc32cPortable(second));
  EXPECT_EQ(Redis({"HGET", "test:session:sessions/c", "checksum"}),
            absl::StrCat(Crc32cPortable(second)));

  Redis({"HDEL", "test:session:sessions/c", "checksum"});
  stamp = backend->Stamp("sessions/c");
  ASSERT_TRUE(stamp.ok()) << stamp.status();
  EXPECT_EQ(stamp->version, 2);
  EXPECT_FALSE(stamp->checksum.has_value());
  EXPECT_EQ(backend->Stamp("sessions/none").status(), SessionNotFound("sessions/none"));
}

TEST_F(RedisSessionBackendTest, BinaryValuesRoundTrip) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  std::string every_byte;
  for (int i = 0; i < 256; ++i) every_byte.push_back(static_cast<char>(i));
  const std::string with_nuls("\0a\0\0b\0", 6);
  const std::string large = RandomBytes(1 << 20, 7);
  const std::string larger = RandomBytes((1 << 20) + 13, 8);

  ASSERT_TRUE(backend->Create("sessions/bytes", every_byte).ok());
  EXPECT_EQ(backend->Read("sessions/bytes")->bytes, every_byte);
  ASSERT_TRUE(backend->Create("sessions/nuls", with_nuls).ok());
  EXPECT_EQ(backend->Read("sessions/nuls")->bytes, with_nuls);
  ASSERT_TRUE(backend->Create("sessions/empty", "").ok());
  absl::StatusOr<VersionedBytes> empty = backend->Read("sessions/empty");
  ASSERT_TRUE(empty.ok()) << empty.status();
  EXPECT_EQ(empty->bytes, "");
  EXPECT_EQ(empty->version, 1);

  ASSERT_TRUE(backend->Create("sessions/large", large).ok());
  absl::StatusOr<VersionedBytes> read = backend->Read("sessions/large");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_TRUE(read->bytes == large) << "1 MiB value changed on the way";
  ASSERT_EQ(backend->Write("sessions/large", larger, 1).value(), 2);
  read = backend->Read("sessions/large");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_TRUE(read->bytes == larger) << "1 MiB value changed on the way";
  EXPECT_EQ(read->version, 2);
  ASSERT_EQ(backend->Write("sessions/large", with_nuls, 2).value(), 3);
  EXPECT_EQ(backend->Read("sessions/large")->bytes, with_nuls);
}

TEST_F(RedisSessionBackendTest, ListsPagesInByteOrder) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  std::vector<std::string> names = {"sessions/b",        "sessions/B",   "sessions/_", "sessions/a",
                                    "sessions/\xc3\xa9", "sessions/a b", "sessions/0", "sessions/~",
                                    "sessions/(x",       "sessions/[y"};
  for (int i = 0; i < 15; ++i) names.push_back(absl::StrCat("sessions/n", i));
  std::mt19937 random(3);
  std::shuffle(names.begin(), names.end(), random);
  for (const std::string& name : names) ASSERT_TRUE(backend->Create(name, name).ok()) << name;
  std::vector<std::string> sorted = names;
  std::sort(sorted.begin(), sorted.end());

  std::vector<std::string> listed;
  std::string after;
  int pages = 0;
  while (true) {
    absl::StatusOr<NamePage> page = backend->List(10, after);
    ASSERT_TRUE(page.ok()) << page.status();
    ASSERT_LE(page->names.size(), 10u);
    listed.insert(listed.end(), page->names.begin(), page->names.end());
    ++pages;
    if (!page->more) break;
    ASSERT_FALSE(page->names.empty());
    after = page->names.back();
    ASSERT_LT(pages, 10);
  }
  EXPECT_EQ(pages, 3);
  EXPECT_EQ(listed, sorted);

  // The boundaries of `more`.
  absl::StatusOr<NamePage> all = backend->List(25, "");
  ASSERT_TRUE(all.ok());
  EXPECT_EQ(all->names, sorted);
  EXPECT_FALSE(all->more);
  absl::StatusOr<NamePage> all_but_one = backend->List(24, "");
  ASSERT_TRUE(all_but_one.ok());
  EXPECT_EQ(all_but_one->names.size(), 24u);
  EXPECT_TRUE(all_but_one->more);
  absl::StatusOr<NamePage> past_the_end = backend->List(10, sorted.back());
  ASSERT_TRUE(past_the_end.ok());
  EXPECT_THAT(past_the_end->names, IsEmpty());
  EXPECT_FALSE(past_the_end->more);
  // After a name that is not stored: from the next one that is.
  absl::StatusOr<NamePage> from_between = backend->List(2, "sessions/n1");
  ASSERT_TRUE(from_between.ok());
  EXPECT_EQ(from_between->names, (std::vector<std::string>{"sessions/n10", "sessions/n11"}));
  EXPECT_TRUE(from_between->more);
  EXPECT_EQ(backend->Count().value(), 25);
}

TEST_F(RedisSessionBackendTest, KeyPrefixesKeepStoresApart) {
  RedisOptions first_options = Options();
  first_options.key_prefix = "first:";
  RedisOptions second_options = Options();
  second_options.key_prefix = "second:";
  const std::unique_ptr<RedisSessionBackend> first = Connect(first_options);
  const std::unique_ptr<RedisSessionBackend> second = Connect(second_options);
  ASSERT_NE(first, nullptr);
  ASSERT_NE(second, nullptr);

  ASSERT_TRUE(first->Create("sessions/shared", "first's").ok());
  EXPECT_EQ(second->Version("sessions/shared").status(), SessionNotFound("sessions/shared"));
  ASSERT_TRUE(second->Create("sessions/shared", "second's").ok());
  ASSERT_TRUE(first->Create("sessions/only-first", "x").ok());
  EXPECT_EQ(first->Read("sessions/shared")->bytes, "first's");
  EXPECT_EQ(second->Read("sessions/shared")->bytes, "second's");
  EXPECT_EQ(first->Count().value(), 2);
  EXPECT_EQ(second->Count().value(), 1);
  EXPECT_EQ(second->List(10, "")->names, std::vector<std::string>{"sessions/shared"});

  ASSERT_TRUE(second->Delete("sessions/shared").ok());
  EXPECT_EQ(first->Read("sessions/shared")->bytes, "first's");
  EXPECT_EQ(first->Write("sessions/shared", "still", 1).value(), 2);
  EXPECT_EQ(second->Count().value(), 0);
}

TEST_F(RedisSessionBackendTest, DatabasesKeepStoresApart) {
  RedisOptions other = Options();
  other.database = 3;
  const std::unique_ptr<RedisSessionBackend> zero = Connect(Options());
  const std::unique_ptr<RedisSessionBackend> three = Connect(other);
  ASSERT_NE(zero, nullptr);
  ASSERT_NE(three, nullptr);
  EXPECT_EQ(three->Describe(), absl::StrCat("redis://127.0.0.1:", redis_->port(), "/3"));
  ASSERT_TRUE(zero->Create("sessions/z", "0").ok());
  EXPECT_EQ(three->Version("sessions/z").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(three->Count().value(), 0);
  EXPECT_EQ(Redis({"EXISTS", "test:session:sessions/z"}), "1");
}

TEST_F(RedisSessionBackendTest, Counts) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  EXPECT_EQ(backend->Count().value(), 0);
  for (int i = 0; i < 3; ++i) ASSERT_TRUE(backend->Create(absl::StrCat("sessions/", i), "x").ok());
  EXPECT_EQ(backend->Count().value(), 3);
  ASSERT_TRUE(backend->Delete("sessions/1").ok());
  EXPECT_EQ(backend->Count().value(), 2);
  EXPECT_EQ(backend->Create("sessions/0", "x").code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(backend->Count().value(), 2);
}

TEST_F(RedisSessionBackendTest, IdleSessionsExpireAndUsedOnesStay) {
  RedisOptions options = Options();
  options.idle_ttl = absl::Milliseconds(300);
  const std::unique_ptr<RedisSessionBackend> backend = Connect(options);
  ASSERT_NE(backend, nullptr);
  EXPECT_TRUE(backend->ExpiresIdleValues());
  ASSERT_TRUE(backend->Create("sessions/idle", "i").ok());
  ASSERT_TRUE(backend->Create("sessions/used", "u").ok());
  // A use leases 1.5 TTLs.
  const int64_t pttl = std::stoll(Redis({"PTTL", "test:session:sessions/idle"}));
  EXPECT_GT(pttl, 300);
  EXPECT_LE(pttl, 450);
  // A read with more than a TTL left writes nothing (no fsync for it with
  // appendfsync always): the lease is not renewed.
  ASSERT_TRUE(backend->Read("sessions/idle").ok());
  EXPECT_LE(std::stoll(Redis({"PTTL", "test:session:sessions/idle"})), pttl);
  EXPECT_EQ(Redis({"ZCARD", "test:expiry"}), "2");
  EXPECT_EQ(backend->Count().value(), 2);

  // One read every 100 ms keeps "used" for a second; "idle", untouched
  // (Count touches nothing), goes within a bounded wait.
  const absl::Time start = absl::Now();
  bool idle_gone = false;
  while (absl::Now() - start < absl::Seconds(1)) {
    absl::StatusOr<VersionedBytes> used = backend->Read("sessions/used");
    ASSERT_TRUE(used.ok()) << used.status() << " after " << (absl::Now() - start);
    EXPECT_EQ(used->bytes, "u");
    absl::StatusOr<int64_t> count = backend->Count();
    ASSERT_TRUE(count.ok()) << count.status();
    if (*count == 1) idle_gone = true;
    absl::SleepFor(absl::Milliseconds(100));
  }
  EXPECT_TRUE(idle_gone);
  EXPECT_EQ(backend->Count().value(), 1);
  EXPECT_EQ(backend->Version("sessions/idle").status(), SessionNotFound("sessions/idle"));
  EXPECT_EQ(backend->Write("sessions/idle", "late", 1).status(), SessionNotFound("sessions/idle"));
  EXPECT_EQ(Redis({"ZSCORE", "test:names", "sessions/idle"}), "(nil)");
  EXPECT_EQ(backend->Version("sessions/used").value(), 1);
  EXPECT_EQ(backend->List(10, "")->names, std::vector<std::string>{"sessions/used"});
  // A write is a use too.
  EXPECT_EQ(backend->Write("sessions/used", "w", 1).value(), 2);
  EXPECT_GT(std::stoll(Redis({"PTTL", "test:session:sessions/used"})), 0);

  // Left alone, "used" goes as well; List then prunes its name.
  const absl::Time deadline = absl::Now() + absl::Seconds(5);
  while (backend->Count().value() != 0) {
    ASSERT_LT(absl::Now(), deadline) << "an idle session outlived its TTL";
    absl::SleepFor(absl::Milliseconds(20));
  }
  absl::StatusOr<NamePage> page = backend->List(10, "");
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_THAT(page->names, IsEmpty());
  EXPECT_FALSE(page->more);
  EXPECT_EQ(Redis({"EXISTS", "test:names", "test:expiry"}), "0");
  // The name is free again.
  EXPECT_TRUE(backend->Create("sessions/used", "again").ok());
}

TEST_F(RedisSessionBackendTest, ListSkipsAndPrunesExpiredNames) {
  RedisOptions options = Options();
  options.idle_ttl = absl::Seconds(60);
  const std::unique_ptr<RedisSessionBackend> backend = Connect(options);
  ASSERT_NE(backend, nullptr);
  for (int i = 0; i < 6; ++i) ASSERT_TRUE(backend->Create(absl::StrCat("sessions/", i), "x").ok());
  // Hashes gone behind the backend's back, as Redis' expiry does it.
  for (const char* gone :
       {"test:session:sessions/0", "test:session:sessions/1", "test:session:sessions/3"}) {
    EXPECT_EQ(Redis({"DEL", gone}), "1");
  }
  absl::StatusOr<NamePage> page = backend->List(2, "");
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_EQ(page->names, (std::vector<std::string>{"sessions/2", "sessions/4"}));
  EXPECT_TRUE(page->more);
  page = backend->List(2, "sessions/4");
  ASSERT_TRUE(page.ok()) << page.status();
  EXPECT_EQ(page->names, std::vector<std::string>{"sessions/5"});
  EXPECT_FALSE(page->more);
  EXPECT_EQ(Redis({"ZCARD", "test:names"}), "3");
  EXPECT_EQ(Redis({"ZCARD", "test:expiry"}), "3");
  EXPECT_EQ(backend->Count().value(), 3);
}

TEST_F(RedisSessionBackendTest, RacingWritersOneWinsPerVersion) {
  RedisOptions options = Options();
  options.connections = 4;  // fewer than the writers: some wait for one
  const std::unique_ptr<RedisSessionBackend> backend = Connect(options);
  ASSERT_NE(backend, nullptr);
  const std::string name = "sessions/raced";
  ASSERT_TRUE(backend->Create(name, "start").ok());
  constexpr int kWriters = 8;
  constexpr int kRounds = 20;
  for (int round = 0; round < kRounds; ++round) {
    const int64_t expected = round + 1;
    std::atomic<int> ready{0};
    std::vector<absl::StatusOr<int64_t>> results(kWriters, absl::UnknownError("not run"));
    std::vector<std::thread> writers;
    for (int w = 0; w < kWriters; ++w) {
      writers.emplace_back([&, w] {
        ready.fetch_add(1);
        while (ready.load() < kWriters) std::this_thread::yield();
        results[w] = backend->Write(name, absl::StrCat("round ", round, " writer ", w), expected);
      });
    }
    for (std::thread& writer : writers) writer.join();
    int ok = 0;
    int aborted = 0;
    int winner = -1;
    for (int w = 0; w < kWriters; ++w) {
      if (results[w].ok()) {
        ++ok;
        winner = w;
        EXPECT_EQ(*results[w], expected + 1);
      } else if (results[w].status().code() == absl::StatusCode::kAborted) {
        ++aborted;
        EXPECT_THAT(results[w].status().message(),
                    HasSubstr(absl::StrCat("at version ", expected + 1)));
      } else {
        ADD_FAILURE() << results[w].status();
      }
    }
    ASSERT_EQ(ok, 1) << "round " << round;
    ASSERT_EQ(aborted, kWriters - 1) << "round " << round;
    absl::StatusOr<VersionedBytes> stored = backend->Read(name);
    ASSERT_TRUE(stored.ok()) << stored.status();
    EXPECT_EQ(stored->version, expected + 1);
    EXPECT_EQ(stored->bytes, absl::StrCat("round ", round, " writer ", winner));
  }
}

TEST_F(RedisSessionBackendTest, KilledRedisIsUnavailableAndRestartedOneServesAgain) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  // Every connection of the pool in use once, so that each is stale below.
  {
    std::vector<std::thread> users;
    for (int i = 0; i < 4; ++i) {
      users.emplace_back(
          [&, i] { EXPECT_TRUE(backend->Create(absl::StrCat("sessions/", i), "v").ok()); });
    }
    for (std::thread& user : users) user.join();
  }
  const std::string large = RandomBytes(1 << 20, 11);
  ASSERT_EQ(backend->Write("sessions/0", large, 1).value(), 2);
  // Acknowledged just before the crash: appendfsync always keeps it.
  ASSERT_EQ(backend->Write("sessions/1", "last", 1).value(), 2);
  redis_->Kill();

  const auto expect_unavailable = [&](const absl::Status& status, absl::Time started) {
    EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable) << status;
    EXPECT_THAT(status.message(), HasSubstr(absl::StrCat("session store ", Address(), ": ")));
    EXPECT_LT(absl::Now() - started, absl::Seconds(2)) << status;
  };
  for (int i = 0; i < 3; ++i) {
    absl::Time started = absl::Now();
    expect_unavailable(backend->Version("sessions/0").status(), started);
    started = absl::Now();
    expect_unavailable(backend->Read("sessions/0").status(), started);
    started = absl::Now();
    // A large write into a closed connection: SIGPIPE must not end the test.
    expect_unavailable(backend->Write("sessions/0", large, 2).status(), started);
    started = absl::Now();
    expect_unavailable(backend->Create("sessions/new", "n"), started);
    started = absl::Now();
    expect_unavailable(backend->Delete("sessions/2"), started);
    started = absl::Now();
    expect_unavailable(backend->List(10, "").status(), started);
    started = absl::Now();
    expect_unavailable(backend->Count().status(), started);
  }

  ASSERT_TRUE(redis_->Restart().ok());
  // The same backend, at once: stale connections are made anew.
  absl::StatusOr<VersionedBytes> read = backend->Read("sessions/0");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->version, 2);
  EXPECT_TRUE(read->bytes == large);
  read = backend->Read("sessions/1");
  ASSERT_TRUE(read.ok()) << read.status();
  EXPECT_EQ(read->bytes, "last");
  EXPECT_EQ(read->version, 2);
  EXPECT_EQ(backend->Count().value(), 4);
  EXPECT_EQ(backend->Version("sessions/new").status().code(), absl::StatusCode::kNotFound);
  // Every connection of the pool works again.
  std::vector<std::thread> users;
  std::atomic<int> failures{0};
  for (int i = 0; i < 8; ++i) {
    users.emplace_back([&] {
      for (int j = 0; j < 5; ++j) {
        if (!backend->Version("sessions/3").ok()) failures.fetch_add(1);
      }
    });
  }
  for (std::thread& user : users) user.join();
  EXPECT_EQ(failures.load(), 0);
  EXPECT_EQ(backend->Write("sessions/1", "after", 2).value(), 3);
}

TEST_F(RedisSessionBackendTest, ForgottenScriptsAreSentAgain) {
  RedisOptions options = Options();
  // One connection: the one that loaded the scripts is the one that finds
  // them gone.
  options.connections = 1;
  const std::unique_ptr<RedisSessionBackend> backend = Connect(options);
  ASSERT_NE(backend, nullptr);
  ASSERT_TRUE(backend->Create("sessions/s", "1").ok());
  EXPECT_EQ(Redis({"CONFIG", "RESETSTAT"}), "OK");
  EXPECT_EQ(Redis({"SCRIPT", "FLUSH"}), "OK");
  EXPECT_EQ(backend->Version("sessions/s").value(), 1);
  EXPECT_EQ(backend->Read("sessions/s")->bytes, "1");
  EXPECT_EQ(backend->Write("sessions/s", "2", 1).value(), 2);
  EXPECT_TRUE(backend->Create("sessions/t", "t").ok());
  EXPECT_EQ(backend->List(10, "")->names.size(), 2u);
  EXPECT_EQ(backend->Count().value(), 2);
  EXPECT_TRUE(backend->Delete("sessions/t").ok());
  // The fallback ran (EVAL, after EVALSHA's NOSCRIPT).
  EXPECT_THAT(Redis({"INFO", "commandstats"}), HasSubstr("cmdstat_eval:calls="));

  // A restart forgets every script too (and data survives a clean stop).
  ASSERT_TRUE(redis_->Restart().ok());
  EXPECT_EQ(Redis({"SCRIPT", "FLUSH"}), "OK");
  EXPECT_EQ(backend->Version("sessions/s").value(), 2);
  EXPECT_EQ(backend->Write("sessions/s", "3", 2).value(), 3);
  EXPECT_EQ(backend->Read("sessions/s")->bytes, "3");
}

TEST_F(RedisSessionBackendTest, StuckRedisTimesOut) {
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  ASSERT_TRUE(backend->Create("sessions/p", "p").ok());
  redis_->Pause();
  for (int i = 0; i < 2; ++i) {
    // A pooled connection, then (the first one dropped) a new one that
    // connects through the kernel's backlog and waits for SELECT.
    const absl::Time started = absl::Now();
    const absl::Status status = backend->Version("sessions/p").status();
    const absl::Duration took = absl::Now() - started;
    EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable) << status;
    EXPECT_THAT(status.message(), HasSubstr(Address()));
    EXPECT_THAT(status.message(), HasSubstr("no answer within 500ms"));
    EXPECT_GE(took, absl::Milliseconds(400));
    EXPECT_LT(took, absl::Seconds(2));
  }
  redis_->Resume();
  EXPECT_EQ(backend->Version("sessions/p").value(), 1);
}

TEST_F(RedisSessionBackendTest, BusyRedisIsUnavailable) {
  // A script that runs past busy-reply-threshold makes Redis answer every
  // other client -BUSY until it is killed.
  EXPECT_EQ(Redis({"CONFIG", "SET", "busy-reply-threshold", "50"}), "OK");
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  ASSERT_TRUE(backend->Create("sessions/b", "b").ok());
  std::thread looping([&] { (void)redis_->Command({"EVAL", "while true do end", "0"}); });
  absl::Status status;
  const absl::Time deadline = absl::Now() + absl::Seconds(5);
  while (absl::Now() < deadline) {
    status = backend->Version("sessions/b").status();
    if (absl::StrContains(status.message(), "BUSY")) break;
    absl::SleepFor(absl::Milliseconds(20));
  }
  EXPECT_EQ(status.code(), absl::StatusCode::kUnavailable) << status;
  EXPECT_THAT(status.message(), HasSubstr("BUSY"));
  EXPECT_THAT(status.message(), HasSubstr(Address()));
  EXPECT_EQ(Redis({"SCRIPT", "KILL"}), "OK");
  looping.join();
  EXPECT_EQ(backend->Version("sessions/b").value(), 1);
}

TEST_F(RedisSessionBackendTest, ConnectionClosedMidWriteIsAnErrorNotACrash) {
  // Redis answers a bulk argument over proto-max-bulk-len with a protocol
  // error and closes the connection while the value is still being sent.
  EXPECT_EQ(Redis({"CONFIG", "SET", "proto-max-bulk-len", "1mb"}), "OK");
  const std::unique_ptr<RedisSessionBackend> backend = Connect(Options());
  ASSERT_NE(backend, nullptr);
  ASSERT_TRUE(backend->Create("sessions/c", "small").ok());
  const std::string too_large = RandomBytes(8 << 20, 5);
  for (int i = 0; i < 3; ++i) {
    const absl::StatusOr<int64_t> written = backend->Write("sessions/c", too_large, 1);
    EXPECT_FALSE(written.ok());
    EXPECT_THAT(written.status().message(), HasSubstr(Address()));
    // Nothing written, and the next call works on a new connection.
    absl::StatusOr<VersionedBytes> read = backend->Read("sessions/c");
    ASSERT_TRUE(read.ok()) << read.status();
    EXPECT_EQ(read->bytes, "small");
    EXPECT_EQ(read->version, 1);
  }
}

TEST_F(RedisSessionBackendTest, ConnectToNothingIsUnavailable) {
  const RedisOptions options = Options();
  const std::string address = Address();
  redis_->Kill();  // its port: nothing listens there now
  const absl::Time started = absl::Now();
  absl::StatusOr<std::unique_ptr<RedisSessionBackend>> backend =
      RedisSessionBackend::Connect(options);
  EXPECT_LT(absl::Now() - started, absl::Seconds(2));
  ASSERT_FALSE(backend.ok());
  EXPECT_EQ(backend.status().code(), absl::StatusCode::kUnavailable) << backend.status();
  EXPECT_THAT(backend.status().message(), HasSubstr(absl::StrCat("session store ", address, ": ")));
  EXPECT_THAT(backend.status().message(), HasSubstr("Connection refused"));

  RedisOptions v6 = options;
  v6.host = "::1";
  backend = RedisSessionBackend::Connect(v6);
  ASSERT_FALSE(backend.ok());
  EXPECT_EQ(backend.status().code(), absl::StatusCode::kUnavailable) << backend.status();
  EXPECT_THAT(backend.status().message(),
              HasSubstr(absl::StrCat("redis://[::1]:", options.port, "/0")));
}

TEST_F(RedisSessionBackendTest, BadDatabaseIsAnError) {
  RedisOptions options = Options();
  options.database = 100000;
  absl::StatusOr<std::unique_ptr<RedisSessionBackend>> backend =
      RedisSessionBackend::Connect(options);
  ASSERT_FALSE(backend.ok());
  EXPECT_EQ(backend.status().code(), absl::StatusCode::kInternal) << backend.status();
  EXPECT_THAT(backend.status().message(), HasSubstr("selecting database 100000"));
}

}  // namespace
}  // namespace rbplan::server
