#ifndef RBPLAN_SERVER_RBPLAN_SERVER_H_
#define RBPLAN_SERVER_RBPLAN_SERVER_H_

#include <grpcpp/grpcpp.h>

#include <memory>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "server/planning_service.h"
#include "server/server_metrics.h"
#include "server/server_options.h"
#include "server/session_manager.h"

namespace prometheus {
class Exposer;
}

namespace rbplan::server {

// The whole service in one object: the gRPC server (planning service,
// grpc.health.v1, reflection), the session manager with its worker pool, and
// the Prometheus exposer. Life cycle: Start → (serve) → BeginDrain →
// Shutdown.
class RbplanServer {
 public:
  static absl::StatusOr<std::unique_ptr<RbplanServer>> Start(
      const ServerOptions& options,
      SessionManager::AgentFactory agent_factory = SessionManager::DefaultAgentFactory());
  // Shuts down (with the configured grace) if Shutdown was not called.
  ~RbplanServer();

  RbplanServer(const RbplanServer&) = delete;
  RbplanServer& operator=(const RbplanServer&) = delete;

  // "host:port" actually bound (the port resolved when 0 was asked for).
  const std::string& address() const { return address_; }
  // Unset when metrics are off.
  const std::optional<std::string>& metrics_address() const { return metrics_address_; }

  // Health checks answer NOT_SERVING from now on; calls are still served.
  void BeginDrain();
  // Stops taking calls, lets those in flight finish for up to `grace`, then
  // cancels what is left (plans stop at once and answer); returns when every
  // call has ended and the workers are idle.
  void Shutdown(absl::Duration grace);

 private:
  RbplanServer() = default;

  ServerOptions options_;
  std::string address_;
  std::optional<std::string> metrics_address_;
  std::unique_ptr<ServerMetrics> metrics_;
  std::unique_ptr<SessionManager> sessions_;
  std::unique_ptr<PlanningServiceImpl> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  bool shut_down_ = false;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_RBPLAN_SERVER_H_
