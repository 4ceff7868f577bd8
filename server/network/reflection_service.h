#ifndef RBPLAN_SERVER_NETWORK_REFLECTION_SERVICE_H_
#define RBPLAN_SERVER_NETWORK_REFLECTION_SERVICE_H_

#include <grpcpp/grpcpp.h>

#include <string>
#include <vector>

#include "grpc/reflection/v1alpha/reflection.grpc.pb.h"
#include "server/auth/authenticator.h"
#include "server/network/reflection_access.h"

namespace rbplan::server {

// Raw, as PlanningServiceImpl is (planning_service.h): requests are parsed
// by rbplan's UTF-8-checking walker, so a hostile request is
// INVALID_ARGUMENT naming its field instead of a protobuf log line.
using RawReflectionService =
    grpc::reflection::v1alpha::ServerReflection::WithRawCallbackMethod_ServerReflectionInfo<
        grpc::reflection::v1alpha::ServerReflection::Service>;

// grpc.reflection.v1alpha.ServerReflection, answered from the descriptors
// compiled into the server (protobuf's generated pool), as gRPC's own
// reflection plugin does; rbplan serves it itself so that it can ask for
// credentials (gRPC's plugin cannot).
//
// Each request on the stream gets one response: the services, a file by
// name or by a symbol or extension it declares (with the files it imports
// that this stream has not been sent yet), or the extension numbers of a
// message type; what is not there is an error_response with NOT_FOUND.
class ReflectionService final : public RawReflectionService {
 public:
  // `services`: the full names ListServices reports. `authenticator` (not
  // owned) may be null: every caller is anonymous; with `kOpen` it is not
  // asked.
  ReflectionService(std::vector<std::string> services, ReflectionAccess access,
                    Authenticator* authenticator)
      : services_(std::move(services)), access_(access), authenticator_(authenticator) {}

  grpc::ServerBidiReactor<grpc::ByteBuffer, grpc::ByteBuffer>* ServerReflectionInfo(
      grpc::CallbackServerContext* context) override;

 private:
  const std::vector<std::string> services_;
  const ReflectionAccess access_;
  Authenticator* const authenticator_;
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_REFLECTION_SERVICE_H_
