#ifndef RBPLAN_CLIENT_LOAD_LOAD_OPTIONS_H_
#define RBPLAN_CLIENT_LOAD_LOAD_OPTIONS_H_

// Everything one rbplan-load run is made of, as a plain struct with a
// validation method (flags are parsed into it in main.cc only, so the driver
// and the tests never read flags).

#include <grpcpp/security/credentials.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "client/model_catalog.h"
#include "client/retry_policy.h"
#include "client/session_config.h"

namespace rbplan::load {

// What one load "call" is.
enum class LoadMode {
  kPlan,  // one Plan RPC on an unchanging belief
  kStep,  // UpdateBelief with an observation of a simulated true world, then Plan
  kRun,   // one step of a Run stream (update and plan in one message)
};
absl::StatusOr<LoadMode> ParseLoadMode(absl::string_view text);
std::string LoadModeName(LoadMode mode);  // "plan", "step", "run"

enum class ReportFormat { kText, kJson };
absl::StatusOr<ReportFormat> ParseReportFormat(absl::string_view text);

// Calls or time left out of the statistics at the start (connections warm,
// caches filled, the admission controller's estimates learnt).
struct Warmup {
  int64_t calls = 0;
  absl::Duration duration = absl::ZeroDuration();
  bool none() const { return calls == 0 && duration == absl::ZeroDuration(); }
};
// "" or "0": none; "100": that many calls; "2s", "500ms": that long.
absl::StatusOr<Warmup> ParseWarmup(absl::string_view text);
std::string WarmupToString(const Warmup& warmup);

struct LoadOptions {
  std::string server = "127.0.0.1:50051";
  // TLS credentials for the channels (--tls, --tls-ca, ...); null: plaintext.
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  // Sent as "authorization: Bearer ..." with every call (--token).
  std::string bearer_token;
  LoadMode mode = LoadMode::kPlan;
  // Sessions created before the run and deleted after it, spread evenly over
  // the threads. 0: one per thread.
  int sessions = 0;
  // Load threads, each with one call in flight on its own sessions.
  int concurrency = 1;
  // gRPC channels (TCP connections) the threads are spread over.
  int connections = 1;
  // Exactly one of the two bounds the measured part of the run.
  std::optional<int64_t> calls;
  std::optional<absl::Duration> duration;
  Warmup warmup;
  // Open loop: calls started at this total rate (per second) on a fixed
  // schedule, latency measured from the scheduled start (no coordinated
  // omission). 0: closed loop, each thread calls again as soon as it is
  // answered.
  double rate = 0.0;
  // Time budget of each plan; the call's gRPC deadline is budget +
  // deadline_margin. The margin must exceed the server's --deadline-margin
  // (5 ms by default) for the plan to get its whole budget.
  absl::Duration budget = absl::Milliseconds(20);
  absl::Duration deadline_margin = absl::Milliseconds(10);
  // Iteration cap of each plan; unset: the session's (50 by default), which
  // usually ends a plan before a budget of tens of ms.
  std::optional<int64_t> iterations;
  // The config every session starts from (--config_json): its scenario is
  // also the simulated worlds' (step and run modes). Unset: the canonical
  // localization problem (client::DefaultSessionConfig()).
  std::optional<rbplan::v1::SessionConfig> config;
  // The models whose scenarios the step and run modes read and whose worlds
  // they simulate: the built-in ones and the plug-ins of --model-plugin-dir
  // (client/model_catalog.h; the server's plug-ins). Never null.
  std::shared_ptr<const client::ModelCatalog> models = client::ModelCatalog::BuiltIn();
  // How each session is created, over `config` (filter, particles, planner,
  // threads; a set seed gives session i the seed seed + i).
  client::SessionSettings session;
  // Seed of the simulated true worlds (step and run modes): session i's world
  // starts from world_seed + i, episode e of it from a seed derived from both.
  uint64_t world_seed = 1;
  // Client back-off: an RPC refused with RESOURCE_EXHAUSTED or UNAVAILABLE
  // is retried up to retry.max_retries times, each after a wait drawn from
  // [0, min(max_backoff, initial_backoff × 2^(r−1))] (full jitter). An
  // initial_backoff of 0 retries at once: the retry storm to compare with.
  // The waits count in the call's latency. max_retries 0 (the default): a
  // refusal ends the call, as without this option.
  client::RetryPolicy retry;
  // SLO on the p99 latency of accepted calls; breached: exit code 3.
  std::optional<double> max_p99_ms;
  ReportFormat format = ReportFormat::kText;
  std::string output;  // "" : stdout
  // Hard bound on the whole run (setup and teardown included): the load
  // always stops by itself, even against a server that stopped answering.
  absl::Duration max_time = absl::Minutes(10);
  absl::Duration connect_timeout = absl::Seconds(10);
  // When > 0, the server's VmRSS (/proc/PID/status) is read before the
  // sessions are made, after, and after the run (loopback servers only).
  int server_pid = 0;

  // OK, or INVALID_ARGUMENT naming the first bad option.
  absl::Status Validate() const;
  // sessions, or concurrency when 0.
  int effective_sessions() const { return sessions > 0 ? sessions : concurrency; }
  absl::Duration call_deadline() const { return budget + deadline_margin; }
  // `config` (or the default) with `session` applied: what CreateSession is
  // sent, but for the seed.
  absl::StatusOr<rbplan::v1::SessionConfig> CreateConfig() const;
  // The name of the sessions' scenario as the config's oneof names it
  // ("localization", "search_rescue"; a named model's own name).
  std::string ScenarioName() const;
};

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_LOAD_OPTIONS_H_
