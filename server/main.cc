// rbplan-server: flags → ServerOptions, start, wait for SIGTERM/SIGINT,
// drain, shut down. The first line on stdout is "listening on HOST:PORT", the
// second "metrics on HOST:PORT" when metrics are on (scripts and tests read
// them to find a server started with --port=0).

#include <pthread.h>
#include <signal.h>

#include <atomic>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/synchronization/notification.h"
#include "absl/status/statusor.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/util/command_line.h"
#include "core/util/heap_retention.h"
#include "server/network/open_files_limit.h"
#include "server/rbplan_server.h"
#include "server/server_options.h"

ABSL_FLAG(std::string, host, "127.0.0.1", "Address to listen on (gRPC and metrics).");
ABSL_FLAG(int, port, 50051, "gRPC port; 0 picks a free one.");
ABSL_FLAG(int, metrics_port, 9464,
          "Prometheus /metrics port; 0 picks a free one, -1 turns it off.");
ABSL_FLAG(std::string, metrics_host, "",
          "Address /metrics listens on; empty: --host (e.g. 127.0.0.1 for a scraper beside the "
          "server while gRPC listens on 0.0.0.0).");
ABSL_FLAG(std::string, metrics_auth, "open",
          "Who may scrape /metrics: open (whoever reaches the port) or token (HTTP Basic whose "
          "password is a --auth-tokens token with ROLE_METRICS or ROLE_ADMIN).");
ABSL_FLAG(std::string, reflection, "authenticated",
          "Server reflection: authenticated (the same credentials as every call; none needed "
          "without --auth-tokens or client certificates), open (to every caller) or off.");
ABSL_FLAG(int, max_sessions, 10000, "Most sessions held at once.");
ABSL_FLAG(int, max_particles, 20000, "Most particles a session's filter may have.");
ABSL_FLAG(int64_t, session_memory_budget_mib, 4096,
          "Memory the sessions may hold together, in MiB (estimated per session from its filter "
          "and particle count); a session that does not fit is refused with "
          "RESOURCE_EXHAUSTED.");
ABSL_FLAG(absl::Duration, max_budget, absl::Seconds(10),
          "Longest time budget of one plan (and the budget of a plan that names an iteration "
          "cap but no budget).");
ABSL_FLAG(absl::Duration, default_budget, absl::Milliseconds(100),
          "Budget of a plan that names neither a budget nor an iteration cap, in a session "
          "whose planner.default_budget is unset (at most --max-budget).");
ABSL_FLAG(int, max_message_size, 16 * 1024 * 1024, "Largest request or response, in bytes.");
ABSL_FLAG(absl::Duration, max_queue_wait, absl::Seconds(2),
          "How long a call without a deadline may wait for a worker; one that would wait longer "
          "is refused at once with RESOURCE_EXHAUSTED.");
ABSL_FLAG(int, max_queued_calls, 1024,
          "Most calls queued or running at once; past it calls are refused at once.");
ABSL_FLAG(int, max_queued_calls_per_caller, 256,
          "Most calls queued or running at once from one caller (a client connection); past it "
          "that caller's calls are refused at once.");
ABSL_FLAG(absl::Duration, stream_idle_timeout, absl::Minutes(2),
          "A Run stream waiting this long for its client's next message ends with "
          "DEADLINE_EXCEEDED (the session is kept).");
ABSL_FLAG(absl::Duration, stream_send_timeout, absl::Seconds(20),
          "A Run stream whose client does not take an answer for this long is cancelled (the "
          "session is kept).");
ABSL_FLAG(absl::Duration, session_idle_ttl, absl::Hours(1),
          "Sessions unused for this long are deleted; 0 keeps them forever.");
ABSL_FLAG(int, workers, 0, "Worker threads for filter steps and plans; 0: one per core.");
ABSL_FLAG(absl::Duration, worker_idle_spin, absl::Milliseconds(1),
          "How long the last idle worker polls for the next call before it sleeps (saves a "
          "thread wake-up on back-to-back calls); 0 turns it off.");
ABSL_FLAG(int, worker_nice, 10,
          "Added to the worker threads' nice value (0-19): above 0, gRPC's threads carrying "
          "answers get a core at once instead of after a worker's time slice.");
ABSL_FLAG(absl::Duration, deadline_margin, absl::Milliseconds(5),
          "Time kept free before a call's deadline for the answer to travel back.");
// The defaults of the connection and shutdown flags are ServerOptions'.
ABSL_FLAG(absl::Duration, drain_delay, rbplan::server::ServerOptions().drain_delay,
          "On SIGTERM, time spent reporting NOT_SERVING (while still serving) before refusing "
          "new calls, so that load balancers move away first; idle Run streams close at once.");
