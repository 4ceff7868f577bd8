#ifndef RBPLAN_CLIENT_PLANNING_CLIENT_H_
#define RBPLAN_CLIENT_PLANNING_CLIENT_H_

// A typed wrapper over rbplan.v1.PlanningService's stub: every call has a
// deadline, returns absl::Status / absl::StatusOr with the server's canonical
// code and message, and takes plain C++ arguments for the common cases (the
// full request messages remain accepted for everything else).

#include <grpcpp/channel.h>
#include <grpcpp/client_context.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "absl/types/span.h"
#include "client/run_stream.h"
#include "grpc/health/v1/health.grpc.pb.h"
#include "rbplan/v1/planning_service.grpc.pb.h"

namespace rbplan::client {

// HTTP/2 keepalive of the client's channel: a ping every `time` while calls
// are in flight, and the connection is closed (the calls fail with
// UNAVAILABLE) when a ping is not acknowledged within `timeout`. So a server
// that froze or a connection that died silently is noticed even by a call
// with a long deadline or an idle Run stream.
//
// The values suit a gRPC server with default enforcement (it accepts a ping
// every 5 minutes at most on a connection it sends nothing on, and closes the
// connection with GOAWAY "too_many_pings" after more): no pings without calls,
// and at most `max_pings_without_data` pings until the client sends data
// again (gRPC's own default), so a quiet stream never collects strikes.
// docs/CLIENTS.md lists them for the server side to match.
struct KeepaliveOptions {
  absl::Duration time = absl::Seconds(30);     // GRPC_ARG_KEEPALIVE_TIME_MS
  absl::Duration timeout = absl::Seconds(10);  // GRPC_ARG_KEEPALIVE_TIMEOUT_MS
  bool permit_without_calls = false;           // GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS
  int max_pings_without_data = 2;              // GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA
  // Longest wait between two attempts to reconnect to a server that went
  // away (gRPC's default is 2 minutes); GRPC_ARG_MAX_RECONNECT_BACKOFF_MS.
  absl::Duration max_reconnect_backoff = absl::Seconds(10);
  // Zero `time` turns keepalive off.
  absl::Status Validate() const;
};

struct ClientOptions {
  // gRPC target: "host:port", "dns:///host:port", "unix:/path", ...
  std::string target = "127.0.0.1:50051";
  // Deadline of a unary call whose CallOptions name none.
  absl::Duration default_deadline = absl::Seconds(30);
  // Deadline of a whole Run stream whose CallOptions name none. Streams carry
  // an episode, so this is long, but finite: a stuck server must not hold a
  // client forever.
  absl::Duration default_stream_deadline = absl::Hours(1);
  // Each message of a Run stream (the start and every step) must be answered
  // within this, or the stream is cancelled and the call returns
  // DEADLINE_EXCEEDED naming the step: a frozen server is noticed within a
  // step's deadline, not the stream's. Per stream: CallOptions::step_deadline;
  // per step: RunStepOptions::deadline.
  absl::Duration default_step_deadline = absl::Seconds(30);
  // Null: plaintext (loopback, or behind a TLS-terminating proxy).
  std::shared_ptr<grpc::ChannelCredentials> credentials;
  // Sent as "authorization: Bearer <token>" on every call when not empty.
  std::string bearer_token;
  // Largest response accepted, in bytes (beliefs of many particles are big).
  int max_receive_message_bytes = 64 << 20;
  KeepaliveOptions keepalive;

  absl::Status Validate() const;
};

// The channel arguments every client channel of this project is built with
// (Connect, the CLI, rbplan-sim, rbplan-load): the receive limit, keepalive
// and the reconnect back-off of `options`. Callers may add their own.
grpc::ChannelArguments ClientChannelArguments(const ClientOptions& options);

// Per-call choices; the defaults come from ClientOptions.
struct CallOptions {
  // Relative to the call's start. Unset: ClientOptions' default deadline
  // (for StartRun: the whole stream's, default_stream_deadline).
  std::optional<absl::Duration> deadline;
  // StartRun only: the deadline of each message of the stream (the start
  // and every step). Unset: ClientOptions::default_step_deadline.
  std::optional<absl::Duration> step_deadline;
  // Queue the call until the channel is ready instead of failing at once with
  // UNAVAILABLE while the server is unreachable (bounded by the deadline).
  bool wait_for_ready = false;
  // Extra request metadata, e.g. a routing header for a proxy.
  std::vector<std::pair<std::string, std::string>> metadata;
};

// The request header naming the session a call is about ("sessions/{id}"),
// sent with every call on a session, so that a proxy in front of several
// replicas can send one session's calls to one replica (session affinity:
// HAProxy's `balance hdr(x-rbplan-session)`; docs/SCALING.md). Calls without
// a session yet (CreateSession without a session_id) have none.
inline constexpr char kSessionHeader[] = "x-rbplan-session";

// What a plan asks for beyond the session's name; unset fields take the
// session's defaults (PlannerConfig.default_budget and max_iterations).
struct PlanOptions {
  std::optional<absl::Duration> budget;
  std::optional<int64_t> max_iterations;
  // Return the search trees to this depth (0: the root only).
  std::optional<int32_t> tree_depth;
};

class PlanningClient {
 public:
  // Builds a channel to options.target. Connecting is lazy: an unreachable
  // server shows up as UNAVAILABLE on the first call (or use WaitForReady).
  static absl::StatusOr<std::unique_ptr<PlanningClient>> Connect(ClientOptions options);
  // Over an existing channel (in-process servers, shared channels, tests).
  PlanningClient(std::shared_ptr<grpc::Channel> channel, ClientOptions options);

