#include "server/store/session_listing.h"

#include <algorithm>
#include <memory>

#include "absl/strings/escaping.h"
#include "absl/strings/str_cat.h"
#include "wire/session_name.h"

namespace rbplan::server {

absl::StatusOr<v1::ListSessionsResponse> ListVisibleSessions(
    const SessionStore& store, const v1::ListSessionsRequest& request,
    const std::function<bool(const std::string& owner)>& visible) {
  if (request.page_size() < 0) {
    return absl::InvalidArgumentError(
        absl::StrCat("page_size: must be >= 0, got ", request.page_size()));
  }
  const int page_size = request.page_size() == 0
                            ? kDefaultSessionPageSize
                            : std::min(request.page_size(), kMaxSessionPageSize);
  std::string after;
  if (!request.page_token().empty()) {
    if (!absl::WebSafeBase64Unescape(request.page_token(), &after) ||
        !ParseSessionName(after, "page_token").ok()) {
      return absl::InvalidArgumentError(
          "page_token: not a next_page_token returned by ListSessions");
    }
  }
  v1::ListSessionsResponse response;
  bool more = true;
  while (more && response.sessions_size() < page_size) {
    const absl::StatusOr<SessionPage> page = store.List(page_size, after);
    if (!page.ok()) return page.status();
    more = page->more;
    for (const ListedSession& listed : page->sessions) {
      after = listed.resource.name();
      if (!visible(listed.owner)) continue;
      if (response.sessions_size() == page_size) {
        more = true;
        break;
      }
      *response.add_sessions() = listed.resource;
    }
    if (page->sessions.empty()) break;
  }
  if (more && response.sessions_size() > 0) {
    response.set_next_page_token(
        absl::WebSafeBase64Escape(response.sessions(response.sessions_size() - 1).name()));
  }
  return response;
}

void ForEachStoredSession(const SessionStore& store,
                          const std::function<void(const ListedSession&)>& visit) {
  std::string after;
  for (absl::StatusOr<SessionPage> page = store.List(kMaxSessionPageSize, after);
       page.ok() && !page->sessions.empty(); page = store.List(kMaxSessionPageSize, after)) {
    for (const ListedSession& listed : page->sessions) visit(listed);
    if (!page->more) break;
    after = page->sessions.back().resource.name();
  }
}

}  // namespace rbplan::server
