#include "server/store/redis_session_backend.h"

#include <hiredis/hiredis.h>
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <condition_variable>
#include <cstring>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/string_view.h"
#include "server/store/crc32c.h"
#include "server/store/redis_connection.h"
#include "server/store/session_store_errors.h"

namespace rbplan::server {
namespace {

// The Lua scripts. Each check-and-write runs as one script so that Redis
// applies it atomically: no other client's command comes between the check
// and the write, whichever replica sent it.
//
// Keys (key_prefix P):
//   P "session:" NAME  hash {version, value}; PEXPIRE'd by the idle TTL
//   P "names"          sorted set of every NAME, all scores 0, so that
//                      ZRANGEBYLEX lists them in byte order
//   P "expiry"         sorted set NAME -> deadline in ms of Redis' own TIME
//                      (idle TTL only), so that Count is exact: Redis drops
//                      an expired hash by itself but not its set entries
//
// A name whose hash has expired is pruned from both sets when a script comes
// across it. ARGV "ttl" is the idle TTL in ms as a decimal integer, "0" for
// none.
constexpr char kPrelude[] = R"lua(
local function now_ms()
  local t = redis.call('TIME')
  return tonumber(t[1]) * 1000 + math.floor(tonumber(t[2]) / 1000)
end
-- A use of the session: it lives for 1.5 idle TTLs more. A read does so only
-- once less than one TTL is left, so that most reads write nothing (and with
-- appendfsync always cost no fsync): a session goes between 1 and 1.5 TTLs
-- after its last use.
local function touch(hash, expiry, name, ttl)
  local t = tonumber(ttl)
  if t > 0 then
    local lease = math.floor(t * 3 / 2)
    redis.call('PEXPIRE', hash, lease)
    redis.call('ZADD', expiry, string.format('%d', now_ms() + lease), name)
  end
end
local function touch_if_due(hash, expiry, name, ttl)
  local t = tonumber(ttl)
  if t > 0 and redis.call('PTTL', hash) < t then touch(hash, expiry, name, ttl) end
end
local function forget(names, expiry, name)
  redis.call('ZREM', names, name)
  redis.call('ZREM', expiry, name)
end
-- The number of sessions. With an idle TTL, the expiry set holds exactly the
-- live sessions once the entries past their deadline are dropped (with their
-- names; a hash still there a millisecond past its deadline stays counted).
local function live_count(names, expiry, prefix, ttl)
  if tonumber(ttl) > 0 then
    local expired = redis.call('ZRANGEBYSCORE', expiry, '-inf', string.format('%d', now_ms()))
    for _, name in ipairs(expired) do
      if redis.call('EXISTS', prefix .. name) == 0 then forget(names, expiry, name) end
    end
    return redis.call('ZCARD', expiry)
  end
  return redis.call('ZCARD', names)
end
)lua";

// KEYS: hash, names, expiry. ARGV: name, value, ttl, session key prefix,
// max_sessions, checksum. 1: created; 0: the name is taken; -1: the store
// holds max_sessions sessions (counted by the same script, so that replicas
// on one Redis share one count).
constexpr char kCreate[] = R"lua(
if redis.call('EXISTS', KEYS[1]) == 1 then return 0 end
if live_count(KEYS[2], KEYS[3], ARGV[4], ARGV[3]) >= tonumber(ARGV[5]) then return -1 end
redis.call('HSET', KEYS[1], 'version', '1', 'value', ARGV[2], 'checksum', ARGV[6])
redis.call('ZADD', KEYS[2], 0, ARGV[1])
touch(KEYS[1], KEYS[3], ARGV[1], ARGV[3])
return 1
)lua";

// KEYS: hash, names, expiry. ARGV: name, ttl.
// {version, checksum} (checksum "" for a value written before checksums
// were kept), or nil when there is none.
constexpr char kVersion[] = R"lua(
local stamp = redis.call('HMGET', KEYS[1], 'version', 'checksum')
if not stamp[1] then
  forget(KEYS[2], KEYS[3], ARGV[1])
  return false
end
touch_if_due(KEYS[1], KEYS[3], ARGV[1], ARGV[2])
return {tonumber(stamp[1]), stamp[2] or ''}
)lua";

