#include "client/planning_client.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/support/channel_arguments.h>

#include <algorithm>
#include <chrono>
#include <cstdint>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "client/conversions.h"

namespace rbplan::client {
namespace {

// A unary call through `method` of `stub`, translated to StatusOr.
template <typename Response, typename Stub, typename Request, typename Method>
absl::StatusOr<Response> CallUnary(Stub* stub, Method method, grpc::ClientContext* context,
                                   const Request& request) {
  Response response;
  const grpc::Status status = (stub->*method)(context, request, &response);
  if (!status.ok()) return FromGrpcStatus(status);
  return response;
}

std::chrono::system_clock::time_point DeadlineFromNow(absl::Duration timeout) {
  // absl::ToChronoTime saturates an infinite duration, which gRPC reads as
  // "no deadline".
  return absl::ToChronoTime(absl::Now() + timeout);
}

}  // namespace

absl::Status KeepaliveOptions::Validate() const {
  if (time < absl::ZeroDuration() || time == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("keepalive.time: must be finite and >= 0 (0: off)");
  }
  if (time > absl::ZeroDuration() &&
      (timeout <= absl::ZeroDuration() || timeout == absl::InfiniteDuration())) {
    return absl::InvalidArgumentError("keepalive.timeout: must be finite and > 0");
  }
  if (max_pings_without_data < 0) {
    return absl::InvalidArgumentError("keepalive.max_pings_without_data: must be >= 0 (0: any)");
  }
  if (max_reconnect_backoff <= absl::ZeroDuration() ||
      max_reconnect_backoff == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("keepalive.max_reconnect_backoff: must be finite and > 0");
  }
  return absl::OkStatus();
}

absl::Status ClientOptions::Validate() const {
  if (target.empty()) return absl::InvalidArgumentError("target: empty server address");
  if (default_deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("default_deadline must be > 0");
  }
  if (default_stream_deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("default_stream_deadline must be > 0");
  }
  if (default_step_deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("default_step_deadline must be > 0");
  }
  if (max_receive_message_bytes <= 0) {
    return absl::InvalidArgumentError("max_receive_message_bytes must be > 0");
  }
  return keepalive.Validate();
}

grpc::ChannelArguments ClientChannelArguments(const ClientOptions& options) {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(options.max_receive_message_bytes);
  const KeepaliveOptions& keepalive = options.keepalive;
  auto milliseconds = [](absl::Duration d) {
    return static_cast<int>(std::min<int64_t>(absl::ToInt64Milliseconds(d), INT32_MAX));
  };
  if (keepalive.time > absl::ZeroDuration()) {
    arguments.SetInt(GRPC_ARG_KEEPALIVE_TIME_MS, milliseconds(keepalive.time));
    arguments.SetInt(GRPC_ARG_KEEPALIVE_TIMEOUT_MS, milliseconds(keepalive.timeout));
    arguments.SetInt(GRPC_ARG_KEEPALIVE_PERMIT_WITHOUT_CALLS,
                     keepalive.permit_without_calls ? 1 : 0);
    arguments.SetInt(GRPC_ARG_HTTP2_MAX_PINGS_WITHOUT_DATA, keepalive.max_pings_without_data);
  }
  arguments.SetInt(GRPC_ARG_MAX_RECONNECT_BACKOFF_MS,
                   milliseconds(keepalive.max_reconnect_backoff));
  return arguments;
}

absl::StatusOr<std::unique_ptr<PlanningClient>> PlanningClient::Connect(ClientOptions options) {
  if (absl::Status valid = options.Validate(); !valid.ok()) return valid;
  const grpc::ChannelArguments arguments = ClientChannelArguments(options);
  const std::shared_ptr<grpc::ChannelCredentials> credentials =
      options.credentials ? options.credentials : grpc::InsecureChannelCredentials();
  std::shared_ptr<grpc::Channel> channel =
      grpc::CreateCustomChannel(options.target, credentials, arguments);
  if (channel == nullptr) {
    return absl::InvalidArgumentError(absl::StrCat("cannot build a channel to ", options.target));
  }
  return std::make_unique<PlanningClient>(std::move(channel), std::move(options));
}

PlanningClient::PlanningClient(std::shared_ptr<grpc::Channel> channel, ClientOptions options)
    : options_(std::move(options)),
      channel_(std::move(channel)),
      stub_(rbplan::v1::PlanningService::NewStub(channel_)),
      health_stub_(grpc::health::v1::Health::NewStub(channel_)) {}

std::unique_ptr<grpc::ClientContext> PlanningClient::MakeContext(
    const CallOptions& call, absl::Duration fallback_deadline, absl::string_view session) const {
  auto context = std::make_unique<grpc::ClientContext>();
  context->set_deadline(DeadlineFromNow(call.deadline.value_or(fallback_deadline)));
  context->set_wait_for_ready(call.wait_for_ready);
  if (!options_.bearer_token.empty()) {
    context->AddMetadata("authorization", absl::StrCat("Bearer ", options_.bearer_token));
  }
  for (const auto& [key, value] : call.metadata) context->AddMetadata(key, value);
  if (!session.empty()) {
    // A belief's name routes as its session's.
    absl::string_view routed = session;
    absl::ConsumeSuffix(&routed, "/belief");
    context->AddMetadata(kSessionHeader, std::string(routed));
  }
  return context;
}

absl::Status PlanningClient::WaitForReady(absl::Duration timeout) {
  if (channel_->WaitForConnected(DeadlineFromNow(timeout))) return absl::OkStatus();
  return absl::DeadlineExceededError(absl::StrCat("could not connect to ", options_.target,
                                                  " within ", absl::FormatDuration(timeout)));
}

absl::StatusOr<grpc::health::v1::HealthCheckResponse::ServingStatus> PlanningClient::CheckHealth(
    absl::string_view service, const CallOptions& call) {
  grpc::health::v1::HealthCheckRequest request;
  request.set_service(std::string(service));
  auto context = MakeContext(call, options_.default_deadline);
  absl::StatusOr<grpc::health::v1::HealthCheckResponse> response =
      CallUnary<grpc::health::v1::HealthCheckResponse>(
          health_stub_.get(), &grpc::health::v1::Health::Stub::Check, context.get(), request);
  if (!response.ok()) return response.status();
  return response->status();
}

absl::StatusOr<rbplan::v1::Session> PlanningClient::CreateSession(
    const rbplan::v1::CreateSessionRequest& request, const CallOptions& call) {
  auto context = MakeContext(
      call, options_.default_deadline,
      request.session_id().empty() ? std::string() : SessionName(request.session_id()));
  return CallUnary<rbplan::v1::Session>(
      stub_.get(), &rbplan::v1::PlanningService::Stub::CreateSession, context.get(), request);
}

absl::StatusOr<rbplan::v1::Session> PlanningClient::CreateSession(
    const rbplan::v1::SessionConfig& config, absl::string_view session_id,
    const CallOptions& call) {
  rbplan::v1::CreateSessionRequest request;
  *request.mutable_session_config() = config;
  request.set_session_id(SessionId(session_id));
  return CreateSession(request, call);
}

absl::StatusOr<rbplan::v1::ServerInfo> PlanningClient::GetServerInfo(const CallOptions& call) {
  auto context = MakeContext(call, options_.default_deadline);
  return CallUnary<rbplan::v1::ServerInfo>(stub_.get(),
                                           &rbplan::v1::PlanningService::Stub::GetServerInfo,
                                           context.get(), rbplan::v1::GetServerInfoRequest());
}

absl::StatusOr<rbplan::v1::ListModelsResponse> PlanningClient::ListModels(const CallOptions& call) {
  auto context = MakeContext(call, options_.default_deadline);
  return CallUnary<rbplan::v1::ListModelsResponse>(stub_.get(),
                                                   &rbplan::v1::PlanningService::Stub::ListModels,
                                                   context.get(), rbplan::v1::ListModelsRequest());
}

absl::StatusOr<rbplan::v1::Session> PlanningClient::GetSession(absl::string_view name,
                                                               const CallOptions& call) {
  rbplan::v1::GetSessionRequest request;
  request.set_name(SessionName(name));
  auto context = MakeContext(call, options_.default_deadline, request.name());
  return CallUnary<rbplan::v1::Session>(stub_.get(), &rbplan::v1::PlanningService::Stub::GetSession,
                                        context.get(), request);
}

absl::StatusOr<rbplan::v1::ListSessionsResponse> PlanningClient::ListSessions(
    int32_t page_size, absl::string_view page_token, const CallOptions& call) {
  rbplan::v1::ListSessionsRequest request;
  request.set_page_size(page_size);
  request.set_page_token(std::string(page_token));
  auto context = MakeContext(call, options_.default_deadline);
  return CallUnary<rbplan::v1::ListSessionsResponse>(
      stub_.get(), &rbplan::v1::PlanningService::Stub::ListSessions, context.get(), request);
}

absl::StatusOr<std::vector<rbplan::v1::Session>> PlanningClient::ListAllSessions(
    int64_t max_sessions, const CallOptions& call) {
  std::vector<rbplan::v1::Session> sessions;
  std::string token;
  // Bounded by max_sessions: each page adds at least one session or ends the
  // loop, so a server that kept returning tokens cannot keep us here.
  while (static_cast<int64_t>(sessions.size()) < max_sessions) {
    absl::StatusOr<rbplan::v1::ListSessionsResponse> page = ListSessions(0, token, call);
    if (!page.ok()) return page.status();
    for (rbplan::v1::Session& session : *page->mutable_sessions()) {
      if (static_cast<int64_t>(sessions.size()) >= max_sessions) break;
      sessions.push_back(std::move(session));
    }
    if (page->next_page_token().empty() || page->sessions_size() == 0) break;
    token = page->next_page_token();
  }
  return sessions;
}

absl::Status PlanningClient::DeleteSession(absl::string_view name, const CallOptions& call) {
  rbplan::v1::DeleteSessionRequest request;
  request.set_name(SessionName(name));
  auto context = MakeContext(call, options_.default_deadline, request.name());
  return CallUnary<google::protobuf::Empty>(
             stub_.get(), &rbplan::v1::PlanningService::Stub::DeleteSession, context.get(), request)
      .status();
}

absl::StatusOr<rbplan::v1::UpdateBeliefResponse> PlanningClient::UpdateBelief(
    const rbplan::v1::UpdateBeliefRequest& request, const CallOptions& call) {
  auto context = MakeContext(call, options_.default_deadline, request.name());
  return CallUnary<rbplan::v1::UpdateBeliefResponse>(
      stub_.get(), &rbplan::v1::PlanningService::Stub::UpdateBelief, context.get(), request);
}

absl::StatusOr<rbplan::v1::UpdateBeliefResponse> PlanningClient::UpdateBelief(
    absl::string_view name, int32_t action, absl::Span<const double> observation,
    int64_t expected_step, const CallOptions& call) {
  rbplan::v1::UpdateBeliefRequest request;
  request.set_name(SessionName(name));
  request.set_action(action);
  request.mutable_observation()->Add(observation.begin(), observation.end());
  request.set_expected_step(expected_step);
  return UpdateBelief(request, call);
}

absl::StatusOr<rbplan::v1::UpdateBeliefResponse> PlanningClient::UpdateBelief(
    absl::string_view name, int32_t action, const rbplan::v1::LandmarkObservation& observation,
    int64_t expected_step, const CallOptions& call) {
  rbplan::v1::UpdateBeliefRequest request;
  request.set_name(SessionName(name));
  request.set_action(action);
  *request.mutable_landmark_observation() = observation;
  request.set_expected_step(expected_step);
  return UpdateBelief(request, call);
}

absl::StatusOr<rbplan::v1::PlanResponse> PlanningClient::Plan(
    const rbplan::v1::PlanRequest& request, const CallOptions& call) {
  auto context = MakeContext(call, options_.default_deadline, request.name());
  return CallUnary<rbplan::v1::PlanResponse>(stub_.get(), &rbplan::v1::PlanningService::Stub::Plan,
                                             context.get(), request);
}

absl::StatusOr<rbplan::v1::PlanResponse> PlanningClient::Plan(absl::string_view name,
                                                              const PlanOptions& plan,
                                                              const CallOptions& call) {
  rbplan::v1::PlanRequest request;
  request.set_name(SessionName(name));
  if (plan.budget) *request.mutable_budget() = ToProtoDuration(*plan.budget);
  if (plan.max_iterations) request.set_max_iterations(*plan.max_iterations);
  if (plan.tree_depth) request.set_tree_depth(*plan.tree_depth);
  return Plan(request, call);
}

absl::StatusOr<rbplan::v1::Belief> PlanningClient::GetBelief(absl::string_view name,
                                                             const CallOptions& call) {
  rbplan::v1::GetBeliefRequest request;
  // The belief is the singleton sub-resource of its session.
  std::string full = SessionName(name);
  if (!absl::EndsWith(full, "/belief")) absl::StrAppend(&full, "/belief");
  request.set_name(full);
  auto context = MakeContext(call, options_.default_deadline, request.name());
  return CallUnary<rbplan::v1::Belief>(stub_.get(), &rbplan::v1::PlanningService::Stub::GetBelief,
                                       context.get(), request);
}

absl::StatusOr<std::unique_ptr<RunStream>> PlanningClient::StartRun(
    const rbplan::v1::RunStart& start, const CallOptions& call) {
  const absl::Duration step_deadline = call.step_deadline.value_or(options_.default_step_deadline);
  if (step_deadline <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("step_deadline: must be > 0");
  }
  const std::string session = start.has_create()
                                  ? (start.create().session_id().empty()
                                         ? std::string()
                                         : SessionName(start.create().session_id()))
                                  : (start.name().empty() ? std::string()
                                                          : SessionName(start.name()));
  return RunStream::Open(stub_.get(), MakeContext(call, options_.default_stream_deadline, session),
                         start, step_deadline);
}

}  // namespace rbplan::client
