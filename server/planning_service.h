#ifndef RBPLAN_SERVER_PLANNING_SERVICE_H_
#define RBPLAN_SERVER_PLANNING_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include "rbplan/v1/planning_service.grpc.pb.h"
#include "server/server_metrics.h"
#include "server/session_manager.h"

namespace rbplan::server {

// rbplan.v1.PlanningService on gRPC's callback API: each handler checks
// nothing itself, hands the request to the session manager and finishes the
// call with what comes back (see docs/API.md for the behaviour).
class PlanningServiceImpl final : public v1::PlanningService::CallbackService {
 public:
  // Neither is owned; `metrics` may be null.
  PlanningServiceImpl(SessionManager* sessions, ServerMetrics* metrics)
      : sessions_(sessions), metrics_(metrics) {}

  grpc::ServerUnaryReactor* CreateSession(grpc::CallbackServerContext* context,
                                          const v1::CreateSessionRequest* request,
                                          v1::Session* response) override;
  grpc::ServerUnaryReactor* GetSession(grpc::CallbackServerContext* context,
                                       const v1::GetSessionRequest* request,
                                       v1::Session* response) override;
  grpc::ServerUnaryReactor* ListSessions(grpc::CallbackServerContext* context,
                                         const v1::ListSessionsRequest* request,
                                         v1::ListSessionsResponse* response) override;
  grpc::ServerUnaryReactor* DeleteSession(grpc::CallbackServerContext* context,
                                          const v1::DeleteSessionRequest* request,
                                          google::protobuf::Empty* response) override;
  grpc::ServerUnaryReactor* UpdateBelief(grpc::CallbackServerContext* context,
                                         const v1::UpdateBeliefRequest* request,
                                         v1::UpdateBeliefResponse* response) override;
  grpc::ServerUnaryReactor* Plan(grpc::CallbackServerContext* context,
                                 const v1::PlanRequest* request,
                                 v1::PlanResponse* response) override;
  grpc::ServerUnaryReactor* GetBelief(grpc::CallbackServerContext* context,
                                      const v1::GetBeliefRequest* request,
                                      v1::Belief* response) override;
  grpc::ServerBidiReactor<v1::RunRequest, v1::RunResponse>* Run(
      grpc::CallbackServerContext* context) override;

 private:
  SessionManager* const sessions_;
  ServerMetrics* const metrics_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_PLANNING_SERVICE_H_