// KEYS: hash, names, expiry. ARGV: name, ttl.
// {version, value}, or nil when there is none.
constexpr char kRead[] = R"lua(
local stored = redis.call('HMGET', KEYS[1], 'version', 'value')
if not stored[1] then
  forget(KEYS[2], KEYS[3], ARGV[1])
  return false
end
touch_if_due(KEYS[1], KEYS[3], ARGV[1], ARGV[2])
return {tonumber(stored[1]), stored[2] or ''}
)lua";

// KEYS: hash, names, expiry. ARGV: name, value, expected version, ttl,
// checksum.
// {1, new version}: written; {0, 0}: not found; {-1, current version}: the
// version did not match. Nothing is written unless the version matches.
constexpr char kWrite[] = R"lua(
local version = redis.call('HGET', KEYS[1], 'version')
if not version then
  forget(KEYS[2], KEYS[3], ARGV[1])
  return {0, 0}
end
if version ~= ARGV[3] then return {-1, tonumber(version)} end
redis.call('HSET', KEYS[1], 'value', ARGV[2], 'checksum', ARGV[5])
local written = redis.call('HINCRBY', KEYS[1], 'version', 1)
touch(KEYS[1], KEYS[3], ARGV[1], ARGV[4])
return {1, written}
)lua";

// KEYS: hash, names, expiry. ARGV: name.
// 1: deleted; 0: there was none.
constexpr char kDelete[] = R"lua(
local deleted = redis.call('DEL', KEYS[1])
forget(KEYS[2], KEYS[3], ARGV[1])
return deleted
)lua";

// KEYS: names, expiry. ARGV: session key prefix, start ("-" or "(" AFTER),
// wanted. Up to `wanted` names whose hash exists, from `start` on in byte
// order; names whose hash is gone are pruned on the way.
constexpr char kList[] = R"lua(
local listed = {}
local start = ARGV[2]
local wanted = tonumber(ARGV[3])
while #listed < wanted do
  local batch = redis.call('ZRANGEBYLEX', KEYS[1], start, '+', 'LIMIT', 0, wanted - #listed)
  if #batch == 0 then break end
  for _, name in ipairs(batch) do
    if redis.call('EXISTS', ARGV[1] .. name) == 1 then
      listed[#listed + 1] = name
    else
      forget(KEYS[1], KEYS[2], name)
    end
  end
  start = '(' .. batch[#batch]
end
return listed
)lua";

// KEYS: names, expiry. ARGV: session key prefix, ttl. The number of
// sessions (live_count).
constexpr char kCount[] = R"lua(
return live_count(KEYS[1], KEYS[2], ARGV[1], ARGV[2])
)lua";

enum Script {
  kCreateScript,
  kVersionScript,
  kReadScript,
  kWriteScript,
  kDeleteScript,
  kListScript,
  kCountScript,
  kScriptCount
};

std::array<std::string, kScriptCount> ScriptSources() {
  std::array<std::string, kScriptCount> sources;
  const char* bodies[kScriptCount] = {kCreate, kVersion, kRead, kWrite, kDelete, kList, kCount};
  for (int i = 0; i < kScriptCount; ++i) sources[i] = absl::StrCat(kPrelude, bodies[i]);
  return sources;
}

using Reply = RedisReply;

// OpenSSL writes to its socket with write(2): a write to a connection that
// Redis has closed raises SIGPIPE, which would end the process (plain
// connections send with MSG_NOSIGNAL). Blocks it in this thread for the
// scope and discards one raised meanwhile (it is directed at the writing
// thread), without touching the process' signal dispositions.
class SigpipeBlock {
 public:
  SigpipeBlock() {
    sigemptyset(&pipe_);
    sigaddset(&pipe_, SIGPIPE);
    pthread_sigmask(SIG_BLOCK, &pipe_, &previous_);
    sigset_t pending;
    sigemptyset(&pending);
    sigpending(&pending);
    was_pending_ = sigismember(&pending, SIGPIPE) == 1;
  }
  ~SigpipeBlock() {
    if (!was_pending_) {
      const timespec no_wait{0, 0};
      while (sigtimedwait(&pipe_, nullptr, &no_wait) == SIGPIPE) {
      }
    }
    pthread_sigmask(SIG_SETMASK, &previous_, nullptr);
  }
  SigpipeBlock(const SigpipeBlock&) = delete;
  SigpipeBlock& operator=(const SigpipeBlock&) = delete;

 private:
  sigset_t pipe_;
  sigset_t previous_;
  bool was_pending_ = false;
};

// Error replies that mean "not now" rather than "wrong": Redis loading its
// data after a restart, a script running too long, a replica that cannot
// take writes, memory or disk trouble.
bool IsTransientError(absl::string_view error) {
  for (const absl::string_view prefix : {"LOADING", "BUSY", "MASTERDOWN", "READONLY", "TRYAGAIN",
                                         "CLUSTERDOWN", "NOREPLICAS", "MISCONF", "OOM"}) {
    if (absl::StartsWith(error, prefix) &&
        (error.size() == prefix.size() || error[prefix.size()] == ' ')) {
      return true;
    }
  }
  return false;
}

std::string HostPort(const RedisEndpoint& endpoint) {
  const bool ipv6 = endpoint.host.find(':') != std::string::npos;
  return absl::StrCat(ipv6 ? "[" : "", endpoint.host, ipv6 ? "]" : "", ":", endpoint.port);
}

// The store as --store names it (never the password).
std::string DescribeStore(const RedisOptions& options) {
  const std::string user = options.username.empty() ? "" : absl::StrCat(options.username, "@");
  if (!options.sentinels.empty()) {
    std::vector<std::string> sentinels;
    for (const RedisEndpoint& sentinel : options.sentinels) sentinels.push_back(HostPort(sentinel));
    return absl::StrCat(options.tls ? "rediss-sentinel://" : "redis-sentinel://", user,
                        absl::StrJoin(sentinels, ","), "/", options.master_name, "/",
                        options.database);
  }
  return absl::StrCat(options.tls ? "rediss://" : "redis://", user,
                      HostPort({options.host, options.port}), "/", options.database);
}

std::string ReplyText(const redisReply& reply) { return std::string(reply.str, reply.len); }

}  // namespace

