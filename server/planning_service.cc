#include "server/planning_service.h"

#include <utility>

#include "server/call_reactors.h"
#include "server/run_stream_reactor.h"

namespace rbplan::server {

grpc::ServerUnaryReactor* PlanningServiceImpl::CreateSession(
    grpc::CallbackServerContext* context, const v1::CreateSessionRequest* request,
    v1::Session* response) {
  return AnswerFromWorker(context, response, "CreateSession", metrics_,
                          [this, request](const CallContext& call, Reply<v1::Session> reply) {
                            sessions_->CreateSession(*request, call, std::move(reply));
                          });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::GetSession(grpc::CallbackServerContext* context,
                                                          const v1::GetSessionRequest* request,
                                                          v1::Session* response) {
  absl::StatusOr<v1::Session> session = sessions_->GetSession(*request);
  if (session.ok()) *response = *std::move(session);
  return AnswerNow(context, "GetSession", metrics_, session.status());
}

grpc::ServerUnaryReactor* PlanningServiceImpl::ListSessions(grpc::CallbackServerContext* context,
                                                            const v1::ListSessionsRequest* request,
                                                            v1::ListSessionsResponse* response) {
  absl::StatusOr<v1::ListSessionsResponse> page = sessions_->ListSessions(*request);
  if (page.ok()) *response = *std::move(page);
  return AnswerNow(context, "ListSessions", metrics_, page.status());
}

grpc::ServerUnaryReactor* PlanningServiceImpl::DeleteSession(
    grpc::CallbackServerContext* context, const v1::DeleteSessionRequest* request,
    google::protobuf::Empty* /*response*/) {
  return AnswerNow(context, "DeleteSession", metrics_, sessions_->DeleteSession(*request));
}

grpc::ServerUnaryReactor* PlanningServiceImpl::UpdateBelief(grpc::CallbackServerContext* context,
                                                            const v1::UpdateBeliefRequest* request,
                                                            v1::UpdateBeliefResponse* response) {
  return AnswerFromWorker(
      context, response, "UpdateBelief", metrics_,
      [this, request](const CallContext& call, Reply<v1::UpdateBeliefResponse> reply) {
        sessions_->UpdateBelief(*request, call, std::move(reply));
      });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::Plan(grpc::CallbackServerContext* context,
                                                    const v1::PlanRequest* request,
                                                    v1::PlanResponse* response) {
  return AnswerFromWorker(context, response, "Plan", metrics_,
                          [this, request](const CallContext& call, Reply<v1::PlanResponse> reply) {
                            sessions_->Plan(*request, call, std::move(reply));
                          });
}

grpc::ServerUnaryReactor* PlanningServiceImpl::GetBelief(grpc::CallbackServerContext* context,
                                                         const v1::GetBeliefRequest* request,
                                                         v1::Belief* response) {
  return AnswerFromWorker(context, response, "GetBelief", metrics_,
                          [this, request](const CallContext& call, Reply<v1::Belief> reply) {
                            sessions_->GetBelief(*request, call, std::move(reply));
                          });
}

grpc::ServerBidiReactor<v1::RunRequest, v1::RunResponse>* PlanningServiceImpl::Run(
    grpc::CallbackServerContext* context) {
  return new RunStreamReactor(*context, sessions_, metrics_);
}

}  // namespace rbplan::server
