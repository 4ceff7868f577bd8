#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "server/store/in_memory_session_store.h"

namespace rbplan::server {
namespace {

std::shared_ptr<const SessionRecord> Record(const std::string& name, int64_t step) {
  auto record = std::make_shared<SessionRecord>();
  record->resource.set_name(name);
  record->resource.set_step(step);
  return record;
}

TEST(InMemorySessionStoreTest, CreateThenGetReturnsVersionOne) {
  InMemorySessionStore store;
  ASSERT_TRUE(store.Create(Record("sessions/a", 0)).ok());
  absl::StatusOr<VersionedRecord> got = store.Get("sessions/a");
  ASSERT_TRUE(got.ok()) << got.status();
  EXPECT_EQ(got->version, 1);
  EXPECT_EQ(got->record->resource.name(), "sessions/a");
  EXPECT_EQ(store.Count().value_or(-1), 1);
}

TEST(InMemorySessionStoreTest, CreatingATakenNameIsAlreadyExists) {
  InMemorySessionStore store;
  ASSERT_TRUE(store.Create(Record("sessions/a", 0)).ok());
  EXPECT_EQ(store.Create(Record("sessions/a", 3)).code(), absl::StatusCode::kAlreadyExists);
  EXPECT_EQ(store.Get("sessions/a")->record->resource.step(), 0);
}

TEST(InMemorySessionStoreTest, PutAtTheReadVersionSucceedsAndBumpsIt) {
  InMemorySessionStore store;
  ASSERT_TRUE(store.Create(Record("sessions/a", 0)).ok());
  absl::StatusOr<int64_t> version = store.Put(Record("sessions/a", 1), 1);
  ASSERT_TRUE(version.ok()) << version.status();
  EXPECT_EQ(*version, 2);
  EXPECT_EQ(store.Get("sessions/a")->record->resource.step(), 1);
  EXPECT_EQ(store.Get("sessions/a")->version, 2);
}

TEST(InMemorySessionStoreTest, PutAtAStaleVersionIsAbortedAndChangesNothing) {
  InMemorySessionStore store;
  ASSERT_TRUE(store.Create(Record("sessions/a", 0)).ok());
  // Two writers read version 1; the first wins, the second must re-read.
  ASSERT_TRUE(store.Put(Record("sessions/a", 1), 1).ok());
  absl::StatusOr<int64_t> stale = store.Put(Record("sessions/a", 7), 1);
  EXPECT_EQ(stale.status().code(), absl::StatusCode::kAborted);
  EXPECT_EQ(store.Get("sessions/a")->record->resource.step(), 1);
  EXPECT_EQ(store.Get("sessions/a")->version, 2);
}

TEST(InMemorySessionStoreTest, MissingSessionsAreNotFound) {
  InMemorySessionStore store;
  EXPECT_EQ(store.Get("sessions/none").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store.Put(Record("sessions/none", 1), 1).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(store.Delete("sessions/none").code(), absl::StatusCode::kNotFound);
}

TEST(InMemorySessionStoreTest, DeleteRemovesAndAPutAfterItIsNotFound) {
  InMemorySessionStore store;
  ASSERT_TRUE(store.Create(Record("sessions/a", 0)).ok());
  ASSERT_TRUE(store.Delete("sessions/a").ok());
  EXPECT_EQ(store.Count().value_or(-1), 0);
  EXPECT_EQ(store.Put(Record("sessions/a", 1), 1).status().code(), absl::StatusCode::kNotFound);
}

TEST(InMemorySessionStoreTest, ListPagesInNameOrder) {
  InMemorySessionStore store;
  for (const char* name : {"sessions/c", "sessions/a", "sessions/e", "sessions/b", "sessions/d"}) {
    ASSERT_TRUE(store.Create(Record(name, 0)).ok());
  }
  SessionPage first = store.List(2, "").value();
  ASSERT_EQ(first.sessions.size(), 2u);
  EXPECT_EQ(first.sessions[0].resource.name(), "sessions/a");
  EXPECT_EQ(first.sessions[1].resource.name(), "sessions/b");
  EXPECT_TRUE(first.more);
  SessionPage second = store.List(2, "sessions/b").value();
  ASSERT_EQ(second.sessions.size(), 2u);
  EXPECT_EQ(second.sessions[0].resource.name(), "sessions/c");
  EXPECT_TRUE(second.more);
  SessionPage last = store.List(2, "sessions/d").value();
  ASSERT_EQ(last.sessions.size(), 1u);
  EXPECT_EQ(last.sessions[0].resource.name(), "sessions/e");
  EXPECT_FALSE(last.more);
}

}  // namespace
}  // namespace rbplan::server