absl::Status RedisOptions::Validate() const {
  if (!sentinels.empty() && master_name.empty()) {
    return absl::InvalidArgumentError("--store: Sentinels need the master's name");
  }
  if (wait_replicas < 0) {
    return absl::InvalidArgumentError("--store-wait-replicas: must be >= 0");
  }
  if (wait_replicas > 0 && !(wait_timeout > absl::ZeroDuration() && wait_timeout < timeout)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--store-wait-timeout: must be > 0 and below --store-timeout (",
        absl::FormatDuration(timeout), "), which bounds the round trip it is part of"));
  }
  if (!username.empty() && password.empty()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "--store: the user ", username,
        " needs a password (--store-password-file or $RBPLAN_STORE_PASSWORD)"));
  }
  return absl::OkStatus();
}

class RedisSessionBackend::Impl {
 public:
  // A script's reply and, when the call waited for replicas, how many
  // acknowledged the write (WAIT's answer).
  struct Answer {
    Reply reply;
    int64_t replicas = -1;
  };

  Impl(RedisOptions options, std::shared_ptr<const RedisTlsContext> tls)
      : options_(std::move(options)),
        tls_(std::move(tls)),
        description_(DescribeStore(options_)),
        session_prefix_(absl::StrCat(options_.key_prefix, "session:")),
        names_key_(absl::StrCat(options_.key_prefix, "names")),
        expiry_key_(absl::StrCat(options_.key_prefix, "expiry")),
        ttl_ms_(
            options_.idle_ttl > absl::ZeroDuration()
                ? absl::StrCat(std::max<int64_t>(absl::ToInt64Milliseconds(options_.idle_ttl), 1))
                : "0"),
        wait_ms_(absl::StrCat(std::max<int64_t>(absl::ToInt64Milliseconds(options_.wait_timeout), 1))),
        sources_(ScriptSources()),
        idle_(static_cast<size_t>(std::max(options_.connections, 1))) {}

  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // Makes the first connection, which loads the scripts and learns their
  // SHA1s, and keeps it in the pool.
  absl::Status Start() {
    const SigpipeBlock block;
    Lease lease(this);
    absl::StatusOr<std::unique_ptr<RedisConnection>> connection = MakeConnection(&shas_);
    if (!connection.ok()) return connection.status();
    lease.connection = *std::move(connection);
    return absl::OkStatus();
  }