ABSL_FLAG(absl::Duration, shutdown_grace, rbplan::server::ServerOptions().shutdown_grace,
          "Then, time in-flight calls get to finish; after it running plans stop and answer "
          "with what they found (stop reason CANCELLED), queued calls answer UNAVAILABLE "
          "(nothing applied: clients retry them elsewhere).");
ABSL_FLAG(absl::Duration, keepalive_time, rbplan::server::ServerOptions().keepalive_time,
          "A connection silent this long gets an HTTP/2 ping; inf: no pings.");
ABSL_FLAG(absl::Duration, keepalive_timeout, rbplan::server::ServerOptions().keepalive_timeout,
          "A connection whose ping is not answered within this is closed.");
ABSL_FLAG(absl::Duration, keepalive_min_ping_interval,
          rbplan::server::ServerOptions().keepalive_min_ping_interval,
          "Clients may ping at most this often; the third earlier ping closes the connection "
          "(GOAWAY too_many_pings). 0: any rate.");
ABSL_FLAG(absl::Duration, max_connection_idle, rbplan::server::ServerOptions().max_connection_idle,
          "A connection without calls for this long is closed (GOAWAY); 0: never.");
ABSL_FLAG(absl::Duration, max_connection_age, rbplan::server::ServerOptions().max_connection_age,
          "A connection older than this (±10 % jitter) is asked to reconnect (GOAWAY); 0: never.");
ABSL_FLAG(absl::Duration, max_connection_age_grace,
          rbplan::server::ServerOptions().max_connection_age_grace,
          "Time calls in flight on a connection past --max-connection-age get before it is "
          "closed; inf: as long as they last.");
ABSL_FLAG(int, max_concurrent_streams, rbplan::server::ServerOptions().max_concurrent_streams,
          "Calls (streams) one connection may have open at once.");
ABSL_FLAG(absl::Duration, handshake_timeout, rbplan::server::ServerOptions().handshake_timeout,
          "A new connection that has not finished its handshake (TLS, the HTTP/2 preface and "
          "SETTINGS) within this is closed.");
ABSL_FLAG(std::string, tls_cert, "",
          "TLS: the server's certificate chain (PEM). With --tls-key; read again every "
          "--tls-reload-interval. Unset: plaintext, allowed only on loopback or with --insecure.");
ABSL_FLAG(std::string, tls_key, "", "TLS: the private key of --tls-cert (PEM).");
ABSL_FLAG(std::string, tls_client_ca, "",
          "Mutual TLS: clients must present a certificate signed by this CA bundle (PEM).");
ABSL_FLAG(absl::Duration, tls_reload_interval, rbplan::server::TlsOptions().reload_interval,
          "How often the TLS files are read again (renewed certificates are served without a "
          "restart); at least 1s.");
ABSL_FLAG(bool, insecure, false,
          "Serve plaintext on an address other than loopback (e.g. behind a TLS-terminating "
          "proxy). Without it rbplan-server refuses to start so.");
ABSL_FLAG(std::string, auth_tokens, "",
          "Bearer tokens: a JSON file of SHA-256 hashes of tokens, each with its principal and "
          "role (docs/SECURITY.md). Every call but health checks must then carry "
          "'authorization: Bearer <token>'. Unset: calls are anonymous, or, under mutual TLS, "
          "their client certificate's common name.");
ABSL_FLAG(absl::Duration, auth_reload_interval, rbplan::server::AuthOptions().reload_interval,
          "How often --auth-tokens is checked for changes (a removed token is refused from "
          "then on).");
ABSL_FLAG(int, principal_max_sessions, 0,
          "Most sessions one authenticated principal holds at once; 0: no limit (the server's "
          "--max-sessions still holds).");
ABSL_FLAG(int, principal_max_streams, 0,
          "Most Run streams one authenticated principal has open at once; 0: no limit.");
ABSL_FLAG(double, principal_plans_per_second, 0.0,
          "Plans (and Run steps) one authenticated principal may start per second, sustained "
          "(token bucket); 0: no limit.");
ABSL_FLAG(double, principal_updates_per_second, 0.0,
          "Belief updates (and Run steps) one authenticated principal may send per second, "
          "sustained (token bucket); 0: no limit.");
ABSL_FLAG(absl::Duration, principal_burst, rbplan::server::QuotaLimits().burst,
          "How much of its rate a principal may spend at once: a bucket holds rate x this "
          "(at least one call).");
