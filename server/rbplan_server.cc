#include "server/rbplan_server.h"

#include <grpcpp/health_check_service_interface.h>

#include <iostream>
#include <prometheus/exposer.h>

#include <exception>
#include <limits>
#include <set>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"
#include "core/quadrature/rule_cache.h"
#include "core/version/version.h"
#include "plugins/model_plugin_library.h"
#include "wire/models/plugin/plugin_codec.h"
#include "wire/model_descriptions.h"
#include "server/store/session_store_factory.h"

namespace rbplan::server {
namespace {

constexpr char kServiceName[] = "rbplan.v1.PlanningService";

// prometheus-cpp reports bind failures by throwing; keep exceptions inside.
absl::StatusOr<std::unique_ptr<prometheus::Exposer>> StartExposer(const std::string& address) {
  try {
    return std::make_unique<prometheus::Exposer>(address, /*num_threads=*/1);
  } catch (const std::exception& error) {
    return absl::UnavailableError(
        absl::StrCat("--metrics-port: cannot serve metrics on ", address, ": ", error.what()));
  }
}

// gRPC takes the connection settings as int milliseconds, INT_MAX meaning
// "unlimited" (ServerOptions::Validate keeps finite ones below it).
int Milliseconds(absl::Duration value) {
  if (value == absl::InfiniteDuration()) return std::numeric_limits<int>::max();
  return static_cast<int>(absl::ToInt64Milliseconds(value));
}

// 0 means never for these two.
int NeverIfZero(absl::Duration value) {
  return value == absl::ZeroDuration() ? std::numeric_limits<int>::max() : Milliseconds(value);
}

// Keepalive, ping enforcement, connection idle and age, streams per
// connection (docs/OPERATIONS.md, "Connections").
void AddConnectionSettings(const ServerOptions& options, grpc::ServerBuilder& builder) {
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIME_MS, Milliseconds(options.keepalive_time));
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_TIMEOUT_MS,
                             Milliseconds(options.keepalive_timeout));
  // Clients may ping between calls too (at the permitted rate); and the
  // server pings idle connections, which finds dead ones before
  // --max-connection-idle does.
  builder.AddChannelArgument(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS, 1);
  // The server's own pings are not limited by the data it sends: by
  // default gRPC stops pinging after two pings without data, and then a
  // stream waiting for its client would never be probed again.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, 0);
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MIN_RECV_PING_INTERVAL_WITHOUT_DATA_MS,
                             Milliseconds(options.keepalive_min_ping_interval));
  // gRPC's default, stated: the third early ping closes the connection.
  builder.AddChannelArgument(GRPC_ARG_HTTP2_MAX_PING_STRIKES, 2);
  builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_IDLE_MS,
                             NeverIfZero(options.max_connection_idle));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_MS,
                             NeverIfZero(options.max_connection_age));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONNECTION_AGE_GRACE_MS,
                             Milliseconds(options.max_connection_age_grace));
  builder.AddChannelArgument(GRPC_ARG_MAX_CONCURRENT_STREAMS, options.max_concurrent_streams);
  // Covers the client's preface and SETTINGS too: gRPC closes a connection
  // whose SETTINGS have not come by the handshake's deadline.
  builder.AddChannelArgument(GRPC_ARG_SERVER_HANDSHAKE_TIMEOUT_MS,
                             Milliseconds(options.handshake_timeout));
}

}  // namespace

