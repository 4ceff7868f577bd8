#include "server/network/call_principal.h"

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

absl::StatusOr<Principal> CallPrincipal(Authenticator* authenticator,
                                        const grpc::CallbackServerContext& context) {
  if (authenticator == nullptr) return Principal();
  std::optional<absl::string_view> authorization;
  const auto& metadata = context.client_metadata();
  if (auto it = metadata.find("authorization"); it != metadata.end()) {
    authorization = absl::string_view(it->second.data(), it->second.size());
  }
  // The verified client certificate's common name (mutual TLS), if any.
  std::string certificate_name;
  if (const std::shared_ptr<const grpc::AuthContext> auth = context.auth_context();
      auth != nullptr) {
    const std::vector<grpc::string_ref> names =
        auth->FindPropertyValues(GRPC_X509_CN_PROPERTY_NAME);
    if (!names.empty()) certificate_name.assign(names.front().data(), names.front().size());
  }
  absl::StatusOr<Principal> principal =
      authenticator->Authenticate(authorization, certificate_name);
  if (principal.ok() && principal->metrics_only) {
    return absl::PermissionDeniedError(
        absl::StrCat("principal \"", principal->name,
                     "\" has ROLE_METRICS: its token may scrape /metrics and call nothing else"));
  }
  return principal;
}

}  // namespace rbplan::server
