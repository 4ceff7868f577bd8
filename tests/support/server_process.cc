#include "tests/support/server_process.h"

#include <gtest/gtest.h>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"

namespace rbplan::testing {
namespace {

std::string ServerBinary() {
  const char* from_env = std::getenv("RBPLAN_SERVER_BINARY");
  return from_env != nullptr && *from_env != '\0' ? from_env : RBPLAN_SERVER_BINARY;
}

// Whether the server prints a "metrics on" line: the last --metrics-port
// (either spelling, "=V" or a separate value) wins, and -1 turns metrics off.
bool MetricsOn(const std::vector<std::string>& args) {
  bool on = true;
  for (size_t i = 0; i < args.size(); ++i) {
    absl::string_view arg = args[i];
    if (!absl::ConsumePrefix(&arg, "--metrics-port") &&
        !absl::ConsumePrefix(&arg, "--metrics_port")) {
      continue;
    }
    absl::string_view value;
    if (absl::ConsumePrefix(&arg, "=")) {
      value = arg;
    } else if (arg.empty() && i + 1 < args.size()) {
      value = args[++i];
    } else {
      continue;
    }
    on = value != "-1";
  }
  return on;
}

// Reads one '\n'-terminated line from `fd` (without the '\n'), waiting at
// most until `deadline`.
absl::StatusOr<std::string> ReadLine(int fd, absl::Time deadline) {
  std::string line;
  while (true) {
    const int64_t left_ms = absl::ToInt64Milliseconds(deadline - absl::Now());
    if (left_ms <= 0) {
      return absl::DeadlineExceededError(
          absl::StrCat("the server printed no full line in time; got \"", line, "\""));
    }
    pollfd ready{fd, POLLIN, 0};
    const int polled = poll(&ready, 1, static_cast<int>(left_ms));
    if (polled < 0 && errno == EINTR) continue;
    if (polled <= 0) continue;
    char c;
    const ssize_t got = read(fd, &c, 1);
    if (got == 0) return absl::UnavailableError(absl::StrCat("server exited; got \"", line, "\""));
    if (got < 0) {
      if (errno == EINTR) continue;
      return absl::UnavailableError("cannot read the server's stdout");
    }
    if (c == '\n') return line;
    line.push_back(c);
  }
}

}  // namespace

absl::StatusOr<std::unique_ptr<ServerProcess>> ServerProcess::Start(
    const std::vector<std::string>& flags, absl::Duration startup_timeout) {
  Options options;
  options.flags = flags;
  options.startup_timeout = startup_timeout;
  return Start(options);
}

absl::StatusOr<std::unique_ptr<ServerProcess>> ServerProcess::Start(const Options& options) {
  const std::vector<std::string>& flags = options.flags;
  const absl::Duration startup_timeout = options.startup_timeout;
  // An idle client channel is polled only by gRPC's backup poller (every 5 s
  // by default), and a stopping server waits for its clients to acknowledge
  // the GOAWAY ping: poll often so that each test's shutdown is quick. Read
  // when gRPC initializes, i.e. before the tests' first channel.
  setenv("GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS", "50", /*overwrite=*/0);
  const std::string binary = ServerBinary();
  if (access(binary.c_str(), X_OK) != 0) {
    return absl::NotFoundError(absl::StrCat("server binary ", binary, " is not executable"));
  }
  std::vector<std::string> args = {binary, "--host=127.0.0.1", "--port=0", "--metrics-port=0",
                                   "--workers=2"};
  if (!options.server_default_drain) args.push_back("--drain-delay=0");
  args.insert(args.end(), flags.begin(), flags.end());
  const bool metrics_on = MetricsOn(args);
  // argv is built before fork: the child may only call async-signal-safe
  // functions, so it must not allocate.
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);

  // O_CLOEXEC: servers started later must not hold this one's pipes open.
  int pipe_fds[2];
  int stderr_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
    return absl::InternalError(absl::StrCat("pipe: ", std::strerror(errno)));
  }
  if (pipe2(stderr_fds, O_CLOEXEC) != 0) {
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    return absl::InternalError(absl::StrCat("pipe: ", std::strerror(errno)));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    for (const int fd : {pipe_fds[0], pipe_fds[1], stderr_fds[0], stderr_fds[1]}) close(fd);
    return absl::InternalError(absl::StrCat("fork: ", std::strerror(errno)));
  }
  if (pid == 0) {
    // The server must not outlive a test killed on a timeout.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    if (options.open_files_limit.has_value()) {
      const rlimit limit{*options.open_files_limit, *options.open_files_limit};
      if (setrlimit(RLIMIT_NOFILE, &limit) != 0) _exit(126);
    }
    // The copies do not inherit O_CLOEXEC.
    dup2(pipe_fds[1], STDOUT_FILENO);
    dup2(stderr_fds[1], STDERR_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  close(stderr_fds[1]);
  std::unique_ptr<ServerProcess> process(new ServerProcess(pid, pipe_fds[0], stderr_fds[0]));
  if (absl::Status read = process->ReadStartupLines(metrics_on, startup_timeout); !read.ok()) {
    // A server that stopped at start said why on stderr: put it in the
    // status, so that a test can check the reason and a failure shows it.
    if (process->WaitForExit(absl::Seconds(5)).has_value()) {
      if (process->stderr_reader_.joinable()) process->stderr_reader_.join();
      return absl::Status(read.code(),
                          absl::StrCat(read.message(), "; its stderr: ", process->stderr_text()));
    }
    return read;
  }
  std::cerr << "server_process: rbplan-server " << process->first_line_ << "\n";
  return process;
}

