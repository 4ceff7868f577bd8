#ifndef RBPLAN_TESTS_CLIENTS_SERVER_PROCESS_H_
#define RBPLAN_TESTS_CLIENTS_SERVER_PROCESS_H_

// rbplan-server as a child process for tests that exercise the client over
// real loopback gRPC: started on a free port (--port 0), its address read from
// the first stdout line, stopped (SIGTERM, then SIGKILL) by the destructor.

#include <sys/types.h>

#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace rbplan::client_tests {

class ServerProcess {
 public:
  // Runs `binary --host 127.0.0.1 --port 0 extra_args...` and waits at most
  // `startup_timeout` for "listening on HOST:PORT".
  static absl::StatusOr<std::unique_ptr<ServerProcess>> Start(
      const std::string& binary, const std::vector<std::string>& extra_args,
      absl::Duration startup_timeout = absl::Seconds(30));
  ~ServerProcess();

  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  // "127.0.0.1:PORT".
  const std::string& address() const { return address_; }
  // SIGTERM, then SIGKILL after `grace`; returns the wait status. Idempotent.
  int Stop(absl::Duration grace = absl::Seconds(10));

 private:
  ServerProcess(pid_t pid, int stdout_fd) : pid_(pid), stdout_fd_(stdout_fd) {}
  absl::Status ReadAddress(absl::Duration timeout);

  pid_t pid_;
  int stdout_fd_;
  std::string address_;
  // Drains the server's stdout after the first line so that it never blocks
  // on a full pipe.
  std::thread drain_;
  bool stopped_ = false;
  int wait_status_ = 0;
};

}  // namespace rbplan::client_tests

#endif  // RBPLAN_TESTS_CLIENTS_SERVER_PROCESS_H_