  bool expires() const { return ttl_ms_ != "0"; }
  const std::string& description() const { return description_; }
  const std::string& ttl_ms() const { return ttl_ms_; }
  std::string SessionKey(absl::string_view name) const {
    return absl::StrCat(session_prefix_, name);
  }
  const std::string& session_prefix() const { return session_prefix_; }
  const std::string& names_key() const { return names_key_; }
  const std::string& expiry_key() const { return expiry_key_; }

  // Runs `script` on a connection of the pool: EVALSHA, and EVAL when Redis
  // has forgotten the script (restarted, SCRIPT FLUSH) since this
  // connection loaded it. The reply is never an error reply. `writes`: the
  // script may write, and with wait_replicas > 0 a WAIT goes in the same
  // round trip (its answer in Answer::replicas; CheckReplicated judges it).
  absl::StatusOr<Answer> Run(Script script, std::initializer_list<absl::string_view> keys,
                             std::initializer_list<absl::string_view> args, absl::string_view what,
                             bool writes = false) {
    const SigpipeBlock block;
    Lease lease(this);
    std::unique_ptr<RedisConnection>& connection = lease.connection;
    if (connection != nullptr && connection->ClosedByPeer()) connection.reset();
    if (connection == nullptr) {
      absl::StatusOr<std::unique_ptr<RedisConnection>> made = MakeConnection(nullptr);
      if (!made.ok()) return made.status();
      connection = *std::move(made);
    }
    const std::string key_count = absl::StrCat(keys.size());
    std::vector<absl::string_view> command = {"EVALSHA", shas_[script], key_count};
    command.insert(command.end(), keys.begin(), keys.end());
    command.insert(command.end(), args.begin(), args.end());
    const bool wait = writes && options_.wait_replicas > 0;
    const std::string replicas = absl::StrCat(options_.wait_replicas);
    std::vector<std::vector<absl::string_view>> commands = {command};
    if (wait) commands.push_back({"WAIT", replicas, wait_ms_});
    absl::StatusOr<std::vector<Reply>> replies = connection->Pipeline(commands);
    if (replies.ok() && IsError(*replies->front(), "NOSCRIPT")) {
      // EVAL also puts the script back in Redis' cache for the next EVALSHA.
      commands[0][0] = "EVAL";
      commands[0][1] = sources_[script];
      replies = connection->Pipeline(commands);
    }
    if (!replies.ok()) return Failure(replies.status(), what);
    Answer answer;
    answer.reply = std::move(replies->front());
    if (answer.reply->type == REDIS_REPLY_ERROR) {
      // A master that became a replica (a failover this process has not
      // seen): the next call connects again, through the Sentinels.
      if (IsError(*answer.reply, "READONLY") || IsError(*answer.reply, "MASTERDOWN")) {
        connection.reset();
      }
      return ErrorReply(ReplyText(*answer.reply), what);
    }
    if (wait) {
      const redisReply& waited = *replies->back();
      if (waited.type != REDIS_REPLY_INTEGER) return Unexpected(waited, "waiting for replicas");
      answer.replicas = static_cast<int64_t>(waited.integer);
    }
    return answer;
  }

  // OK when the write the answer reports reached the replicas asked for
  // (--store-wait-replicas); else UNAVAILABLE: the master has it, and a
  // failover before a replica does would lose it. The session manager takes
  // this as an answer lost (the write may or may not stay).
  absl::Status CheckReplicated(const Answer& answer, absl::string_view what) const {
    if (options_.wait_replicas <= 0 || answer.replicas >= options_.wait_replicas) {
      return absl::OkStatus();
    }
    return absl::UnavailableError(absl::StrCat(
        "session store ", description_, ": ", what, ": written on the master, but ",
        answer.replicas, " of the ", options_.wait_replicas, " replicas asked for (",
        "--store-wait-replicas) acknowledged it within ",
        absl::FormatDuration(options_.wait_timeout),
        "; a failover before they have it would lose it"));
  }

  absl::Status Unexpected(const redisReply& reply, absl::string_view what) const {
    return absl::InternalError(absl::StrCat("session store ", description_, ": ", what,
                                            ": unexpected reply of type ", reply.type));
  }

 private:
  // A connection taken from the pool for one call (null: none made yet, or
  // dropped after an error), given back when the call ends.
  struct Lease {
    explicit Lease(Impl* owner) : impl(owner), connection(owner->Acquire()) {}
    ~Lease() { impl->Release(std::move(connection)); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Impl* const impl;
    std::unique_ptr<RedisConnection> connection;
  };