ABSL_FLAG(std::string, store, rbplan::server::StoreOptions().store,
          "Where sessions live: memory (nothing survives a restart), sqlite:PATH (one node, "
          "durable) or Redis, shared by replicas: redis://[USER@]HOST[:PORT][/DB], rediss://... "
          "over TLS, redis-sentinel://[USER@]H1[:P1],H2[:P2]/MASTER[/DB] behind Sentinels "
          "(rediss-sentinel://... over TLS). Every accepted step is in the store before it is "
          "answered. See docs/SCALING.md.");
ABSL_FLAG(std::string, store_password_file, "",
          "Redis store: a file whose first line is the AUTH password (readable by its owner "
          "only). Without it, $RBPLAN_STORE_PASSWORD when set. Never on the command line.");
ABSL_FLAG(std::string, store_tls_ca, "",
          "Redis over TLS: the PEM file of the CA certificates that sign Redis' certificate.");
ABSL_FLAG(std::string, store_tls_cert, "",
          "Redis over TLS: a client certificate (PEM), for a Redis that asks for one.");
ABSL_FLAG(std::string, store_tls_key, "", "Redis over TLS: the client certificate's key (PEM).");
ABSL_FLAG(std::string, store_tls_server_name, "",
          "Redis over TLS: the name Redis' certificate must carry (default: the host "
          "connected to); behind Sentinels, every Sentinel's and master's.");
ABSL_FLAG(int, store_wait_replicas, rbplan::server::StoreOptions().redis_wait_replicas,
          "Redis store: a write is acknowledged only once this many replicas have it (WAIT); "
          "0: once the master has it. See docs/SCALING.md for what each setting can lose.");
ABSL_FLAG(absl::Duration, store_wait_timeout, rbplan::server::StoreOptions().redis_wait_timeout,
          "Redis store: how long a write waits for --store-wait-replicas (below "
          "--store-timeout); a write not replicated by then is UNAVAILABLE.");
ABSL_FLAG(absl::Duration, store_health_interval,
          rbplan::server::StoreOptions().health_check_interval,
          "SQLite and Redis stores: how often to check that the store answers (within "
          "--store-timeout); gRPC health is NOT_SERVING while it does not, so that a load "
          "balancer sends this replica's sessions to others. 0: never checked.");
ABSL_FLAG(std::string, store_key_prefix, rbplan::server::StoreOptions().redis_key_prefix,
          "Redis store: the prefix of every key rbplan uses.");
ABSL_FLAG(absl::Duration, store_timeout, rbplan::server::StoreOptions().redis_timeout,
          "Redis store: connecting and each command; a store that does not answer within it "
          "makes the call UNAVAILABLE.");
ABSL_FLAG(int64_t, store_cache_mib,
          rbplan::server::StoreOptions().decoded_cache_bytes / (int64_t{1} << 20),
          "SQLite and Redis stores: the decoded sessions this server keeps, in MiB of the "
          "memory they hold by the session memory estimate, each map's cost-to-go field "
          "counted once (least recently used dropped first; a dropped one is decoded again at "
          "its next use). 0: no bound.");
ABSL_FLAG(bool, store_sync, rbplan::server::StoreOptions().sqlite_sync_every_commit,
          "SQLite store: fsync every commit, so that a step survives a power cut (false: it "
          "survives any crash of the process, not of the machine).");
ABSL_FLAG(std::string, model_plugin_dir, "",
          "Load the model plug-ins (*.so) of this directory at start, beside the built-in "
          "models (docs/MODELS.md). Each file must be writable by its owner only, and the owner "
          "root or this server's user; the start fails naming the first plug-in that does not "
          "load.");

