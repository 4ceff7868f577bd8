#ifndef RBPLAN_CLIENT_RBPLAN_CLIENT_H_
#define RBPLAN_CLIENT_RBPLAN_CLIENT_H_

// The rbplan C++ client library in one include: PlanningClient (unary calls
// with deadlines and absl::StatusOr results), RunStream (the Run control
// loop), SessionConfig helpers and the wire conversions. See docs/CLIENTS.md.

#include "client/conversions.h"      // IWYU pragma: export
#include "client/planning_client.h"  // IWYU pragma: export
#include "client/retry_policy.h"     // IWYU pragma: export
#include "client/run_stream.h"       // IWYU pragma: export
#include "client/session_config.h"   // IWYU pragma: export

#endif  // RBPLAN_CLIENT_RBPLAN_CLIENT_H_