  static bool IsError(const redisReply& reply, absl::string_view prefix) {
    return reply.type == REDIS_REPLY_ERROR && absl::StartsWith(ReplyText(reply), prefix);
  }

  std::unique_ptr<RedisConnection> Acquire() {
    std::unique_lock lock(mutex_);
    // Every holder gives its connection back within about two timeouts
    // (connecting, one command), so this wait is bounded too.
    released_.wait(lock, [this] { return !idle_.empty(); });
    std::unique_ptr<RedisConnection> connection = std::move(idle_.back());
    idle_.pop_back();
    return connection;
  }

  // A connection that saw an I/O or protocol error is out of step with
  // Redis (a reply may still arrive): it is dropped, and made anew on the
  // next use of its slot.
  void Release(std::unique_ptr<RedisConnection> connection) {
    if (connection != nullptr && connection->broken()) connection.reset();
    {
      std::lock_guard lock(mutex_);
      // Live connections at the back, so that Acquire takes those first.
      if (connection != nullptr) {
        idle_.push_back(std::move(connection));
      } else {
        idle_.insert(idle_.begin(), nullptr);
      }
    }
    released_.notify_one();
  }

  // The master's address: the configured one, or the one the first Sentinel
  // that knows `master_name` gives (asked in order, from the last that
  // answered). UNAVAILABLE naming every Sentinel's failure otherwise.
  absl::StatusOr<RedisEndpoint> MasterAddress() {
    if (options_.sentinels.empty()) return RedisEndpoint{options_.host, options_.port};
    std::vector<std::string> failures;
    const size_t count = options_.sentinels.size();
    const size_t first = last_sentinel_.load();
    for (size_t k = 0; k < count; ++k) {
      const size_t i = (first + k) % count;
      const RedisEndpoint& sentinel = options_.sentinels[i];
      absl::StatusOr<std::unique_ptr<RedisConnection>> connection =
          RedisConnection::Open(sentinel.host, sentinel.port, tls_, options_.timeout);
      if (!connection.ok()) {
        failures.push_back(std::string(connection.status().message()));
        continue;
      }
      absl::StatusOr<Reply> reply = (*connection)->Command(
          {"SENTINEL", "get-master-addr-by-name", options_.master_name});
      if (!reply.ok()) {
        failures.push_back(std::string(reply.status().message()));
        continue;
      }
      const redisReply& got = **reply;
      if (got.type == REDIS_REPLY_ARRAY && got.elements == 2 &&
          got.element[0]->type == REDIS_REPLY_STRING &&
          got.element[1]->type == REDIS_REPLY_STRING) {
        RedisEndpoint master;
        master.host = ReplyText(*got.element[0]);
        if (absl::SimpleAtoi(ReplyText(*got.element[1]), &master.port)) {
          last_sentinel_.store(i);
          return master;
        }
      }
      failures.push_back(absl::StrCat(
          HostPort(sentinel), ": ",
          got.type == REDIS_REPLY_ERROR ? ReplyText(got)
          : got.type == REDIS_REPLY_NIL
              ? absl::StrCat("knows no master named ", options_.master_name)
              : absl::StrCat("unexpected reply of type ", got.type)));
    }
    return absl::UnavailableError(absl::StrCat("session store ", description_,
                                               ": no Sentinel gave the master's address: ",
                                               absl::StrJoin(failures, "; ")));
  }

