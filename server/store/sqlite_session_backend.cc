#include "server/store/sqlite_session_backend.h"

#include <sqlite3.h>

#include <utility>

#include "absl/strings/str_cat.h"
#include "server/store/session_store_errors.h"

namespace rbplan::server {
namespace {

// The schema. `version` starts at 1 and grows by one per write. A rowid
// table (not WITHOUT ROWID): values are kilobytes, and SQLite keeps large
// rows best out of the index's pages.
constexpr char kSchema[] =
    "CREATE TABLE IF NOT EXISTS rbplan_sessions ("
    "  name TEXT PRIMARY KEY NOT NULL,"
    "  version INTEGER NOT NULL,"
    "  value BLOB NOT NULL"
    ")";

constexpr const char* kStatementSql[] = {
    "INSERT INTO rbplan_sessions (name, version, value) VALUES (?1, 1, ?2)",
    "SELECT version FROM rbplan_sessions WHERE name = ?1",
    "SELECT version, value FROM rbplan_sessions WHERE name = ?1",
    "UPDATE rbplan_sessions SET version = version + 1, value = ?2 WHERE name = ?1 AND version = ?3",
    "DELETE FROM rbplan_sessions WHERE name = ?1",
    "SELECT name FROM rbplan_sessions WHERE name > ?1 ORDER BY name LIMIT ?2",
    "SELECT COUNT(*) FROM rbplan_sessions",
    "BEGIN IMMEDIATE",
    "COMMIT",
    "ROLLBACK",
};

void BindText(sqlite3_stmt* statement, int index, absl::string_view text) {
  sqlite3_bind_text(statement, index, text.data(), static_cast<int>(text.size()), SQLITE_TRANSIENT);
}

void BindBlob(sqlite3_stmt* statement, int index, absl::string_view bytes) {
  sqlite3_bind_blob(statement, index, bytes.data(), static_cast<int>(bytes.size()),
                    SQLITE_TRANSIENT);
}

}  // namespace

// A prepared statement in use: reset when it goes out of scope, so that no
// statement keeps a read transaction open between calls (which would pin
// this connection to an old snapshot of the file and hold the WAL back).
class SqliteSessionBackend::Use {
 public:
  explicit Use(sqlite3_stmt* statement) : statement_(statement) {
    sqlite3_clear_bindings(statement_);
  }
  ~Use() { sqlite3_reset(statement_); }
  Use(const Use&) = delete;
  Use& operator=(const Use&) = delete;
  sqlite3_stmt* get() const { return statement_; }

