#ifndef RBPLAN_SERVER_PLANNING_SERVICE_H_
#define RBPLAN_SERVER_PLANNING_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <atomic>
#include <memory>
#include <utility>

#include "rbplan/v1/planning_service.grpc.pb.h"
#include "server/auth/authenticator.h"
#include "server/network/in_flight_calls.h"
#include "server/metrics/server_metrics.h"
#include "server/session_manager.h"

namespace rbplan::server {

// Every method of rbplan.v1.PlanningService on gRPC's callback API, taking
// and giving raw bytes. Raw because gRPC's typed handlers answer a request
// that does not parse with UNIMPLEMENTED and no message (and protobuf logs a
// line for each one whose string fields are not UTF-8); parsed here, such a
// request gets INVALID_ARGUMENT naming the field (wire_decoding.h).
using RawPlanningService = v1::PlanningService::WithRawCallbackMethod_CreateSession<
    v1::PlanningService::WithRawCallbackMethod_GetSession<
        v1::PlanningService::WithRawCallbackMethod_ListSessions<
            v1::PlanningService::WithRawCallbackMethod_DeleteSession<
                v1::PlanningService::WithRawCallbackMethod_UpdateBelief<
                    v1::PlanningService::WithRawCallbackMethod_Plan<
                        v1::PlanningService::WithRawCallbackMethod_GetBelief<
                            v1::PlanningService::WithRawCallbackMethod_Run<
                                v1::PlanningService::WithRawCallbackMethod_GetServerInfo<
                                    v1::PlanningService::WithRawCallbackMethod_ListModels<
                                        v1::PlanningService::Service>>>>>>>>>>;

// The service: each handler parses the request, checks nothing itself,
// hands it to the session manager and finishes the call with what comes
// back (see docs/API.md for the behaviour).
class PlanningServiceImpl final : public RawPlanningService {
 public:
  // None of the pointers is owned; `metrics`, `calls` and `authenticator`
  // may be null. `models` is ListModels' answer, built once when the server
  // starts (wire/model_descriptions.h): the served models do not change
  // while it runs. `calls` hands out the cancellation flags of the calls
  // that run on workers (a shutdown cancels them from the inside when its
  // grace ends); without `authenticator` every call is the anonymous
  // principal.
  PlanningServiceImpl(SessionManager* sessions, ServerMetrics* metrics,
                      v1::ListModelsResponse models, InFlightCalls* calls = nullptr,
                      Authenticator* authenticator = nullptr)
      : sessions_(sessions),
        metrics_(metrics),
        models_(std::move(models)),
        calls_(calls),
        authenticator_(authenticator) {}

  // Each request is the serialized XRequest of the method's name; each
  // response gets the serialized answer.
  grpc::ServerUnaryReactor* CreateSession(grpc::CallbackServerContext* context,
                                          const grpc::ByteBuffer* request,
                                          grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* GetSession(grpc::CallbackServerContext* context,
                                       const grpc::ByteBuffer* request,
                                       grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* ListSessions(grpc::CallbackServerContext* context,
                                         const grpc::ByteBuffer* request,
                                         grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* DeleteSession(grpc::CallbackServerContext* context,
                                          const grpc::ByteBuffer* request,
                                          grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* UpdateBelief(grpc::CallbackServerContext* context,
                                         const grpc::ByteBuffer* request,
                                         grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* Plan(grpc::CallbackServerContext* context,
                                 const grpc::ByteBuffer* request,
                                 grpc::ByteBuffer* response) override;
  grpc::ServerUnaryReactor* GetBelief(grpc::CallbackServerContext* context,
                                      const grpc::ByteBuffer* request,
                                      grpc::ByteBuffer* response) override;
  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* Run(
      grpc::CallbackServerContext* context) override;
  // The build's version (core/version/version.h) and API package; asks the
  // caller for the same credentials as every other call.
  grpc::ServerUnaryReactor* GetServerInfo(grpc::CallbackServerContext* context,
                                          const grpc::ByteBuffer* request,
                                          grpc::ByteBuffer* response) override;
  // The served models as built at start; the same credentials again.
  grpc::ServerUnaryReactor* ListModels(grpc::CallbackServerContext* context,
                                       const grpc::ByteBuffer* request,
                                       grpc::ByteBuffer* response) override;

 private:
  // A new call's cancellation flag; null (the call makes its own) without
  // calls_.
  std::shared_ptr<std::atomic<bool>> NewCallFlag();
  // Who the call is from: its bearer token or client certificate; the
  // anonymous principal without an authenticator; UNAUTHENTICATED.
  absl::StatusOr<Principal> Authenticate(const grpc::CallbackServerContext& context) const;

  SessionManager* const sessions_;
  ServerMetrics* const metrics_;
  const v1::ListModelsResponse models_;
  InFlightCalls* const calls_;
  Authenticator* const authenticator_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_PLANNING_SERVICE_H_