  // Connects (to the master, through the Sentinels when there are), logs in
  // (AUTH), SELECTs the database, loads the scripts and, behind Sentinels,
  // checks that the server is the master (ROLE): one round trip for all of
  // these. `shas`, when not null, gets the scripts' SHA1s.
  absl::StatusOr<std::unique_ptr<RedisConnection>> MakeConnection(
      std::array<std::string, kScriptCount>* shas) {
    absl::StatusOr<RedisEndpoint> master = MasterAddress();
    if (!master.ok()) return master.status();
    absl::StatusOr<std::unique_ptr<RedisConnection>> connection =
        RedisConnection::Open(master->host, master->port, tls_, options_.timeout);
    if (!connection.ok()) return Failure(connection.status(), "connecting");
    const std::string database = absl::StrCat(options_.database);
    std::vector<std::vector<absl::string_view>> commands;
    const bool auth = !options_.password.empty();
    if (auth) {
      if (options_.username.empty()) {
        commands.push_back({"AUTH", options_.password});
      } else {
        commands.push_back({"AUTH", options_.username, options_.password});
      }
    }
    commands.push_back({"SELECT", database});
    for (const std::string& source : sources_) commands.push_back({"SCRIPT", "LOAD", source});
    const bool check_role = !options_.sentinels.empty();
    if (check_role) commands.push_back({"ROLE"});
    absl::StatusOr<std::vector<Reply>> replies = (*connection)->Pipeline(commands);
    if (!replies.ok()) return Failure(replies.status(), "connecting");
    size_t next = 0;
    if (auth) {
      const redisReply& reply = *(*replies)[next++];
      if (reply.type == REDIS_REPLY_ERROR) {
        // WRONGPASS, NOAUTH, ...: the credentials, not the network. The
        // rest of the pipeline ran unauthenticated and failed too.
        return absl::PermissionDeniedError(absl::StrCat(
            "session store ", description_, ": logging in",
            options_.username.empty() ? "" : absl::StrCat(" as ", options_.username), ": ",
            ReplyText(reply)));
      }
    }
    {
      const redisReply& reply = *(*replies)[next++];
      if (reply.type == REDIS_REPLY_ERROR) {
        return ErrorReply(ReplyText(reply), absl::StrCat("selecting database ", database));
      }
      if (reply.type != REDIS_REPLY_STATUS) return Unexpected(reply, "selecting a database");
    }
    for (int i = 0; i < kScriptCount; ++i) {
      const redisReply& reply = *(*replies)[next++];
      if (reply.type == REDIS_REPLY_ERROR) return ErrorReply(ReplyText(reply), "loading its scripts");
      if (reply.type != REDIS_REPLY_STRING) return Unexpected(reply, "loading its scripts");
      if (shas != nullptr) (*shas)[i] = ReplyText(reply);
    }
    if (check_role) {
      const redisReply& reply = *(*replies)[next++];
      if (reply.type != REDIS_REPLY_ARRAY || reply.elements == 0 ||
          reply.element[0]->type != REDIS_REPLY_STRING) {
        return Unexpected(reply, "asking the server's role");
      }
      if (const std::string role = ReplyText(*reply.element[0]); role != "master") {
        // Sentinel has not promoted a new master yet, or named one that
        // has since been demoted: a failover in progress.
        return absl::UnavailableError(absl::StrCat(
            "session store ", description_, ": ", HostPort(*master),
            " is not the master of ", options_.master_name, " (its role: ", role,
            "): a failover in progress"));
      }
    }
    return connection;
  }

  // A connection's failure, named with the store and what was being done.
  absl::Status Failure(const absl::Status& status, absl::string_view what) const {
    return absl::Status(status.code(), absl::StrCat("session store ", description_, ": ", what,
                                                    ": ", status.message()));
  }

  absl::Status ErrorReply(absl::string_view error, absl::string_view what) const {
    const std::string message =
        absl::StrCat("session store ", description_, ": ", what, ": ", error);
    if (IsTransientError(error)) return absl::UnavailableError(message);
    if (absl::StartsWith(error, "NOAUTH") || absl::StartsWith(error, "WRONGPASS") ||
        absl::StartsWith(error, "NOPERM")) {
      return absl::PermissionDeniedError(message);
    }
    return absl::InternalError(message);
  }

  const RedisOptions options_;
  const std::shared_ptr<const RedisTlsContext> tls_;  // null: plain TCP
  const std::string description_;
  const std::string session_prefix_;
  const std::string names_key_;
  const std::string expiry_key_;
  const std::string ttl_ms_;
  const std::string wait_ms_;
  const std::array<std::string, kScriptCount> sources_;
  // Set by Start(), before the backend is shared; the same for every
  // connection (a script's SHA1 is that of its text).
  std::array<std::string, kScriptCount> shas_;
  // The Sentinel that last gave the master's address: asked first.
  std::atomic<size_t> last_sentinel_{0};

