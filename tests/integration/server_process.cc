#include "tests/integration/server_process.h"

#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>

#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/time/clock.h"

namespace rbplan::testing {
namespace {

constexpr absl::Duration kStartTimeout = absl::Seconds(30);

// Reads one '\n'-terminated line from `fd`, waiting at most until `deadline`.
absl::StatusOr<std::string> ReadLine(int fd, absl::Time deadline) {
  std::string line;
  while (true) {
    const int64_t left_ms = absl::ToInt64Milliseconds(deadline - absl::Now());
    if (left_ms <= 0) return absl::DeadlineExceededError("server printed no line in time");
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
    const std::vector<std::string>& flags) {
  // An idle client channel is polled only by gRPC's backup poller (every 5 s
  // by default), and a stopping server waits for its clients to acknowledge
  // the GOAWAY ping: poll often so that each test's shutdown is quick. Read
  // when gRPC initializes, i.e. before the tests' first channel.
  setenv("GRPC_CLIENT_CHANNEL_BACKUP_POLL_INTERVAL_MS", "50", /*overwrite=*/0);
  std::vector<std::string> args = {RBPLAN_SERVER_PATH, "--host=127.0.0.1", "--port=0",
                                   "--metrics-port=0", "--workers=2"};
  args.insert(args.end(), flags.begin(), flags.end());
  bool metrics_on = true;
  for (const std::string& arg : args) {
    if (arg == "--metrics-port=-1" || arg == "--metrics_port=-1") metrics_on = false;
  }

  int pipe_fds[2];
  if (pipe(pipe_fds) != 0) return absl::InternalError("pipe failed");
  const pid_t pid = fork();
  if (pid < 0) return absl::InternalError("fork failed");
  if (pid == 0) {
    dup2(pipe_fds[1], STDOUT_FILENO);
    close(pipe_fds[0]);
    close(pipe_fds[1]);
    std::vector<char*> argv;
    for (std::string& arg : args) argv.push_back(arg.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  close(pipe_fds[1]);
  std::unique_ptr<ServerProcess> process(new ServerProcess());
  process->pid_ = pid;
  process->stdout_fd_ = pipe_fds[0];

  const absl::Time deadline = absl::Now() + kStartTimeout;
  absl::StatusOr<std::string> line = ReadLine(process->stdout_fd_, deadline);
  if (!line.ok()) return line.status();
  process->first_line_ = *line;
  constexpr absl::string_view kListening = "listening on ";
  if (!absl::StartsWith(*line, kListening)) {
    return absl::InternalError(absl::StrCat("unexpected first line \"", *line, "\""));
  }
  process->address_ = line->substr(kListening.size());
  if (metrics_on) {
    line = ReadLine(process->stdout_fd_, deadline);
    if (!line.ok()) return line.status();
    constexpr absl::string_view kMetrics = "metrics on ";
    if (!absl::StartsWith(*line, kMetrics)) {
      return absl::InternalError(absl::StrCat("unexpected second line \"", *line, "\""));
    }
    process->metrics_address_ = line->substr(kMetrics.size());
  }
  return process;
}

ServerProcess::~ServerProcess() {
  if (pid_ > 0 && !exited_ && !Stop().has_value()) {
    kill(pid_, SIGKILL);
    int status = 0;
    waitpid(pid_, &status, 0);
  }
  if (stdout_fd_ >= 0) close(stdout_fd_);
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

void ServerProcess::Signal(int signal_number) const { kill(pid_, signal_number); }

std::optional<int> ServerProcess::Stop(absl::Duration timeout) {
  if (exited_) return std::nullopt;
  Signal(SIGTERM);
  return WaitForExit(timeout);
}

std::optional<int> ServerProcess::WaitForExit(absl::Duration timeout) {
  const absl::Time deadline = absl::Now() + timeout;
  while (absl::Now() < deadline) {
    int status = 0;
    const pid_t done = waitpid(pid_, &status, WNOHANG);
    if (done == pid_) {
      exited_ = true;
      return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    }
    absl::SleepFor(absl::Milliseconds(20));
  }
  return std::nullopt;
}

void SetTimeout(grpc::ClientContext* context, absl::Duration timeout) {
  context->set_deadline(absl::ToChronoTime(absl::Now() + timeout));
}

}  // namespace rbplan::testing
