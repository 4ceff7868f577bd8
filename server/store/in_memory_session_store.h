#ifndef RBPLAN_SERVER_STORE_IN_MEMORY_SESSION_STORE_H_
#define RBPLAN_SERVER_STORE_IN_MEMORY_SESSION_STORE_H_

#include <map>
#include <memory>
#include <shared_mutex>
#include <string>

#include "absl/base/thread_annotations.h"
#include "server/store/session_store.h"

namespace rbplan::server {

// The default store: a map in the server's memory (nothing to install,
// nothing survives a restart). Records are shared, not copied, on Get.
class InMemorySessionStore final : public SessionStore {
 public:
  absl::Status CreateWithin(std::shared_ptr<const SessionRecord> record,
                            int64_t max_sessions) override;
  absl::StatusOr<VersionedRecord> Get(absl::string_view name) const override;
  absl::StatusOr<int64_t> Put(std::shared_ptr<const SessionRecord> record,
                              int64_t expected_version) override;
  absl::Status Delete(absl::string_view name) override;
  absl::StatusOr<SessionPage> List(int page_size, absl::string_view after_name) const override;
  absl::StatusOr<int64_t> Count() const override;

 private:
  mutable std::shared_mutex mutex_;
  // std::less<> lets string_view keys look up without a copy.
  std::map<std::string, VersionedRecord, std::less<>> records_ ABSL_GUARDED_BY(mutex_);
};

}  // namespace rbplan::server

#endif  // RBPLAN_SERVER_STORE_IN_MEMORY_SESSION_STORE_H_
