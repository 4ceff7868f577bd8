#ifndef RBPLAN_SERVER_STORE_SESSION_LISTING_H_
#define RBPLAN_SERVER_STORE_SESSION_LISTING_H_

#include <functional>
#include <string>

#include "absl/status/statusor.h"
#include "rbplan/v1/planning_service.pb.h"
#include "server/store/session_store.h"

namespace rbplan::server {

// ListSessions' page sizes (AIP-158): 0 asks for the default; more than the
// maximum is coerced to it.
inline constexpr int kDefaultSessionPageSize = 50;
inline constexpr int kMaxSessionPageSize = 1000;

// One page of ListSessions over `store`, with only the sessions whose owner
// `visible` accepts (the caller's own; an admin's: all). The store is read
// page by page until this page is full or the store ends; the token names
// the last session listed, never one the caller may not see.
// INVALID_ARGUMENT for a negative page_size or a token ListSessions did not
// give.
absl::StatusOr<v1::ListSessionsResponse> ListVisibleSessions(
    const SessionStore& store, const v1::ListSessionsRequest& request,
    const std::function<bool(const std::string& owner)>& visible);

// Calls `visit` with every session the store holds now, in name order, as
// a listing gives it (no belief decoded); a store that cannot be read stops
// the walk where it failed.
void ForEachStoredSession(const SessionStore& store,
                          const std::function<void(const ListedSession&)>& visit);

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_SESSION_LISTING_H_