absl::StatusOr<std::unique_ptr<RbplanServer>> RbplanServer::Start(
    const ServerOptions& options, SessionManager::AgentFactory agent_factory) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  absl::StatusOr<std::unique_ptr<ConnectionListener>> listener =
      ConnectionListener::Bind(options.host, options.port);
  if (!listener.ok()) return listener.status();

  std::unique_ptr<RbplanServer> server(new RbplanServer());
  // The models served: the base ones and the plug-ins of
  // --model-plugin-dir, loaded before anything serves, so that a plug-in
  // that does not load stops the start with its reason.
  const ScenarioCodecs& base_models =
      options.limits.models != nullptr ? *options.limits.models : ScenarioCodecs::BuiltIn();
  if (!options.model_plugin_dir.empty()) {
    const std::vector<std::string> names = base_models.ModelNames();
    absl::StatusOr<plugins::ModelPluginSet> loaded = plugins::ModelPluginSet::LoadDirectory(
        options.model_plugin_dir, std::set<std::string>(names.begin(), names.end()));
    if (!loaded.ok()) return loaded.status();
    server->plugin_models_ = loaded->families();
  }
  absl::StatusOr<ScenarioCodecs> served = WithPluginModels(base_models, server->plugin_models_);
  if (!served.ok()) return served.status();
  server->models_ = std::make_unique<const ScenarioCodecs>(*std::move(served));
  server->options_ = options;
  server->options_.limits.models = server->models_.get();
  server->metrics_ = std::make_unique<ServerMetrics>();
  // Opened before anything serves, so that a wrong path or address stops
  // the start with its reason.
  ServerMetrics* metrics = server->metrics_.get();
  // One set of caches for the sessions made here and those loaded from the
  // store: a map's cost-to-go field is solved once for all its sessions.
  const AgentCaches caches = AgentCaches::Fresh();
  if (!agent_factory) agent_factory = SessionManager::DefaultAgentFactory(caches);
  absl::StatusOr<std::shared_ptr<SessionStore>> store =
      OpenSessionStore(options.store, server->options_.limits, options.limits.session_idle_ttl,
                       DefaultAgentRestorer(caches),
                       DurableStoreObserver{
                           [metrics] { metrics->CountStoreLoad(); },
                           [metrics](int64_t bytes) { metrics->SetStoreCacheBytes(bytes); },
                           [metrics] { metrics->CountStoreCacheEviction(); }});
  if (!store.ok()) return store.status();
  const std::shared_ptr<const SessionStore> probed_store = *store;

  server->sessions_ = std::make_unique<SessionManager>(
      server->options_.limits, *std::move(store), std::move(agent_factory),
      server->metrics_.get());
  // Without a token file or client certificates every caller is anonymous:
  // no authenticator at all (the server as before).
  if (!options.auth.tokens_path.empty() || options.tls.mutual()) {
    absl::StatusOr<std::unique_ptr<Authenticator>> authenticator =
        Authenticator::Create(options.auth);
    if (!authenticator.ok()) return authenticator.status();
    server->authenticator_ = *std::move(authenticator);
  }
  // Described before serving: a model whose default scenario does not build
  // stops the start, naming it, rather than failing every ListModels.
  absl::StatusOr<v1::ListModelsResponse> models =
      DescribeModels(*server->models_, kVersion);
  if (!models.ok()) return models.status();
  server->service_ = std::make_unique<PlanningServiceImpl>(
      server->sessions_.get(), server->metrics_.get(), *std::move(models), &server->calls_,
      server->authenticator_.get());

  if (options.reflection != ReflectionAccess::kOff) {
    server->reflection_ = std::make_unique<ReflectionService>(
        std::vector<std::string>{kServiceName, "grpc.health.v1.Health",
                                 grpc::reflection::v1alpha::ServerReflection::service_full_name()},
        options.reflection, server->authenticator_.get());
  }

  // A process-wide switch of gRPC, read when a server is built.
  grpc::EnableDefaultHealthCheckService(true);

  grpc::ServerBuilder builder;
  // Connections come from rbplan's listener, not gRPC's (see
  // connection_listener.h for why).
  server->acceptor_ = builder.experimental().AddExternalConnectionAcceptor(
      grpc::ServerBuilder::experimental_type::ExternalConnectionType::FROM_FD,
      options.tls.ServerCredentials());
  builder.SetMaxReceiveMessageSize(options.max_message_size);
  builder.SetMaxSendMessageSize(options.max_message_size);
  AddConnectionSettings(options, builder);
  builder.RegisterService(server->service_.get());
  if (server->reflection_ != nullptr) builder.RegisterService(server->reflection_.get());
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr) {
    return absl::UnavailableError(absl::StrCat("cannot start the gRPC server on ",
                                               JoinHostPort(options.host, options.port)));
  }
  server->address_ = JoinHostPort(options.host, (*listener)->port());
  {
    std::lock_guard lock(server->health_mutex_);
    server->PublishHealth();
  }
  server->listener_ = *std::move(listener);
  RbplanServer* self = server.get();
  if (options.store.health_check_interval > absl::ZeroDuration()) {
    server->store_probe_ = std::make_unique<StoreReachabilityProbe>(
        probed_store, options.store.health_check_interval,
        [self](const absl::Status& reachable) { self->SetStoreReachability(reachable); });
  }
  server->listener_->Start(
      [self](int listener_fd, int connection_fd) {
        grpc::experimental::ExternalConnectionAcceptor::NewConnectionParameters connection;
        connection.listener_fd = listener_fd;
        connection.fd = connection_fd;
        self->acceptor_->HandleNewConnection(&connection);
      },
      [self](bool refusing) { self->SetRefusingConnections(refusing); },
      [self] { self->metrics_->CountRefusedConnection(); });

  if (options.metrics_port >= 0) {
    const std::string& metrics_host =
        options.metrics_host.empty() ? options.host : options.metrics_host;
    absl::StatusOr<std::unique_ptr<prometheus::Exposer>> exposer =
        StartExposer(JoinHostPort(metrics_host, options.metrics_port));
    if (!exposer.ok()) {
      server->Shutdown(absl::ZeroDuration());
      return exposer.status();
    }
    server->exposer_ = *std::move(exposer);
    server->exposer_->RegisterCollectable(server->metrics_->registry());
    if (options.metrics_access == MetricsAccess::kToken) {
      // Prometheus sends a scrape's credentials as HTTP Basic
      // (basic_auth.password_file): the password is the bearer token.
      Authenticator* authenticator = server->authenticator_.get();
      server->exposer_->RegisterAuth(
          [authenticator](const std::string& /*user*/, const std::string& password) {
            const absl::StatusOr<Principal> principal =
                authenticator->Authenticate(absl::StrCat("Bearer ", password), "");
            return principal.ok() && (principal->metrics_only || principal->admin);
          },
          "rbplan metrics");
    }
    const std::vector<int> ports = server->exposer_->GetListeningPorts();
    server->metrics_address_ =
        JoinHostPort(metrics_host, ports.empty() ? options.metrics_port : ports.front());
  }
  return server;
}

