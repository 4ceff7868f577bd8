#include "server/store/redis_session_backend.h"

#include <hiredis/hiredis.h>
#include <poll.h>
#include <pthread.h>
#include <signal.h>
#include <sys/time.h>

#include <algorithm>
#include <array>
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
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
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
// max_sessions. 1: created; 0: the name is taken; -1: the store holds
// max_sessions sessions (counted by the same script, so that replicas on one
// Redis share one count).
constexpr char kCreate[] = R"lua(
if redis.call('EXISTS', KEYS[1]) == 1 then return 0 end
if live_count(KEYS[2], KEYS[3], ARGV[4], ARGV[3]) >= tonumber(ARGV[5]) then return -1 end
redis.call('HSET', KEYS[1], 'version', '1', 'value', ARGV[2])
redis.call('ZADD', KEYS[2], 0, ARGV[1])
touch(KEYS[1], KEYS[3], ARGV[1], ARGV[3])
return 1
)lua";

// KEYS: hash, names, expiry. ARGV: name, ttl.
// The version, or nil when there is none.
constexpr char kVersion[] = R"lua(
local version = redis.call('HGET', KEYS[1], 'version')
if not version then
  forget(KEYS[2], KEYS[3], ARGV[1])
  return false
end
touch_if_due(KEYS[1], KEYS[3], ARGV[1], ARGV[2])
return tonumber(version)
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

// KEYS: hash, names, expiry. ARGV: name, value, expected version, ttl.
// {1, new version}: written; {0, 0}: not found; {-1, current version}: the
// version did not match. Nothing is written unless the version matches.
constexpr char kWrite[] = R"lua(
local version = redis.call('HGET', KEYS[1], 'version')
if not version then
  forget(KEYS[2], KEYS[3], ARGV[1])
  return {0, 0}
end
if version ~= ARGV[3] then return {-1, tonumber(version)} end
redis.call('HSET', KEYS[1], 'value', ARGV[2])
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

struct ReplyDeleter {
  void operator()(redisReply* reply) const { freeReplyObject(reply); }
};
using Reply = std::unique_ptr<redisReply, ReplyDeleter>;

// hiredis takes a zero timeout as "none": at least a millisecond.
timeval TimeoutTimeval(absl::Duration timeout) {
  return absl::ToTimeval(std::max(timeout, absl::Milliseconds(1)));
}

// hiredis writes with write(2): a write to a connection that Redis has
// closed raises SIGPIPE, which would end the process. Blocks it in this
// thread for the scope and discards one raised meanwhile (it is directed at
// the writing thread), without touching the process' signal dispositions.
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

// Whether an idle connection has been closed by Redis (a restart, its
// `timeout` setting): readable with no request outstanding means EOF or
// garbage. Checked before each use, so that a call after a restart is sent
// on a new connection rather than failing on the old one.
bool ClosedByPeer(const redisContext* context) {
  pollfd ready{context->fd, POLLIN | POLLRDHUP, 0};
  return poll(&ready, 1, 0) != 0;
}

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

std::string DescribeAddress(const RedisOptions& options) {
  const bool ipv6 = options.host.find(':') != std::string::npos;
  return absl::StrCat("redis://", ipv6 ? "[" : "", options.host, ipv6 ? "]" : "", ":", options.port,
                      "/", options.database);
}

}  // namespace

class RedisSessionBackend::Impl {
 public:
  explicit Impl(RedisOptions options)
      : options_(std::move(options)),
        description_(DescribeAddress(options_)),
        session_prefix_(absl::StrCat(options_.key_prefix, "session:")),
        names_key_(absl::StrCat(options_.key_prefix, "names")),
        expiry_key_(absl::StrCat(options_.key_prefix, "expiry")),
        ttl_ms_(
            options_.idle_ttl > absl::ZeroDuration()
                ? absl::StrCat(std::max<int64_t>(absl::ToInt64Milliseconds(options_.idle_ttl), 1))
                : "0"),
        sources_(ScriptSources()),
        idle_(static_cast<size_t>(std::max(options_.connections, 1)), nullptr) {}

  ~Impl() {
    for (redisContext* context : idle_) {
      if (context != nullptr) redisFree(context);
    }
  }