namespace {

absl::StatusOr<rbplan::server::ServerOptions> OptionsFromFlags() {
  rbplan::server::ServerOptions options;
  absl::StatusOr<rbplan::server::ReflectionAccess> reflection =
      rbplan::server::ParseReflectionAccess(absl::GetFlag(FLAGS_reflection));
  if (!reflection.ok()) return reflection.status();
  options.reflection = *reflection;
  absl::StatusOr<rbplan::server::MetricsAccess> metrics_access =
      rbplan::server::ParseMetricsAccess(absl::GetFlag(FLAGS_metrics_auth));
  if (!metrics_access.ok()) return metrics_access.status();
  options.metrics_access = *metrics_access;
  options.metrics_host = absl::GetFlag(FLAGS_metrics_host);
  options.host = absl::GetFlag(FLAGS_host);
  options.model_plugin_dir = absl::GetFlag(FLAGS_model_plugin_dir);
  options.port = absl::GetFlag(FLAGS_port);
  options.metrics_port = absl::GetFlag(FLAGS_metrics_port);
  options.max_message_size = absl::GetFlag(FLAGS_max_message_size);
  options.drain_delay = absl::GetFlag(FLAGS_drain_delay);
  options.shutdown_grace = absl::GetFlag(FLAGS_shutdown_grace);
  options.keepalive_time = absl::GetFlag(FLAGS_keepalive_time);
  options.keepalive_timeout = absl::GetFlag(FLAGS_keepalive_timeout);
  options.keepalive_min_ping_interval = absl::GetFlag(FLAGS_keepalive_min_ping_interval);
  options.max_connection_idle = absl::GetFlag(FLAGS_max_connection_idle);
  options.max_connection_age = absl::GetFlag(FLAGS_max_connection_age);
  options.max_connection_age_grace = absl::GetFlag(FLAGS_max_connection_age_grace);
  options.max_concurrent_streams = absl::GetFlag(FLAGS_max_concurrent_streams);
  options.handshake_timeout = absl::GetFlag(FLAGS_handshake_timeout);
  options.tls.cert_path = absl::GetFlag(FLAGS_tls_cert);
  options.tls.key_path = absl::GetFlag(FLAGS_tls_key);
  options.tls.client_ca_path = absl::GetFlag(FLAGS_tls_client_ca);
  options.tls.reload_interval = absl::GetFlag(FLAGS_tls_reload_interval);
  options.tls.insecure = absl::GetFlag(FLAGS_insecure);
  options.auth.tokens_path = absl::GetFlag(FLAGS_auth_tokens);
  options.auth.reload_interval = absl::GetFlag(FLAGS_auth_reload_interval);
  options.store.store = absl::GetFlag(FLAGS_store);
  options.store.redis_key_prefix = absl::GetFlag(FLAGS_store_key_prefix);
  options.store.redis_timeout = absl::GetFlag(FLAGS_store_timeout);
  options.store.redis_password_file = absl::GetFlag(FLAGS_store_password_file);
  if (const char* password = std::getenv("RBPLAN_STORE_PASSWORD"); password != nullptr) {
    options.store.password_from_environment = password;
  }
  options.store.redis_tls.ca_file = absl::GetFlag(FLAGS_store_tls_ca);
  options.store.redis_tls.cert_file = absl::GetFlag(FLAGS_store_tls_cert);
  options.store.redis_tls.key_file = absl::GetFlag(FLAGS_store_tls_key);
  options.store.redis_tls.server_name = absl::GetFlag(FLAGS_store_tls_server_name);
  options.store.redis_wait_replicas = absl::GetFlag(FLAGS_store_wait_replicas);
  options.store.redis_wait_timeout = absl::GetFlag(FLAGS_store_wait_timeout);
  options.store.sqlite_sync_every_commit = absl::GetFlag(FLAGS_store_sync);
  options.store.decoded_cache_bytes = absl::GetFlag(FLAGS_store_cache_mib) * (int64_t{1} << 20);
  options.store.health_check_interval = absl::GetFlag(FLAGS_store_health_interval);
  rbplan::server::SessionLimits& limits = options.limits;
  limits.max_sessions = absl::GetFlag(FLAGS_max_sessions);
  limits.max_particles = absl::GetFlag(FLAGS_max_particles);
  limits.session_memory_budget_bytes =
      absl::GetFlag(FLAGS_session_memory_budget_mib) * int64_t{1024} * 1024;
  limits.max_budget = absl::GetFlag(FLAGS_max_budget);
  limits.default_budget = absl::GetFlag(FLAGS_default_budget);
  limits.session_idle_ttl = absl::GetFlag(FLAGS_session_idle_ttl);
  limits.max_queue_wait = absl::GetFlag(FLAGS_max_queue_wait);
  limits.max_queued_calls = absl::GetFlag(FLAGS_max_queued_calls);
  limits.max_queued_calls_per_caller = absl::GetFlag(FLAGS_max_queued_calls_per_caller);
  limits.quotas.max_sessions = absl::GetFlag(FLAGS_principal_max_sessions);
  limits.quotas.max_streams = absl::GetFlag(FLAGS_principal_max_streams);
  limits.quotas.plans_per_second = absl::GetFlag(FLAGS_principal_plans_per_second);
  limits.quotas.updates_per_second = absl::GetFlag(FLAGS_principal_updates_per_second);
  limits.quotas.burst = absl::GetFlag(FLAGS_principal_burst);
  limits.stream_idle_timeout = absl::GetFlag(FLAGS_stream_idle_timeout);
  limits.stream_send_timeout = absl::GetFlag(FLAGS_stream_send_timeout);
  limits.deadline_margin = absl::GetFlag(FLAGS_deadline_margin);
  limits.worker_idle_spin = absl::GetFlag(FLAGS_worker_idle_spin);
  limits.worker_nice = absl::GetFlag(FLAGS_worker_nice);
  const int workers = absl::GetFlag(FLAGS_workers);
  limits.workers =
      workers == 0 ? std::max(1, static_cast<int>(std::thread::hardware_concurrency())) : workers;
  return options;
}

}  // namespace

