#include "server/rbplan_server.h"

#include <grpcpp/ext/proto_server_reflection_plugin.h>
#include <grpcpp/health_check_service_interface.h>
#include <prometheus/exposer.h>

#include <exception>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "server/in_memory_session_store.h"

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

}  // namespace

absl::StatusOr<std::unique_ptr<RbplanServer>> RbplanServer::Start(
    const ServerOptions& options, SessionManager::AgentFactory agent_factory) {
  if (absl::Status status = options.Validate(); !status.ok()) return status;
  std::unique_ptr<RbplanServer> server(new RbplanServer());
  server->options_ = options;
  server->metrics_ = std::make_unique<ServerMetrics>();
  server->sessions_ =
      std::make_unique<SessionManager>(options.limits, std::make_shared<InMemorySessionStore>(),
                                       std::move(agent_factory), server->metrics_.get());
  server->service_ =
      std::make_unique<PlanningServiceImpl>(server->sessions_.get(), server->metrics_.get());

  // Both are process-wide switches of gRPC, read when a server is built.
  grpc::EnableDefaultHealthCheckService(true);
  grpc::reflection::InitProtoReflectionServerBuilderPlugin();

  grpc::ServerBuilder builder;
  int bound_port = 0;
  builder.AddListeningPort(JoinHostPort(options.host, options.port),
                           grpc::InsecureServerCredentials(), &bound_port);
  builder.SetMaxReceiveMessageSize(options.max_message_size);
  builder.SetMaxSendMessageSize(options.max_message_size);
  builder.RegisterService(server->service_.get());
  server->server_ = builder.BuildAndStart();
  if (server->server_ == nullptr || bound_port == 0) {
    return absl::UnavailableError(
        absl::StrCat("--host/--port: cannot listen on ", JoinHostPort(options.host, options.port)));
  }
  server->address_ = JoinHostPort(options.host, bound_port);
  grpc::HealthCheckServiceInterface* health = server->server_->GetHealthCheckService();
  health->SetServingStatus(true);
  health->SetServingStatus(kServiceName, true);

  if (options.metrics_port >= 0) {
    absl::StatusOr<std::unique_ptr<prometheus::Exposer>> exposer =
        StartExposer(JoinHostPort(options.host, options.metrics_port));
    if (!exposer.ok()) {
      server->Shutdown(absl::ZeroDuration());
      return exposer.status();
    }
    server->exposer_ = *std::move(exposer);
    server->exposer_->RegisterCollectable(server->metrics_->registry());
    const std::vector<int> ports = server->exposer_->GetListeningPorts();
    server->metrics_address_ =
        JoinHostPort(options.host, ports.empty() ? options.metrics_port : ports.front());
  }
  return server;
}

RbplanServer::~RbplanServer() {
  if (!shut_down_) Shutdown(options_.shutdown_grace);
}

void RbplanServer::BeginDrain() {
  if (server_ == nullptr) return;
  grpc::HealthCheckServiceInterface* health = server_->GetHealthCheckService();
  health->SetServingStatus(false);
  health->SetServingStatus(kServiceName, false);
}

void RbplanServer::Shutdown(absl::Duration grace) {
  if (shut_down_) return;
  shut_down_ = true;
  if (server_ != nullptr) {
    BeginDrain();
    server_->Shutdown(absl::ToChronoTime(absl::Now() + grace));
    server_->Wait();
  }
  // Every call has answered; the manager's destructor finishes the workers'
  // bookkeeping and joins them.
  sessions_.reset();
  exposer_.reset();
}

}  // namespace rbplan::server
