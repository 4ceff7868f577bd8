#ifndef RBPLAN_TESTS_SUPPORT_SERVER_PROCESS_H_
#define RBPLAN_TESTS_SUPPORT_SERVER_PROCESS_H_

// The real rbplan-server binary as a child process, for the tests that talk
// to it over loopback gRPC (tests/integration, tests/clients, tests/sim): on
// 127.0.0.1 with the ports picked by the system (--port=0, --metrics-port=0),
// found from the lines it prints. Its stderr is passed on to the test's and
// kept for inspection. Stopped (SIGTERM, then SIGKILL) on destruction if
// still running.

#include <grpcpp/grpcpp.h>
#include <sys/types.h>

#include <cstdint>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/time/time.h"

namespace rbplan::testing {

class ServerProcess {
 public:
  // Runs the server with `--host=127.0.0.1 --port=0 --metrics-port=0
  // --workers=2` and then `flags`, which therefore override the defaults
  // (`--metrics-port=-1` turns metrics off), and waits at most
  // `startup_timeout` for its "listening on HOST:PORT" line (and the
  // "metrics on HOST:PORT" line when metrics are on). The binary is
  // $RBPLAN_SERVER_BINARY when set, else the build's rbplan-server.
  //
  // Unless the flags say otherwise, the server gets `--drain-delay=0`: a
  // test's server has no load balancer to wait for on SIGTERM.
  static absl::StatusOr<std::unique_ptr<ServerProcess>> Start(
      const std::vector<std::string>& flags = {},
      absl::Duration startup_timeout = absl::Seconds(30));

  // Start with more control.
  struct Options {
    std::vector<std::string> flags;
    absl::Duration startup_timeout = absl::Seconds(30);
    // The shutdown flags as the server has them (no --drain-delay=0).
    bool server_default_drain = false;
    // Set before exec: RLIMIT_NOFILE (soft and hard) of the server, e.g. to
    // exhaust its descriptors with a few dozen connections.
    std::optional<uint64_t> open_files_limit;
  };
  static absl::StatusOr<std::unique_ptr<ServerProcess>> Start(const Options& options);
  ~ServerProcess();

  ServerProcess(const ServerProcess&) = delete;
  ServerProcess& operator=(const ServerProcess&) = delete;

  // The first line the server printed, "listening on HOST:PORT".
  const std::string& first_line() const { return first_line_; }
  // "127.0.0.1:PORT".
  const std::string& address() const { return address_; }
  // Empty when metrics are off.
  const std::string& metrics_address() const { return metrics_address_; }
  // -1 when metrics are off.
  int metrics_port() const;
  // What the server has written to stderr so far (its first MiB), e.g. to
  // check that a request made it log nothing.
  std::string stderr_text() const;
  // A new insecure channel to address() (64 MiB receive limit).
  std::shared_ptr<grpc::Channel> Channel() const;

  // Sends `signal_number` unless the process has been reaped.
  void Signal(int signal_number) const;
  // SIGTERM, then the exit code (128 + signal when killed by one; nullopt
  // when it does not exit within `timeout`). A clean shutdown is 0; a
  // sanitizer report in the server makes it non-zero. Once the process has
  // exited, returns its exit code again without signalling.
  std::optional<int> Stop(absl::Duration timeout = absl::Seconds(60));
  // The exit code once the process has exited, or nullopt after `timeout`.
  std::optional<int> WaitForExit(absl::Duration timeout);

 private:
  ServerProcess(pid_t pid, int stdout_fd, int stderr_fd);
  // Reads the startup lines, then drains the rest of stdout in drain_.
  absl::Status ReadStartupLines(bool metrics_on, absl::Duration timeout);

  pid_t pid_;
  int stdout_fd_;
  std::optional<int> exit_code_;
  std::string first_line_;
  std::string address_;
  std::string metrics_address_;
  // Reads the server's stdout after the startup lines so that it never
  // blocks on a full pipe; ends at EOF, when the server exits.
  std::thread drain_;
  int stderr_fd_;
  mutable std::mutex stderr_mutex_;
  std::string stderr_text_;  // guarded by stderr_mutex_
  // Copies the server's stderr to the test's and into stderr_text_ from the
  // start; ends at EOF.
  std::thread stderr_reader_;
};

// The one server a test suite shares (a process launch per suite, not per
// test): Start() from SetUpTestSuite, Stop() from TearDownTestSuite. Stop()
// expects a clean exit code, so that a leak or a sanitizer report in the
// server (scripts/asan.sh) fails the suite.
class SuiteServer {
 public:
  // A failure to start is a test failure; get() then stays null.
  void Start(const std::vector<std::string>& flags);
  void Stop();
  ServerProcess* get() const { return server_.get(); }
  ServerProcess* operator->() const { return server_.get(); }

 private:
  std::unique_ptr<ServerProcess> server_;
};

// A client deadline `timeout` from now.
void SetTimeout(grpc::ClientContext* context, absl::Duration timeout);

}  // namespace rbplan::testing

#endif  // RBPLAN_TESTS_SUPPORT_SERVER_PROCESS_H_
