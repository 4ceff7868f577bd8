#include "server/planning_service.h"

#include <google/protobuf/empty.pb.h>

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/version/version.h"
#include "server/network/call_principal.h"
#include "server/network/call_reactors.h"
#include "server/network/run_stream_reactor.h"

namespace rbplan::server {

absl::StatusOr<Principal> PlanningServiceImpl::Authenticate(
    const grpc::CallbackServerContext& context) const {
  return CallPrincipal(authenticator_, context);
}

std::shared_ptr<std::atomic<bool>> PlanningServiceImpl::NewCallFlag() {
  return calls_ != nullptr ? calls_->NewCallFlag() : nullptr;
}

grpc::ServerUnaryReactor* PlanningServiceImpl::CreateSession(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* raw_request,
                                                             grpc::ByteBuffer* raw_response) {
  return AnswerFromWorker<v1::CreateSessionRequest, v1::Session>(
      context, raw_request, raw_response, "CreateSession", metrics_, NewCallFlag(),
      Authenticate(*context), [this](const v1::CreateSessionRequest& request, const CallContext& call,
             Reply<v1::Session> reply) {
        sessions_->CreateSession(request, call, std::move(reply));
      });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::GetSession(grpc::CallbackServerContext* context,
                                                          const grpc::ByteBuffer* raw_request,
                                                          grpc::ByteBuffer* raw_response) {
  return AnswerNow<v1::GetSessionRequest>(
      context, raw_request, raw_response, "GetSession", metrics_, Authenticate(*context),
      [this](const v1::GetSessionRequest& request, const Principal& principal) {
        return sessions_->GetSession(request, principal);
      });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::ListSessions(grpc::CallbackServerContext* context,
                                                            const grpc::ByteBuffer* raw_request,
                                                            grpc::ByteBuffer* raw_response) {
  return AnswerNow<v1::ListSessionsRequest>(
      context, raw_request, raw_response, "ListSessions", metrics_, Authenticate(*context),
      [this](const v1::ListSessionsRequest& request, const Principal& principal) {
        return sessions_->ListSessions(request, principal);
      });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::DeleteSession(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* raw_request,
                                                             grpc::ByteBuffer* raw_response) {
  return AnswerNow<v1::DeleteSessionRequest>(
      context, raw_request, raw_response, "DeleteSession", metrics_, Authenticate(*context),
      [this](const v1::DeleteSessionRequest& request,
             const Principal& principal) -> absl::StatusOr<google::protobuf::Empty> {
        if (absl::Status status = sessions_->DeleteSession(request, principal); !status.ok()) {
          return status;
        }
        return google::protobuf::Empty();
      });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::UpdateBelief(grpc::CallbackServerContext* context,
                                                            const grpc::ByteBuffer* raw_request,
                                                            grpc::ByteBuffer* raw_response) {
  return AnswerFromWorker<v1::UpdateBeliefRequest, v1::UpdateBeliefResponse>(
      context, raw_request, raw_response, "UpdateBelief", metrics_, NewCallFlag(),
      Authenticate(*context), [this](const v1::UpdateBeliefRequest& request, const CallContext& call,
             Reply<v1::UpdateBeliefResponse> reply) {
        sessions_->UpdateBelief(request, call, std::move(reply));
      });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::Plan(grpc::CallbackServerContext* context,
                                                    const grpc::ByteBuffer* raw_request,
                                                    grpc::ByteBuffer* raw_response) {
  return AnswerFromWorker<v1::PlanRequest, v1::PlanResponse>(
      context, raw_request, raw_response, "Plan", metrics_, NewCallFlag(),
      Authenticate(*context), [this](const v1::PlanRequest& request, const CallContext& call,
             Reply<v1::PlanResponse> reply) { sessions_->Plan(request, call, std::move(reply)); });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::GetBelief(grpc::CallbackServerContext* context,
                                                         const grpc::ByteBuffer* raw_request,
                                                         grpc::ByteBuffer* raw_response) {
  return AnswerFromWorker<v1::GetBeliefRequest, v1::Belief>(
      context, raw_request, raw_response, "GetBelief", metrics_, NewCallFlag(),
      Authenticate(*context), [this](const v1::GetBeliefRequest& request, const CallContext& call,
             Reply<v1::Belief> reply) { sessions_->GetBelief(request, call, std::move(reply)); });
}

grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* PlanningServiceImpl::Run(
    grpc::CallbackServerContext* context) {
  return new RunStreamReactor(context, sessions_, metrics_, NewCallFlag(), Authenticate(*context));
}

grpc::ServerUnaryReactor* PlanningServiceImpl::GetServerInfo(grpc::CallbackServerContext* context,
                                                             const grpc::ByteBuffer* raw_request,
                                                             grpc::ByteBuffer* raw_response) {
  return AnswerNow<v1::GetServerInfoRequest>(
      context, raw_request, raw_response, "GetServerInfo", metrics_, Authenticate(*context),
      [](const v1::GetServerInfoRequest&, const Principal&) -> absl::StatusOr<v1::ServerInfo> {
        v1::ServerInfo info;
        info.set_version(kVersion);
        info.set_api_package(kApiPackage);
        return info;
      });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::ListModels(grpc::CallbackServerContext* context,
                                                          const grpc::ByteBuffer* raw_request,
                                                          grpc::ByteBuffer* raw_response) {
  return AnswerNow<v1::ListModelsRequest>(
      context, raw_request, raw_response, "ListModels", metrics_, Authenticate(*context),
      [this](const v1::ListModelsRequest&,
             const Principal&) -> absl::StatusOr<v1::ListModelsResponse> { return models_; });
}

}  // namespace rbplan::server
