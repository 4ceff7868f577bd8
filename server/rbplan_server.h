#ifndef RBPLAN_SERVER_RBPLAN_SERVER_H_
#define RBPLAN_SERVER_RBPLAN_SERVER_H_

#include <grpcpp/grpcpp.h>

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "absl/base/thread_annotations.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "core/plugin/plugin_model.h"
#include "server/network/connection_listener.h"
#include "server/network/in_flight_calls.h"
#include "server/planning_service.h"
#include "server/network/reflection_service.h"
#include "server/metrics/server_metrics.h"
#include "server/server_options.h"
#include "server/session_manager.h"
#include "server/store/store_reachability_probe.h"
#include "wire/scenario_codec.h"

namespace prometheus {
class Exposer;
}

namespace rbplan::server {

// The whole service in one object: the gRPC server (planning service,
// grpc.health.v1, reflection) behind rbplan's own listener
// (connection_listener.h), the session manager with its worker pool, and the
// Prometheus exposer. Life cycle: Start → (serve) → BeginDrain → Shutdown.
class RbplanServer {
 public:
  // `agent_factory` empty: PlanningAgent::Create with the caches the store
  // restores sessions with.
  static absl::StatusOr<std::unique_ptr<RbplanServer>> Start(
      const ServerOptions& options, SessionManager::AgentFactory agent_factory = nullptr);
  // Shuts down (with the configured grace) if Shutdown was not called.
  ~RbplanServer();

  RbplanServer(const RbplanServer&) = delete;
  RbplanServer& operator=(const RbplanServer&) = delete;

  // "host:port" actually bound (the port resolved when 0 was asked for).
  const std::string& address() const { return address_; }
  // Unset when metrics are off.
  const std::optional<std::string>& metrics_address() const { return metrics_address_; }
  // The model plug-ins loaded from --model-plugin-dir, in name order (the
  // start log names each one).
  const std::vector<std::shared_ptr<const PluginModelFamily>>& plugin_models() const {
    return plugin_models_;
  }

  // Health checks answer NOT_SERVING from now on, and Run streams end with
  // UNAVAILABLE whenever they wait for their client (the idle ones at once);
  // other calls are still served.
  void BeginDrain();
  // Stops taking connections and calls, lets those in flight run for up to
  // `grace`, then cancels what is left from the inside — a running plan
  // stops and answers with what it found (stop reason CANCELLED), queued
  // work answers UNAVAILABLE — and gives it ServerOptions::kShutdownAnswerTime
  // to answer before gRPC cuts the rest (a client that does not read its
  // answer); returns when every call has ended and the workers are idle.
  void Shutdown(absl::Duration grace);
  // Ends the grace of a Shutdown now (or the next Shutdown's, at once); from
  // any thread.
  void CancelCallsNow();

 private:
  RbplanServer() = default;
  // The health both names report: SERVING unless draining, refusing
  // connections or unable to reach the session store.
  void PublishHealth() ABSL_EXCLUSIVE_LOCKS_REQUIRED(health_mutex_);
  void SetRefusingConnections(bool refusing);
  // From the store's reachability probe: OK when the store answers again.
  void SetStoreReachability(const absl::Status& reachable);

  ServerOptions options_;
  // The models served (options_.limits.models points here), and the
  // plug-ins among them: held as long as any session might use them.
  std::unique_ptr<const ScenarioCodecs> models_;
  std::vector<std::shared_ptr<const PluginModelFamily>> plugin_models_;
  std::string address_;
  std::optional<std::string> metrics_address_;
  std::unique_ptr<ServerMetrics> metrics_;
  std::unique_ptr<SessionManager> sessions_;
  InFlightCalls calls_;
  std::unique_ptr<Authenticator> authenticator_;
  std::unique_ptr<PlanningServiceImpl> service_;
  // Null with --reflection=off.
  std::unique_ptr<ReflectionService> reflection_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<grpc::experimental::ExternalConnectionAcceptor> acceptor_;
  // Declared after what its thread uses (acceptor_, the health service):
  // destroyed, and its thread stopped, first.
  std::unique_ptr<ConnectionListener> listener_;
  std::unique_ptr<prometheus::Exposer> exposer_;
  bool shut_down_ = false;

  std::mutex health_mutex_;
  bool draining_ ABSL_GUARDED_BY(health_mutex_) = false;
  bool refusing_connections_ ABSL_GUARDED_BY(health_mutex_) = false;
  bool store_unreachable_ ABSL_GUARDED_BY(health_mutex_) = false;

  std::mutex grace_mutex_;
  std::condition_variable grace_changed_;
  bool grace_cut_ ABSL_GUARDED_BY(grace_mutex_) = false;
  bool calls_done_ ABSL_GUARDED_BY(grace_mutex_) = false;

  // Null with --store-health-interval=0. Last: its thread publishes health
  // through everything above, so it is stopped first (Shutdown stops it
  // before it takes the gRPC server down).
  std::unique_ptr<StoreReachabilityProbe> store_probe_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_RBPLAN_SERVER_H_