  Impl(const Impl&) = delete;
  Impl& operator=(const Impl&) = delete;

  // Makes the first connection, which loads the scripts and learns their
  // SHA1s, and keeps it in the pool.
  absl::Status Start() {
    const SigpipeBlock block;
    absl::StatusOr<redisContext*> context = MakeConnection(&shas_);
    if (!context.ok()) return context.status();
    Release(*context);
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
  // connection loaded it. The reply is never an error reply.
  absl::StatusOr<Reply> Run(Script script, std::initializer_list<absl::string_view> keys,
                            std::initializer_list<absl::string_view> args, absl::string_view what) {
    const SigpipeBlock block;
    Lease lease(this);
    redisContext*& context = lease.context;
    if (context != nullptr && (context->err != 0 || ClosedByPeer(context))) {
      redisFree(context);
      context = nullptr;
    }
    if (context == nullptr) {
      absl::StatusOr<redisContext*> made = MakeConnection(nullptr);
      if (!made.ok()) return made.status();
      context = *made;
    }
    const std::string key_count = absl::StrCat(keys.size());
    std::vector<const char*> argv;
    std::vector<size_t> lengths;
    argv.reserve(3 + keys.size() + args.size());
    lengths.reserve(argv.capacity());
    const auto add = [&](absl::string_view arg) {
      argv.push_back(arg.data());
      lengths.push_back(arg.size());
    };
    add("EVALSHA");
    add(shas_[script]);
    add(key_count);
    for (const absl::string_view key : keys) add(key);
    for (const absl::string_view arg : args) add(arg);
    Reply reply(static_cast<redisReply*>(
        redisCommandArgv(context, static_cast<int>(argv.size()), argv.data(), lengths.data())));
    if (reply != nullptr && reply->type == REDIS_REPLY_ERROR &&
        absl::StartsWith(absl::string_view(reply->str, reply->len), "NOSCRIPT")) {
      // EVAL also puts the script back in Redis' cache for the next EVALSHA.
      argv[0] = "EVAL";
      lengths[0] = 4;
      argv[1] = sources_[script].data();
      lengths[1] = sources_[script].size();
      reply.reset(static_cast<redisReply*>(
          redisCommandArgv(context, static_cast<int>(argv.size()), argv.data(), lengths.data())));
    }
    if (reply == nullptr) return ConnectionFailure(context, what);
    if (reply->type == REDIS_REPLY_ERROR) {
      return ErrorReply(absl::string_view(reply->str, reply->len), what);
    }
    return reply;
  }

  absl::Status Unexpected(const redisReply& reply, absl::string_view what) const {
    return absl::InternalError(absl::StrCat("session store ", description_, ": ", what,
                                            ": unexpected reply of type ", reply.type));
  }

 private:
  // A connection taken from the pool for one call (nullptr: none made yet,
  // or dropped after an error), given back when the call ends.
  struct Lease {
    explicit Lease(Impl* owner) : impl(owner), context(owner->Acquire()) {}
    ~Lease() { impl->Release(context); }
    Lease(const Lease&) = delete;
    Lease& operator=(const Lease&) = delete;
    Impl* const impl;
    redisContext* context;
  };

  redisContext* Acquire() {
    std::unique_lock lock(mutex_);
    // Every holder gives its connection back within about two timeouts
    // (connecting, one command), so this wait is bounded too.
    released_.wait(lock, [this] { return !idle_.empty(); });
    redisContext* context = idle_.back();
    idle_.pop_back();
    return context;
  }

  // A connection that saw an I/O or protocol error is out of step with
  // Redis (a reply may still arrive): it is dropped, and made anew on the
  // next use of its slot.
  void Release(redisContext* context) {
    if (context != nullptr && context->err != 0) {
      redisFree(context);
      context = nullptr;
    }
    {
      std::lock_guard lock(mutex_);
      // Live connections at the back, so that Acquire takes those first.
      if (context != nullptr) {
        idle_.push_back(context);
      } else {
        idle_.insert(idle_.begin(), nullptr);
      }
    }
    released_.notify_one();
  }

  // Connects, sets the command timeout, SELECTs the database and loads the
  // scripts (one round trip for all of these). `shas`, when not null, gets
  // the scripts' SHA1s.
  absl::StatusOr<redisContext*> MakeConnection(std::array<std::string, kScriptCount>* shas) {
    const timeval timeout = TimeoutTimeval(options_.timeout);
    redisContext* context = redisConnectWithTimeout(options_.host.c_str(), options_.port, timeout);
    if (context == nullptr) {
      return absl::UnavailableError(
          absl::StrCat("session store ", description_, ": connecting: out of memory"));
    }
    const auto fail = [context](absl::Status status) {
      redisFree(context);
      return status;
    };
    if (context->err != 0) return fail(ConnectionFailure(context, "connecting"));
    if (redisSetTimeout(context, timeout) != REDIS_OK) {
      return fail(ConnectionFailure(context, "setting the timeout"));
    }
    const std::string database = absl::StrCat(options_.database);
    {
      const char* argv[] = {"SELECT", database.c_str()};
      const size_t lengths[] = {6, database.size()};
      redisAppendCommandArgv(context, 2, argv, lengths);
    }
    for (const std::string& source : sources_) {
      const char* argv[] = {"SCRIPT", "LOAD", source.data()};
      const size_t lengths[] = {6, 4, source.size()};
      redisAppendCommandArgv(context, 3, argv, lengths);
    }
    absl::Status failure;
    for (int i = -1; i < kScriptCount; ++i) {
      void* raw = nullptr;
      if (redisGetReply(context, &raw) != REDIS_OK) {
        return fail(ConnectionFailure(context, "connecting"));
      }
      const Reply reply(static_cast<redisReply*>(raw));
      if (!failure.ok()) continue;  // read the rest to keep in step; dropped anyway
      if (reply->type == REDIS_REPLY_ERROR) {
        failure = ErrorReply(absl::string_view(reply->str, reply->len),
                             i < 0 ? absl::StrCat("selecting database ", database)
                                   : std::string("loading its scripts"));
      } else if (i < 0) {
        if (reply->type != REDIS_REPLY_STATUS) failure = Unexpected(*reply, "selecting a database");
      } else if (reply->type != REDIS_REPLY_STRING) {
        failure = Unexpected(*reply, "loading its scripts");
      } else if (shas != nullptr) {
        (*shas)[i].assign(reply->str, reply->len);
      }
    }
    if (!failure.ok()) return fail(failure);
    return context;
  }

  absl::Status ConnectionFailure(const redisContext* context, absl::string_view what) const {
    std::string error = context->errstr;
    if (context->err == REDIS_ERR_IO &&
        (error == std::strerror(EAGAIN) || error == std::strerror(EWOULDBLOCK))) {
      // hiredis' word for a read that timed out.
      error = absl::StrCat("no answer within ", absl::FormatDuration(options_.timeout), " (", error,
                           ")");
    } else if (error.empty()) {
      error = absl::StrCat("connection error ", context->err);
    }
    return absl::UnavailableError(
        absl::StrCat("session store ", description_, ": ", what, ": ", error));
  }

  absl::Status ErrorReply(absl::string_view error, absl::string_view what) const {
    const std::string message =
        absl::StrCat("session store ", description_, ": ", what, ": ", error);
    if (IsTransientError(error)) return absl::UnavailableError(message);
    return absl::InternalError(message);
  }

  const RedisOptions options_;
  const std::string description_;
  const std::string session_prefix_;
  const std::string names_key_;
  const std::string expiry_key_;
  const std::string ttl_ms_;
  const std::array<std::string, kScriptCount> sources_;
  // Set by Start(), before the backend is shared; the same for every
  // connection (a script's SHA1 is that of its text).
  std::array<std::string, kScriptCount> shas_;

  std::mutex mutex_;
  std::condition_variable released_;
  // The free slots of the pool: live connections and nullptr for slots
  // whose connection is still to be made. guarded by mutex_
  std::vector<redisContext*> idle_;
};

absl::StatusOr<std::unique_ptr<RedisSessionBackend>> RedisSessionBackend::Connect(
    RedisOptions options) {
  auto impl = std::make_unique<Impl>(std::move(options));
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
  absl::StatusOr<Reply> reply =
      impl_->Run(kCreateScript, {key, impl_->names_key(), impl_->expiry_key()},
                 {name, bytes, impl_->ttl_ms(), impl_->session_prefix(), max}, kWhat);
  if (!reply.ok()) return reply.status();
  if ((*reply)->type != REDIS_REPLY_INTEGER) return impl_->Unexpected(**reply, kWhat);
  if ((*reply)->integer == 0) return SessionAlreadyExists(name);
  if ((*reply)->integer < 0) return SessionLimitReached(max_sessions);
  return absl::OkStatus();
}

absl::StatusOr<int64_t> RedisSessionBackend::Version(absl::string_view name) {
  constexpr absl::string_view kWhat = "reading a version";
  const std::string key = impl_->SessionKey(name);
  absl::StatusOr<Reply> reply =
      impl_->Run(kVersionScript, {key, impl_->names_key(), impl_->expiry_key()},
                 {name, impl_->ttl_ms()}, kWhat);
  if (!reply.ok()) return reply.status();
  if ((*reply)->type == REDIS_REPLY_NIL) return SessionNotFound(name);
  if ((*reply)->type != REDIS_REPLY_INTEGER) return impl_->Unexpected(**reply, kWhat);
  return static_cast<int64_t>((*reply)->integer);
}

absl::StatusOr<VersionedBytes> RedisSessionBackend::Read(absl::string_view name) {
  constexpr absl::string_view kWhat = "reading a session";
  const std::string key = impl_->SessionKey(name);
  absl::StatusOr<Reply> reply = impl_->Run(
      kReadScript, {key, impl_->names_key(), impl_->expiry_key()}, {name, impl_->ttl_ms()}, kWhat);
  if (!reply.ok()) return reply.status();
  const redisReply& got = **reply;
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
  absl::StatusOr<Reply> reply =
      impl_->Run(kWriteScript, {key, impl_->names_key(), impl_->expiry_key()},
                 {name, bytes, expected, impl_->ttl_ms()}, kWhat);
  if (!reply.ok()) return reply.status();
  const redisReply& got = **reply;
  if (got.type != REDIS_REPLY_ARRAY || got.elements != 2 ||
      got.element[0]->type != REDIS_REPLY_INTEGER || got.element[1]->type != REDIS_REPLY_INTEGER) {
    return impl_->Unexpected(got, kWhat);
  }
  const int64_t version = static_cast<int64_t>(got.element[1]->integer);
  switch (got.element[0]->integer) {
    case 1:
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
  absl::StatusOr<Reply> reply =
      impl_->Run(kDeleteScript, {key, impl_->names_key(), impl_->expiry_key()}, {name}, kWhat);
  if (!reply.ok()) return reply.status();
  if ((*reply)->type != REDIS_REPLY_INTEGER) return impl_->Unexpected(**reply, kWhat);
  if ((*reply)->integer == 0) return SessionNotFound(name);
  return absl::OkStatus();
}

absl::StatusOr<NamePage> RedisSessionBackend::List(int page_size, absl::string_view after_name) {
  constexpr absl::string_view kWhat = "listing sessions";
  page_size = std::max(page_size, 0);
  // Exclusive of after_name; "-" is before every name.
  const std::string start = after_name.empty() ? "-" : absl::StrCat("(", after_name);
  // One more than asked, to know whether more follow.
  const std::string wanted = absl::StrCat(int64_t{page_size} + 1);
  absl::StatusOr<Reply> reply = impl_->Run(kListScript, {impl_->names_key(), impl_->expiry_key()},
                                           {impl_->session_prefix(), start, wanted}, kWhat);
  if (!reply.ok()) return reply.status();
  const redisReply& got = **reply;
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
  absl::StatusOr<Reply> reply = impl_->Run(kCountScript, {impl_->names_key(), impl_->expiry_key()},
                                           {impl_->session_prefix(), impl_->ttl_ms()}, kWhat);
  if (!reply.ok()) return reply.status();
  if ((*reply)->type != REDIS_REPLY_INTEGER) return impl_->Unexpected(**reply, kWhat);
  return static_cast<int64_t>((*reply)->integer);
}

bool RedisSessionBackend::ExpiresIdleValues() const { return impl_->expires(); }

std::string RedisSessionBackend::Describe() const { return impl_->description(); }

}  // namespace rbplan::server