 private:
  sqlite3_stmt* const statement_;
};

absl::StatusOr<std::unique_ptr<SqliteSessionBackend>> SqliteSessionBackend::Open(
    SqliteOptions options) {
  sqlite3* db = nullptr;
  const int opened =
      sqlite3_open_v2(options.path.c_str(), &db,
                      SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX, nullptr);
  if (opened != SQLITE_OK) {
    absl::Status status = absl::UnavailableError(
        absl::StrCat("session store sqlite:", options.path, ": cannot open the file: ",
                     db != nullptr ? sqlite3_errmsg(db) : sqlite3_errstr(opened)));
    sqlite3_close(db);
    return status;
  }
  sqlite3_busy_timeout(db, static_cast<int>(absl::ToInt64Milliseconds(options.busy_timeout)));
  const std::string setup = absl::StrCat(
      "PRAGMA journal_mode = WAL; PRAGMA synchronous = ",
      options.sync_every_commit ? "FULL" : "NORMAL", "; ", kSchema, ";");
  char* error = nullptr;
  if (sqlite3_exec(db, setup.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
    absl::Status status = absl::UnavailableError(absl::StrCat(
        "session store sqlite:", options.path, ": cannot set up the database: ",
        error != nullptr ? error : "unknown error"));
    sqlite3_free(error);
    sqlite3_close(db);
    return status;
  }
  std::unique_ptr<SqliteSessionBackend> backend(new SqliteSessionBackend(std::move(options), db));
  if (absl::Status status = backend->Prepare(); !status.ok()) return status;
  return backend;
}

SqliteSessionBackend::SqliteSessionBackend(SqliteOptions options, sqlite3* db)
    : options_(std::move(options)), db_(db) {}

SqliteSessionBackend::~SqliteSessionBackend() {
  std::lock_guard lock(mutex_);
  for (sqlite3_stmt* statement : statements_) sqlite3_finalize(statement);
  sqlite3_close(db_);
}

absl::Status SqliteSessionBackend::Prepare() {
  std::lock_guard lock(mutex_);
  for (int i = 0; i < kStatementCount; ++i) {
    const int code = sqlite3_prepare_v3(db_, kStatementSql[i], -1, SQLITE_PREPARE_PERSISTENT,
                                        &statements_[i], nullptr);
    if (code != SQLITE_OK) return Failure(code, "preparing its statements");
  }
  return absl::OkStatus();
}


absl::Status SqliteSessionBackend::Failure(int code, absl::string_view what) const {
  const std::string message =
      absl::StrCat("session store ", Describe(), ": ", what, ": ", sqlite3_errmsg(db_));
  switch (code & 0xff) {
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return absl::DataLossError(message);
    case SQLITE_BUSY:
    case SQLITE_LOCKED:
    case SQLITE_IOERR:
    case SQLITE_FULL:
    case SQLITE_CANTOPEN:
    case SQLITE_READONLY:
    case SQLITE_PROTOCOL:
      // The file is held by another writer past the busy timeout, the disk
      // is full or failing: worth retrying later.
      return absl::UnavailableError(message);
    default:
      return absl::InternalError(message);
  }
}

absl::Status SqliteSessionBackend::Run(Statement statement, absl::string_view what) {
  const Use use(statements_[statement]);
  const int code = sqlite3_step(use.get());
  if (code != SQLITE_DONE) return Failure(code, what);
  return absl::OkStatus();
}

absl::StatusOr<int64_t> SqliteSessionBackend::CurrentVersion(absl::string_view name) {
  const Use use(statements_[kSelectVersion]);
  sqlite3_stmt* select = use.get();
  BindText(select, 1, name);
  const int code = sqlite3_step(select);
  if (code == SQLITE_ROW) return sqlite3_column_int64(select, 0);
  if (code == SQLITE_DONE) return 0;
  return Failure(code, "reading a version");
}

absl::Status SqliteSessionBackend::CreateWithin(absl::string_view name, absl::string_view bytes,
                                                int64_t max_sessions) {
  std::lock_guard lock(mutex_);
  // The count and the insert in one write transaction: every process on the
  // file sees one count (BEGIN IMMEDIATE takes the write lock first).
  if (absl::Status begun = Run(kBegin, "starting a create"); !begun.ok()) return begun;
  const auto roll_back = [this](absl::Status status) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    const Use use(statements_[kRollback]);
    sqlite3_step(use.get());
    return status;
  };
  {
    const Use use(statements_[kCount]);
    const int code = sqlite3_step(use.get());
    if (code != SQLITE_ROW) return roll_back(Failure(code, "counting sessions"));
    if (sqlite3_column_int64(use.get(), 0) >= max_sessions) {
      return roll_back(SessionLimitReached(max_sessions));
    }
  }
  {
    const Use use(statements_[kInsert]);
    sqlite3_stmt* insert = use.get();
    BindText(insert, 1, name);
    BindBlob(insert, 2, bytes);
    const int code = sqlite3_step(insert);
    if (code != SQLITE_DONE) {
      if (code == SQLITE_CONSTRAINT ||
          sqlite3_extended_errcode(db_) == SQLITE_CONSTRAINT_PRIMARYKEY) {
        return roll_back(SessionAlreadyExists(name));
      }
      return roll_back(Failure(code, "creating a session"));
    }
  }
  if (absl::Status committed = Run(kCommit, "committing a create"); !committed.ok()) {
    return roll_back(committed);
  }
  return absl::OkStatus();
}

absl::StatusOr<int64_t> SqliteSessionBackend::Version(absl::string_view name) {
  std::lock_guard lock(mutex_);
  absl::StatusOr<int64_t> version = CurrentVersion(name);
  if (version.ok() && *version == 0) return SessionNotFound(name);
  return version;
}

absl::StatusOr<VersionedBytes> SqliteSessionBackend::Read(absl::string_view name) {
  std::lock_guard lock(mutex_);
  const Use use(statements_[kSelectValue]);
  sqlite3_stmt* select = use.get();
  BindText(select, 1, name);
  const int code = sqlite3_step(select);
  if (code == SQLITE_DONE) return SessionNotFound(name);
  if (code != SQLITE_ROW) return Failure(code, "reading a session");
  VersionedBytes value;
  value.version = sqlite3_column_int64(select, 0);
  const void* blob = sqlite3_column_blob(select, 1);
  value.bytes.assign(static_cast<const char*>(blob),
                     static_cast<size_t>(sqlite3_column_bytes(select, 1)));
  return value;
}

absl::StatusOr<int64_t> SqliteSessionBackend::Write(absl::string_view name,
                                                    absl::string_view bytes,
                                                    int64_t expected_version) {
  std::lock_guard lock(mutex_);
  // The compare-and-set and, when it does not match, the read that says
  // why, in one write transaction: no other writer can come between.
  if (absl::Status begun = Run(kBegin, "starting a write"); !begun.ok()) return begun;
  const auto roll_back = [this](absl::Status status) ABSL_EXCLUSIVE_LOCKS_REQUIRED(mutex_) {
    const Use use(statements_[kRollback]);
    sqlite3_step(use.get());
    return status;
  };
  int changed;
  {
    const Use use(statements_[kUpdate]);
    sqlite3_stmt* update = use.get();
    BindText(update, 1, name);
    BindBlob(update, 2, bytes);
    sqlite3_bind_int64(update, 3, expected_version);
    if (const int code = sqlite3_step(update); code != SQLITE_DONE) {
      return roll_back(Failure(code, "writing a session"));
    }
    changed = sqlite3_changes(db_);
  }
  if (changed == 0) {
    absl::StatusOr<int64_t> current = CurrentVersion(name);
    if (!current.ok()) return roll_back(current.status());
    return roll_back(*current == 0 ? SessionNotFound(name)
                                   : SessionModifiedConcurrently(name, *current, expected_version));
  }
  if (absl::Status committed = Run(kCommit, "committing a write"); !committed.ok()) {
    return roll_back(committed);
  }
  return expected_version + 1;
}

absl::Status SqliteSessionBackend::Delete(absl::string_view name) {
  std::lock_guard lock(mutex_);
  const Use use(statements_[kDelete]);
  sqlite3_stmt* remove = use.get();
  BindText(remove, 1, name);
  if (const int code = sqlite3_step(remove); code != SQLITE_DONE) {
    return Failure(code, "deleting a session");
  }
  if (sqlite3_changes(db_) == 0) return SessionNotFound(name);
  return absl::OkStatus();
}

absl::StatusOr<NamePage> SqliteSessionBackend::List(int page_size, absl::string_view after_name) {
  std::lock_guard lock(mutex_);
  const Use use(statements_[kList]);
  sqlite3_stmt* list = use.get();
  BindText(list, 1, after_name);
  // One more than asked, to know whether more follow.
  sqlite3_bind_int64(list, 2, int64_t{page_size} + 1);
  NamePage page;
  int code;
  while ((code = sqlite3_step(list)) == SQLITE_ROW) {
    if (static_cast<int>(page.names.size()) == page_size) {
      page.more = true;
      break;
    }
    page.names.emplace_back(reinterpret_cast<const char*>(sqlite3_column_text(list, 0)),
                            static_cast<size_t>(sqlite3_column_bytes(list, 0)));
  }
  if (code != SQLITE_ROW && code != SQLITE_DONE) return Failure(code, "listing sessions");
  return page;
}

absl::StatusOr<int64_t> SqliteSessionBackend::Count() {
  std::lock_guard lock(mutex_);
  const Use use(statements_[kCount]);
  sqlite3_stmt* count = use.get();
  const int code = sqlite3_step(count);
  if (code != SQLITE_ROW) return Failure(code, "counting sessions");
  return sqlite3_column_int64(count, 0);
}

}  // namespace rbplan::server
