#ifndef RBPLAN_SERVER_STORE_SQLITE_SESSION_BACKEND_H_
#define RBPLAN_SERVER_STORE_SQLITE_SESSION_BACKEND_H_

#include <memory>
#include <mutex>
#include <string>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "server/store/session_backend.h"

struct sqlite3;
struct sqlite3_stmt;

namespace rbplan::server {

struct SqliteOptions {
  // The database file; created if missing (its folder must exist).
  std::string path;
  // How long a write waits for another process holding the file's write
  // lock (several servers on one file) before UNAVAILABLE.
  absl::Duration busy_timeout = absl::Seconds(5);
  // synchronous=FULL: a committed step survives a power cut, not only a
  // crash of the process (an fsync of the write-ahead log per step).
  // False: synchronous=NORMAL, which in WAL mode survives any crash of the
  // process but may lose the last steps to a power cut.
  bool sync_every_commit = true;
};

// Sessions in one SQLite file (the single-node durable store,
// --store=sqlite:PATH): write-ahead logging, one row per session (name,
// version, value), every write a compare-and-set on the version inside an
// IMMEDIATE transaction, so that two servers on one file can never both
// apply a step. One connection, used by one thread at a time.
class SqliteSessionBackend final : public SessionBackend {
 public:
  // Opens (or creates) the file and its table. UNAVAILABLE when the file
  // cannot be opened or is not a database of ours, naming the path.
  static absl::StatusOr<std::unique_ptr<SqliteSessionBackend>> Open(SqliteOptions options);
  ~SqliteSessionBackend() override;

  absl::Status CreateWithin(absl::string_view name, absl::string_view bytes,
                            int64_t max_sessions) override;
  absl::StatusOr<int64_t> Version(absl::string_view name) override;
  absl::StatusOr<VersionedBytes> Read(absl::string_view name) override;
  absl::StatusOr<int64_t> Write(absl::string_view name, absl::string_view bytes,
                                int64_t expected_version) override;
  absl::Status Delete(absl::string_view name) override;
  absl::StatusOr<NamePage> List(int page_size, absl::string_view after_name) override;
  absl::StatusOr<int64_t> Count() override;
  std::string Describe() const override { return "sqlite:" + options_.path; }

 private:
  // The statements, prepared once.
  enum Statement {
    kInsert,
    kSelectVersion,
    kSelectValue,
    kUpdate,
    kDelete,
    kList,
    kCount,
    kBegin,
    kCommit,
    kRollback,
    kStatementCount
  };

  class Use;

  SqliteSessionBackend(SqliteOptions options, sqlite3* db);
  absl::Status Prepare();
  // SQLite's result code `code` of `what` as a status naming the store.
  absl::Status Failure(int code, absl::string_view what) const ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  // Runs a statement with no rows.
  absl::Status Run(Statement statement, absl::string_view what) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);
  // The version of `name`, or 0 when there is none.
  absl::StatusOr<int64_t> CurrentVersion(absl::string_view name) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_);

  const SqliteOptions options_;
  mutable std::mutex mutex_;
  sqlite3* const db_;
  sqlite3_stmt* statements_[kStatementCount] ABSL_GUARDED_BY(mutex_) = {};
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SQLITE_SESSION_BACKEND_H_