  std::mutex mutex_;
  std::condition_variable released_;
  // The free slots of the pool: live connections and null for slots whose
  // connection is still to be made. guarded by mutex_
  std::vector<std::unique_ptr<RedisConnection>> idle_;
};

absl::StatusOr<std::unique_ptr<RedisSessionBackend>> RedisSessionBackend::Connect(
    RedisOptions options) {
  if (absl::Status valid = options.Validate(); !valid.ok()) return valid;
  std::shared_ptr<const RedisTlsContext> tls;
  if (options.tls.has_value()) {
    absl::StatusOr<std::shared_ptr<const RedisTlsContext>> made = RedisTlsContext::Create(*options.tls);
    if (!made.ok()) return made.status();
    tls = *std::move(made);
  }
  auto impl = std::make_unique<Impl>(std::move(options), std::move(tls));
  if (absl::Status started = impl->Start(); !started.ok()) return started;
  return std::unique_ptr<RedisSessionBackend>(new RedisSessionBackend(std::move(impl)));
}

RedisSessionBackend::RedisSessionBackend(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

RedisSessionBackend::~RedisSessionBackend() = default;

absl::Status RedisSessionBackend::CreateWithin(absl::string_view name, absl::string_view bytes,
                                               int64_t max_sessions) {
  constexpr absl::string_view kWhat = "creating a session";
  const std::string key = impl_->SessionKey(name);
  const std::string max = absl::StrCat(max_sessions);
  absl::StatusOr<Impl::Answer> answer =
      impl_->Run(kCreateScript, {key, impl_->names_key(), impl_->expiry_key()},
                 {name, bytes, impl_->ttl_ms(), impl_->session_prefix(), max,
                  absl::StrCat(Crc32c(bytes))},
                 kWhat,
                 /*writes=*/true);
  if (!answer.ok()) return answer.status();
  const redisReply& got = *answer->reply;
  if (got.type != REDIS_REPLY_INTEGER) return impl_->Unexpected(got, kWhat);
  if (got.integer == 0) return SessionAlreadyExists(name);
  if (got.integer < 0) return SessionLimitReached(max_sessions);
  return impl_->CheckReplicated(*answer, kWhat);
}

absl::StatusOr<int64_t> RedisSessionBackend::Version(absl::string_view name) {
  absl::StatusOr<ValueStamp> stamp = Stamp(name);
  if (!stamp.ok()) return stamp.status();
  return stamp->version;
}

absl::StatusOr<ValueStamp> RedisSessionBackend::Stamp(absl::string_view name) {
  constexpr absl::string_view kWhat = "reading a version";
  const std::string key = impl_->SessionKey(name);
  absl::StatusOr<Impl::Answer> answer =
      impl_->Run(kVersionScript, {key, impl_->names_key(), impl_->expiry_key()},
                 {name, impl_->ttl_ms()}, kWhat);
  if (!answer.ok()) return answer.status();
  const redisReply& got = *answer->reply;
  if (got.type == REDIS_REPLY_NIL) return SessionNotFound(name);
  if (got.type != REDIS_REPLY_ARRAY || got.elements != 2 ||
      got.element[0]->type != REDIS_REPLY_INTEGER || got.element[1]->type != REDIS_REPLY_STRING) {
    return impl_->Unexpected(got, kWhat);
  }
  ValueStamp stamp;
  stamp.version = static_cast<int64_t>(got.element[0]->integer);
  const absl::string_view checksum(got.element[1]->str, got.element[1]->len);
  if (uint32_t parsed = 0; !checksum.empty()) {
    if (!absl::SimpleAtoi(checksum, &parsed)) return impl_->Unexpected(got, kWhat);
    stamp.checksum = parsed;
  }
  return stamp;
}

absl::StatusOr<VersionedBytes> RedisSessionBackend::Read(absl::string_view name) {
  constexpr absl::string_view kWhat = "reading a session";
  const std::string key = impl_->SessionKey(name);
  absl::StatusOr<Impl::Answer> answer = impl_->Run(
      kReadScript, {key, impl_->names_key(), impl_->expiry_key()}, {name, impl_->ttl_ms()}, kWhat);
  if (!answer.ok()) return answer.status();
  const redisReply& got = *answer->reply;
  if (got.type == REDIS_REPLY_NIL) return SessionNotFound(name);
  if (got.type != REDIS_REPLY_ARRAY || got.elements != 2 ||
      got.element[0]->type != REDIS_REPLY_INTEGER || got.element[1]->type != REDIS_REPLY_STRING) {
    return impl_->Unexpected(got, kWhat);
  }
  VersionedBytes value;
  value.version = static_cast<int64_t>(got.element[0]->integer);
  value.bytes.assign(got.element[1]->str, got.element[1]->len);
  return value;
}

absl::StatusOr<int64_t> RedisSessionBackend::Write(absl::string_view name, absl::string_view bytes,
                                                   int64_t expected_version) {
  constexpr absl::string_view kWhat = "writing a session";
  const std::string key = impl_->SessionKey(name);
  const std::string expected = absl::StrCat(expected_version);
  absl::StatusOr<Impl::Answer> answer =
      impl_->Run(kWriteScript, {key, impl_->names_key(), impl_->expiry_key()},
                 {name, bytes, expected, impl_->ttl_ms(), absl::StrCat(Crc32c(bytes))}, kWhat,
                 /*writes=*/true);
  if (!answer.ok()) return answer.status();
  const redisReply& got = *answer->reply;
  if (got.type != REDIS_REPLY_ARRAY || got.elements != 2 ||
      got.element[0]->type != REDIS_REPLY_INTEGER || got.element[1]->type != REDIS_REPLY_INTEGER) {
    return impl_->Unexpected(got, kWhat);
  }
  const int64_t version = static_cast<int64_t>(got.element[1]->integer);
  switch (got.element[0]->integer) {
    case 1:
      if (absl::Status replicated = impl_->CheckReplicated(*answer, kWhat); !replicated.ok()) {
        return replicated;
      }
      return version;
    case 0:
      return SessionNotFound(name);
    default:
      return SessionModifiedConcurrently(name, version, expected_version);
  }
}

absl::Status RedisSessionBackend::Delete(absl::string_view name) {
  constexpr absl::string_view kWhat = "deleting a session";
  const std::string key = impl_->SessionKey(name);
  absl::StatusOr<Impl::Answer> answer = impl_->Run(
      kDeleteScript, {key, impl_->names_key(), impl_->expiry_key()}, {name}, kWhat,
      /*writes=*/true);
  if (!answer.ok()) return answer.status();
  const redisReply& got = *answer->reply;
  if (got.type != REDIS_REPLY_INTEGER) return impl_->Unexpected(got, kWhat);
  if (got.integer == 0) return SessionNotFound(name);
  return impl_->CheckReplicated(*answer, kWhat);
}

absl::StatusOr<NamePage> RedisSessionBackend::List(int page_size, absl::string_view after_name) {
  constexpr absl::string_view kWhat = "listing sessions";
  page_size = std::max(page_size, 0);
  // Exclusive of after_name; "-" is before every name.
  const std::string start = after_name.empty() ? "-" : absl::StrCat("(", after_name);
  // One more than asked, to know whether more follow.
  const std::string wanted = absl::StrCat(int64_t{page_size} + 1);
  absl::StatusOr<Impl::Answer> answer =
      impl_->Run(kListScript, {impl_->names_key(), impl_->expiry_key()},
                 {impl_->session_prefix(), start, wanted}, kWhat);
  if (!answer.ok()) return answer.status();
  const redisReply& got = *answer->reply;
  if (got.type != REDIS_REPLY_ARRAY) return impl_->Unexpected(got, kWhat);
  NamePage page;
  for (size_t i = 0; i < got.elements; ++i) {
    const redisReply& name = *got.element[i];
    if (name.type != REDIS_REPLY_STRING) return impl_->Unexpected(name, kWhat);
    if (static_cast<int>(page.names.size()) == page_size) {
      page.more = true;
      break;
    }
    page.names.emplace_back(name.str, name.len);
  }
  return page;
}

absl::StatusOr<int64_t> RedisSessionBackend::Count() {
  constexpr absl::string_view kWhat = "counting sessions";
  absl::StatusOr<Impl::Answer> answer =
      impl_->Run(kCountScript, {impl_->names_key(), impl_->expiry_key()},
                 {impl_->session_prefix(), impl_->ttl_ms()}, kWhat);
  if (!answer.ok()) return answer.status();
  const redisReply& got = *answer->reply;
  if (got.type != REDIS_REPLY_INTEGER) return impl_->Unexpected(got, kWhat);
  return static_cast<int64_t>(got.integer);
}

bool RedisSessionBackend::ExpiresIdleValues() const { return impl_->expires(); }

std::string RedisSessionBackend::Describe() const { return impl_->description(); }

}  // namespace rbplan::server
