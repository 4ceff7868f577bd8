#ifndef RBPLAN_TESTS_INTEGRATION_SERVER_PROCESS_H_
#define RBPLAN_TESTS_INTEGRATION_SERVER_PROCESS_H_

#include <grpcpp/grpcpp.h>
#include <sys/types.h>

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace rbplan::testing {

// The real rbplan-server binary in a child process, on 127.0.0.1 with the
// ports picked by the system (--port=0, --metrics-port=0), found from the
// lines it prints. Stopped (SIGTERM, then SIGKILL) on destruction if still
// running.
class ServerProcess {
 public:
  // `flags` come after the defaults, so they override them.
  static absl::StatusOr<std::unique_ptr<ServerProcess>> Start(
      const std::vector<std::string>& flags = {});
  ~ServerProcess();

  const std::string& first_line() const { return first_line_; }
  const std::string& address() const { return address_; }
  // Empty when metrics are off.
  const std::string& metrics_address() const { return metrics_address_; }
  int metrics_port() const;
  std::shared_ptr<grpc::Channel> Channel() const;

  void Signal(int signal_number) const;
  // SIGTERM, then the exit code (nullopt when it does not exit in time). A
  // clean shutdown is 0; a sanitizer report in the server makes it non-zero.
  std::optional<int> Stop(absl::Duration timeout = absl::Seconds(60));
  // The exit code once the process has exited, or nullopt after `timeout`.
  std::optional<int> WaitForExit(absl::Duration timeout);

 private:
  ServerProcess() = default;

  pid_t pid_ = -1;
  int stdout_fd_ = -1;
  bool exited_ = false;
  std::string first_line_;
  std::string address_;
  std::string metrics_address_;
};

// A client deadline `timeout` from now.
void SetTimeout(grpc::ClientContext* context, absl::Duration timeout);

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_INTEGRATION_SERVER_PROCESS_H_