RbplanServer::~RbplanServer() {
  if (!shut_down_) Shutdown(options_.shutdown_grace);
}

void RbplanServer::PublishHealth() {
  if (server_ == nullptr) return;
  const bool serving = !draining_ && !refusing_connections_ && !store_unreachable_;
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  health->SetServingStatus(serving);
  health->SetServingStatus(kServiceName, serving);
}

void RbplanServer::SetRefusingConnections(bool refusing) {
  std::lock_guard lock(health_mutex_);
  refusing_connections_ = refusing;
  PublishHealth();
}

void RbplanServer::SetStoreReachability(const absl::Status& reachable) {
  metrics_->SetStoreReachable(reachable.ok());
  // A change of health is an operator's event: one line each way.
  if (reachable.ok()) {
    std::cerr << "rbplan-server: the session store answers again: health SERVING unless "
                 "draining\n";
  } else {
    std::cerr << "rbplan-server: " << reachable.message() << ": health NOT_SERVING until the "
                 "store answers\n";
  }
  std::lock_guard lock(health_mutex_);
  store_unreachable_ = !reachable.ok();
  PublishHealth();
}

void RbplanServer::BeginDrain() {
  {
    std::lock_guard lock(health_mutex_);
    if (draining_) return;
    draining_ = true;
    PublishHealth();
  }
  if (sessions_ != nullptr) sessions_->stream_watchdog()->BeginDrain();
}

void RbplanServer::CancelCallsNow() {
  {
    std::lock_guard lock(grace_mutex_);
    grace_cut_ = true;
  }
  grace_changed_.notify_all();
}

void RbplanServer::Shutdown(absl::Duration grace) {
  if (shut_down_) return;
  shut_down_ = true;
  // Its thread publishes health through server_, which ends below.
  store_probe_.reset();
  if (server_ != nullptr) {
    BeginDrain();
    // New connections are refused by the system from now on; gRPC refuses
    // new calls on the open ones and sends them GOAWAY.
    if (listener_ != nullptr) listener_->Stop();
    const absl::Time grace_end = absl::Now() + grace;
    std::thread canceller([this, grace_end] {
      std::unique_lock lock(grace_mutex_);
      grace_changed_.wait_until(lock, absl::ToChronoTime(grace_end),
                                [this] { return grace_cut_ || calls_done_; });
      if (calls_done_) return;
      lock.unlock();
      // Every call still in flight stops from the inside and answers.
      calls_.CancelAll();
    });
    server_->Shutdown(absl::ToChronoTime(grace_end + ServerOptions::kShutdownAnswerTime));
    server_->Wait();
    {
      std::lock_guard lock(grace_mutex_);
      calls_done_ = true;
    }
    grace_changed_.notify_all();
    canceller.join();
  }
  if (listener_ != nullptr) listener_->Stop();
  // Every call has answered; the manager's destructor finishes the workers'
  // bookkeeping and joins them.
  sessions_.reset();
  exposer_.reset();
}

}  // namespace rbplan::server