ServerProcess::ServerProcess(pid_t pid, int stdout_fd, int stderr_fd)
    : pid_(pid), stdout_fd_(stdout_fd), stderr_fd_(stderr_fd) {
  // From the start, so that the server never blocks on a full stderr pipe.
  stderr_reader_ = std::thread([this] {
    constexpr size_t kKept = 1 << 20;
    char buffer[4096];
    while (true) {
      const ssize_t got = read(stderr_fd_, buffer, sizeof buffer);
      if (got < 0 && errno == EINTR) continue;
      if (got <= 0) break;
      // Passed on whole, as when the server wrote to the test's stderr
      // itself: its logs and sanitizer reports belong in the test's log.
      for (ssize_t written = 0; written < got;) {
        const ssize_t put = write(STDERR_FILENO, buffer + written, got - written);
        if (put < 0 && errno == EINTR) continue;
        if (put <= 0) break;
        written += put;
      }
      std::lock_guard lock(stderr_mutex_);
      const size_t room = kKept - std::min(kKept, stderr_text_.size());
      stderr_text_.append(buffer, std::min(room, static_cast<size_t>(got)));
    }
  });
}

std::string ServerProcess::stderr_text() const {
  std::lock_guard lock(stderr_mutex_);
  return stderr_text_;
}

absl::Status ServerProcess::ReadStartupLines(bool metrics_on, absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  absl::StatusOr<std::string> line = ReadLine(stdout_fd_, deadline);
  if (!line.ok()) return line.status();
  first_line_ = *line;
  absl::string_view text = *line;
  if (!absl::ConsumePrefix(&text, "listening on ")) {
    return absl::InternalError(absl::StrCat("unexpected first line \"", *line, "\""));
  }
  address_ = std::string(text);
  if (metrics_on) {
    line = ReadLine(stdout_fd_, deadline);
    if (!line.ok()) return line.status();
    text = *line;
    if (!absl::ConsumePrefix(&text, "metrics on ")) {
      return absl::InternalError(absl::StrCat("unexpected second line \"", *line, "\""));
    }
    metrics_address_ = std::string(text);
  }
  drain_ = std::thread([fd = stdout_fd_] {
    char buffer[4096];
    while (true) {
      const ssize_t got = read(fd, buffer, sizeof buffer);
      if (got == 0 || (got < 0 && errno != EINTR)) break;
    }
  });
  return absl::OkStatus();
}

ServerProcess::~ServerProcess() {
  if (!Stop().has_value()) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  // EOF once the server has exited.
  if (drain_.joinable()) drain_.join();
  if (stderr_reader_.joinable()) stderr_reader_.join();
  close(stdout_fd_);
  close(stderr_fd_);
}

int ServerProcess::metrics_port() const {
  int port = -1;
  const size_t colon = metrics_address_.rfind(':');
  if (colon == std::string::npos || !absl::SimpleAtoi(metrics_address_.substr(colon + 1), &port)) {
    return -1;
  }
  return port;
}

std::shared_ptr<grpc::Channel> ServerProcess::Channel() const {
  grpc::ChannelArguments arguments;
  arguments.SetMaxReceiveMessageSize(64 * 1024 * 1024);
  return grpc::CreateCustomChannel(address_, grpc::InsecureChannelCredentials(), arguments);
}

void ServerProcess::Signal(int signal_number) const {
  // After waitpid the pid may belong to another process.
  if (!exit_code_.has_value()) kill(pid_, signal_number);
}

std::optional<int> ServerProcess::Stop(absl::Duration timeout) {
  if (exit_code_.has_value()) return exit_code_;
  Signal(SIGTERM);
  return WaitForExit(timeout);
}

std::optional<int> ServerProcess::WaitForExit(absl::Duration timeout) {
  if (exit_code_.has_value()) return exit_code_;
  const absl::Time deadline = absl::Now() + timeout;
  while (true) {
    int status = 0;
    const pid_t done = waitpid(pid_, &status, WNOHANG);
    if (done == pid_) {
      exit_code_ = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      return exit_code_;
    }
    if (done < 0 && errno != EINTR) {
      // Not our child any more (reaped elsewhere): nothing left to wait for.
      exit_code_ = -1;
      return exit_code_;
    }
    if (absl::Now() >= deadline) return std::nullopt;
    absl::SleepFor(absl::Milliseconds(20));
  }
}

void SetTimeout(grpc::ClientContext* context, absl::Duration timeout) {
  context->set_deadline(absl::ToChronoTime(absl::Now() + timeout));
}

void SuiteServer::Start(const std::vector<std::string>& flags) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> started = ServerProcess::Start(flags);
  ASSERT_TRUE(started.ok()) << started.status();
  server_ = *std::move(started);
}

void SuiteServer::Stop() {
  if (server_ != nullptr) {
    EXPECT_EQ(server_->Stop(), 0);
  }
  server_.reset();
}

}  // namespace rbplan::testing
