#ifndef RBPLAN_SERVER_AUTH_PRINCIPAL_H_
#define RBPLAN_SERVER_AUTH_PRINCIPAL_H_

#include <string>

namespace rbplan::server {

// Who a call comes from, as authentication established it. Without
// authentication (no --auth-tokens, no client certificates) every call is
// the anonymous principal, and every session is its.
struct Principal {
  // Empty: anonymous.
  std::string name;
  // May list, read and delete every principal's sessions.
  bool admin = false;
  // ROLE_METRICS: may scrape /metrics (--metrics-auth=token), and every
  // gRPC call but health checks is PERMISSION_DENIED.
  bool metrics_only = false;

  bool anonymous() const { return name.empty(); }
  // Sessions it may see and drive: its own. An admin also sees (lists,
  // reads, deletes) the others'.
  bool Owns(const std::string& owner) const { return owner == name; }
  bool Sees(const std::string& owner) const { return admin || Owns(owner); }
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_AUTH_PRINCIPAL_H_