int main(int argc, char** argv) {
  // Block the shutdown signals first, before any thread exists, so that
  // every thread inherits the mask and they are only ever taken by sigwait
  // (no handler, no global state); one that comes while the server starts
  // waits, and the shutdown is graceful all the same.
  sigset_t shutdown_signals;
  sigemptyset(&shutdown_signals);
  sigaddset(&shutdown_signals, SIGTERM);
  sigaddset(&shutdown_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &shutdown_signals, nullptr);

  absl::SetProgramUsageMessage(
      "rbplan-server: the rbplan planning service (gRPC). See docs/OPERATIONS.md.");
  rbplan::RetainFreedHeapMemory();
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  absl::ParseCommandLine(args.argc(), args.argv());

  const absl::StatusOr<rbplan::server::ServerOptions> parsed_options = OptionsFromFlags();
  if (!parsed_options.ok()) {
    std::cerr << "rbplan-server: " << parsed_options.status().message() << "\n";
    return 2;
  }
  const rbplan::server::ServerOptions& options = *parsed_options;
  if (absl::Status status = options.Validate(); !status.ok()) {
    std::cerr << "rbplan-server: " << status.message() << "\n";
    return 2;
  }

  if (options.tls.enabled()) {
    std::cerr << "rbplan-server: TLS with " << options.tls.cert_path
              << (options.tls.mutual() ? ", client certificates required (signed by " +
                                             options.tls.client_ca_path + ")"
                                       : "")
              << "; the files are read again every "
              << absl::FormatDuration(options.tls.reload_interval) << "\n";
  } else if (!rbplan::server::IsLoopbackHost(options.host)) {
    std::cerr << "rbplan-server: WARNING: --insecure: serving PLAINTEXT on " << options.host
              << ": anyone on the network can read and send every call\n";
  }

  // Every connection holds a descriptor: take what the hard limit allows.
  if (absl::StatusOr<rbplan::server::OpenFilesLimit> limit = rbplan::server::RaiseOpenFilesLimit();
      limit.ok()) {
    std::cerr << "rbplan-server: " << limit->Describe() << "\n";
  } else {
    std::cerr << "rbplan-server: " << limit.status().message() << "\n";
  }

  absl::StatusOr<std::unique_ptr<rbplan::server::RbplanServer>> started =
      rbplan::server::RbplanServer::Start(options);
  if (!started.ok()) {
    std::cerr << "rbplan-server: " << started.status().message() << "\n";
    return 1;
  }
  rbplan::server::RbplanServer& server = **started;
  for (const std::shared_ptr<const rbplan::PluginModelFamily>& model : server.plugin_models()) {
    std::cerr << "rbplan-server: model plug-in \"" << model->name() << "\" version "
              << model->version() << " from " << model->origin() << "\n";
  }
  std::cout << "listening on " << server.address() << std::endl;
  if (server.metrics_address().has_value()) {
    std::cout << "metrics on " << *server.metrics_address() << std::endl;
  }

  int signal_number = 0;
  sigwait(&shutdown_signals, &signal_number);
  std::cerr << "rbplan-server: " << strsignal(signal_number) << ": NOT_SERVING, draining for "
            << absl::FormatDuration(options.drain_delay) << ", then "
            << absl::FormatDuration(options.shutdown_grace)
            << " of grace for the calls in flight (a second signal cuts both short)\n";
  server.BeginDrain();

  // A second signal ends the drain delay and the grace at once.
  absl::Notification hurry;
  std::atomic<bool> stopped{false};
  std::thread second_signal([&] {
    const timespec poll_period{0, 100 * 1000 * 1000};
    while (!stopped.load()) {
      if (sigtimedwait(&shutdown_signals, nullptr, &poll_period) > 0) {
        std::cerr << "rbplan-server: second signal: cancelling the calls in flight now\n";
        server.CancelCallsNow();
        hurry.Notify();
        return;
      }
    }
  });
  hurry.WaitForNotificationWithTimeout(options.drain_delay);
  server.Shutdown(options.shutdown_grace);
  stopped.store(true);
  second_signal.join();
  std::cerr << "rbplan-server: stopped\n";
  return 0;
}
