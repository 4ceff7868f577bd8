#ifndef RBPLAN_TESTS_INTEGRATION_HTTP_GET_H_
#define RBPLAN_TESTS_INTEGRATION_HTTP_GET_H_

#include <optional>
#include <string>

#include "absl/status/statusor.h"

namespace rbplan::testing {

// GET http://127.0.0.1:<port><path> over a plain socket (HTTP/1.0, so the
// server closes the connection after the answer). Returns the body; an
// answer other than 200 is UNAVAILABLE with its status line in the message.
// `headers`: more request header lines, each ending in "\r\n".
absl::StatusOr<std::string> HttpGet(int port, const std::string& path,
                                    const std::string& headers = "");

// The value of the first sample in a Prometheus text exposition whose line
// starts with `metric` and contains every one of `labels` (e.g.
// "method=\"Plan\""); nullopt when there is none.
std::optional<double> MetricValue(const std::string& exposition, const std::string& metric,
                                  const std::initializer_list<std::string>& labels = {});

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_INTEGRATION_HTTP_GET_H_