  PlanningClient(const PlanningClient&) = delete;
  PlanningClient& operator=(const PlanningClient&) = delete;

  // OK once the channel is connected, DEADLINE_EXCEEDED if not within `timeout`.
  absl::Status WaitForReady(absl::Duration timeout);
  // The grpc.health.v1 status of `service` ("" is the whole server).
  absl::StatusOr<grpc::health::v1::HealthCheckResponse::ServingStatus> CheckHealth(
      absl::string_view service = "", const CallOptions& call = {});
  // The server's version and API package ("rbplan.v1"): what a client checks
  // before relying on something newer than the API's first release.
  absl::StatusOr<rbplan::v1::ServerInfo> GetServerInfo(const CallOptions& call = {});
  // The models the server serves, in name order: the SessionConfig field
  // that selects each, and the sizes and actions of its default scenario.
  absl::StatusOr<rbplan::v1::ListModelsResponse> ListModels(const CallOptions& call = {});

  absl::StatusOr<rbplan::v1::Session> CreateSession(const rbplan::v1::CreateSessionRequest& request,
                                                    const CallOptions& call = {});
  // `session_id` empty: the server draws one.
  absl::StatusOr<rbplan::v1::Session> CreateSession(const rbplan::v1::SessionConfig& config,
                                                    absl::string_view session_id = "",
                                                    const CallOptions& call = {});

  // `name` is "sessions/{id}" or the bare id.
  absl::StatusOr<rbplan::v1::Session> GetSession(absl::string_view name,
                                                 const CallOptions& call = {});
  // One page; page_size 0 is the server's default.
  absl::StatusOr<rbplan::v1::ListSessionsResponse> ListSessions(int32_t page_size = 0,
                                                                absl::string_view page_token = "",
                                                                const CallOptions& call = {});
  // Every page, in name order, stopping after `max_sessions` sessions. Each
  // page is a call with its own deadline.
  absl::StatusOr<std::vector<rbplan::v1::Session>> ListAllSessions(int64_t max_sessions = 100'000,
                                                                   const CallOptions& call = {});
  absl::Status DeleteSession(absl::string_view name, const CallOptions& call = {});

  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> UpdateBelief(
      const rbplan::v1::UpdateBeliefRequest& request, const CallOptions& call = {});
  // `expected_step` is the session's step before this update (Session.step or
  // the previous response's step): it makes a retry safe.
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> UpdateBelief(
      absl::string_view name, int32_t action, absl::Span<const double> observation,
      int64_t expected_step, const CallOptions& call = {});
  // The same with a structured observation (UpdateBeliefRequest.landmark_observation,
  // the search-and-rescue model's): readings and detections by landmark index.
  // Sent even when empty (nothing was read).
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> UpdateBelief(
      absl::string_view name, int32_t action, const rbplan::v1::LandmarkObservation& observation,
      int64_t expected_step, const CallOptions& call = {});

  absl::StatusOr<rbplan::v1::PlanResponse> Plan(const rbplan::v1::PlanRequest& request,
                                                const CallOptions& call = {});
  absl::StatusOr<rbplan::v1::PlanResponse> Plan(absl::string_view name,
                                                const PlanOptions& plan = {},
                                                const CallOptions& call = {});

  // `name` is "sessions/{id}", "sessions/{id}/belief" or the bare id.
  absl::StatusOr<rbplan::v1::Belief> GetBelief(absl::string_view name,
                                               const CallOptions& call = {});

  // Opens a Run stream: sends `start` and waits for the first response (the
  // session and the first plan), within the step deadline. The stream's
  // deadline (call.deadline, default_stream_deadline) bounds its whole life.
  absl::StatusOr<std::unique_ptr<RunStream>> StartRun(const rbplan::v1::RunStart& start,
                                                      const CallOptions& call = {});

  const ClientOptions& options() const { return options_; }
  const std::shared_ptr<grpc::Channel>& channel() const { return channel_; }

 private:
  // A context with the call's deadline, wait-for-ready flag and metadata,
  // and kSessionHeader when `session` is not empty.
  std::unique_ptr<grpc::ClientContext> MakeContext(const CallOptions& call,
                                                   absl::Duration fallback_deadline,
                                                   absl::string_view session = "") const;

  ClientOptions options_;
  std::shared_ptr<grpc::Channel> channel_;
  std::unique_ptr<rbplan::v1::PlanningService::Stub> stub_;
  std::unique_ptr<grpc::health::v1::Health::Stub> health_stub_;
};

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_PLANNING_CLIENT_H_
