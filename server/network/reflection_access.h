#ifndef RBPLAN_SERVER_NETWORK_REFLECTION_ACCESS_H_
#define RBPLAN_SERVER_NETWORK_REFLECTION_ACCESS_H_

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// Who may use server reflection (--reflection).
enum class ReflectionAccess {
  // Not served: UNIMPLEMENTED, as for any unknown service.
  kOff,
  // Every caller, credentials or not (it describes the API, not sessions).
  kOpen,
  // The same credentials as every other call (so nobody needs any without
  // --auth-tokens or client certificates): the default.
  kAuthenticated,
};
// "off", "open" or "authenticated"; INVALID_ARGUMENT naming the flag.
absl::StatusOr<ReflectionAccess> ParseReflectionAccess(absl::string_view text);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_NETWORK_REFLECTION_ACCESS_H_
