#include "tests/clients/server_process.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <iostream>

#include "absl/status/status.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"

namespace rbplan::client_tests {

absl::StatusOr<std::unique_ptr<ServerProcess>> ServerProcess::Start(
    const std::string& binary, const std::vector<std::string>& extra_args,
    absl::Duration startup_timeout) {
  if (access(binary.c_str(), X_OK) != 0) {
    return absl::NotFoundError(absl::StrCat("server binary ", binary, " is not executable"));
  }
  std::vector<std::string> args = {binary, "--host", "127.0.0.1", "--port", "0"};
  args.insert(args.end(), extra_args.begin(), extra_args.end());
  // argv is built before fork: the child may only call async-signal-safe
  // functions, so it must not allocate.
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);

  int pipe_fds[2];
  if (pipe2(pipe_fds, O_CLOEXEC) != 0) {
    return absl::InternalError(absl::StrCat("pipe: ", std::strerror(errno)));
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) {
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    return absl::InternalError(absl::StrCat("fork: ", std::strerror(errno)));
  }
  if (pid == 0) {
    // The server must not outlive a test killed on a timeout.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);
    dup2(pipe_fds[1], STDOUT_FILENO);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  std::unique_ptr<ServerProcess> server(new ServerProcess(pid, pipe_fds[0]));
  if (absl::Status read = server->ReadAddress(startup_timeout); !read.ok()) return read;
  server->drain_ = std::thread([fd = server->stdout_fd_] {
    char buffer[4096];
    // Ends at EOF, when the server exits.
    while (read(fd, buffer, sizeof buffer) > 0) {
    }
  });
  return server;
}

absl::Status ServerProcess::ReadAddress(absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  std::string line;
  while (!absl::EndsWith(line, "\n")) {
    const absl::Duration left = deadline - absl::Now();
    if (left <= absl::ZeroDuration()) {
      return absl::DeadlineExceededError(
          absl::StrCat("no 'listening on' line within ", absl::FormatDuration(timeout)));
    }
    pollfd poll_fd = {stdout_fd_, POLLIN, 0};
    const int ready = poll(&poll_fd, 1, static_cast<int>(absl::ToInt64Milliseconds(left)) + 1);
    if (ready < 0 && errno == EINTR) continue;
    if (ready <= 0) continue;
    char c = 0;
    const ssize_t got = read(stdout_fd_, &c, 1);
    if (got <= 0) return absl::UnavailableError("the server exited before listening");
    line.push_back(c);
  }
  absl::string_view text = absl::StripAsciiWhitespace(line);
  if (!absl::ConsumePrefix(&text, "listening on ")) {
    return absl::InternalError(absl::StrCat("unexpected first server line: ", line));
  }
  address_ = std::string(text);
  std::cerr << "server_process: rbplan-server listening on " << address_ << "\n";
  return absl::OkStatus();
}

int ServerProcess::Stop(absl::Duration grace) {
  if (stopped_) return wait_status_;
  stopped_ = true;
  kill(pid_, SIGTERM);
  const absl::Time deadline = absl::Now() + grace;
  bool exited = false;
  while (absl::Now() < deadline) {
    const pid_t done = waitpid(pid_, &wait_status_, WNOHANG);
    if (done == pid_ || (done < 0 && errno != EINTR)) {
      exited = true;
      break;
    }
    absl::SleepFor(absl::Milliseconds(20));
  }
  if (!exited) {
    kill(pid_, SIGKILL);
    waitpid(pid_, &wait_status_, 0);
  }
  if (drain_.joinable()) drain_.join();
  close(stdout_fd_);
  return wait_status_;
}

ServerProcess::~ServerProcess() { Stop(); }

}  // namespace rbplan::client_tests
