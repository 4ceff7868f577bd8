#include "client/load/load_driver.h"

#include <grpcpp/create_channel.h>
#include <grpcpp/security/credentials.h>
#include <grpcpp/support/channel_arguments.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <limits>
#include <memory>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/load/proc_status.h"
#include "client/load/session_workload.h"
#include "wire/config_conversion.h"
#include "world/world.h"

namespace rbplan::load {
namespace {

constexpr int64_t kUnset = std::numeric_limits<int64_t>::min();
// An open-loop call that starts this much after its scheduled time counts as
// a late start (every thread was busy).
constexpr int64_t kLateStartNanos = 1'000'000;

// What one load thread owns. Only its thread touches it while the threads
// run; the driver reads it after joining them.
struct ThreadState {
  std::vector<std::unique_ptr<SessionWorkload>> sessions;
  size_t next_session = 0;
  CallRecorder measured;
  CallRecorder warmup;  // discarded
  CallRecorder setup;
  int64_t warmup_calls = 0;
  int64_t late_starts = 0;
};

// Shared by the run threads.
struct RunControl {
  int64_t origin = 0;     // monotonic ns at the start of the run phase
  int64_t hard_stop = 0;  // monotonic ns: --max-time
  std::atomic<int64_t> next_ticket{0};
  std::atomic<int64_t> measured_claimed{0};
  // Start of the measured window; set once by the first measured call when
  // the warmup is a call count.
  std::atomic<int64_t> measure_start{kUnset};
  std::atomic<bool> stop{false};
  std::atomic<bool> truncated{false};
};

template <typename Fn>
void OnThreads(int count, Fn fn) {
  std::vector<std::thread> threads;
  threads.reserve(static_cast<size_t>(count));
  for (int i = 0; i < count; ++i) threads.emplace_back(fn, i);
  for (std::thread& thread : threads) thread.join();
}

// One channel per connection. gRPC shares subchannels (TCP connections)
// between channels with equal arguments, so each gets a distinct argument and
// a local subchannel pool: --connections=N really is N connections.
absl::StatusOr<std::vector<std::unique_ptr<client::PlanningClient>>> Connect(
    const LoadOptions& options) {
  std::vector<std::unique_ptr<client::PlanningClient>> clients;
  for (int i = 0; i < options.connections; ++i) {
    client::ClientOptions client_options;
    client_options.target = options.server;
    client_options.bearer_token = options.bearer_token;
    if (absl::Status valid = client_options.Validate(); !valid.ok()) return valid;
    // The library's arguments (keepalive, receive limit, reconnect back-off)
    // and the two that keep the connections apart.
    grpc::ChannelArguments arguments = client::ClientChannelArguments(client_options);
    arguments.SetInt(GRPC_ARG_USE_LOCAL_SUBCHANNEL_POOL, 1);
    arguments.SetInt("rbplan.load.connection", i);
    std::shared_ptr<grpc::Channel> channel =
        grpc::CreateCustomChannel(options.server,
                                  options.credentials ? options.credentials
                                                      : grpc::InsecureChannelCredentials(),
                                  arguments);
    if (channel == nullptr) {
      return absl::InvalidArgumentError(absl::StrCat("cannot build a channel to ", options.server));
    }
    auto planning = std::make_unique<client::PlanningClient>(std::move(channel), client_options);
    if (absl::Status ready = planning->WaitForReady(options.connect_timeout); !ready.ok()) {
      return ready;
    }
    clients.push_back(std::move(planning));
  }
  return clients;
}

void SleepUntilNanos(int64_t nanos) {
  std::this_thread::sleep_until(
      std::chrono::steady_clock::time_point(std::chrono::nanoseconds(nanos)));
}

bool IsWarmup(const LoadOptions& options, const RunControl& control, int64_t ticket,
              int64_t start) {
  if (options.warmup.calls > 0) return ticket < options.warmup.calls;
  if (options.warmup.duration > absl::ZeroDuration()) {
    return start < control.origin + absl::ToInt64Nanoseconds(options.warmup.duration);
  }
  return false;
}

// Start of the measured window, as seen by a measured call starting at `start`.
int64_t MeasureStart(const LoadOptions& options, RunControl& control, int64_t start) {
  if (options.warmup.calls == 0) {
    return control.origin + absl::ToInt64Nanoseconds(options.warmup.duration);
  }
  int64_t expected = kUnset;
  control.measure_start.compare_exchange_strong(expected, start);
  return control.measure_start.load();
}

// Claims a measured call; false when the run's bound is reached.
bool ClaimMeasured(const LoadOptions& options, RunControl& control, int64_t start) {
  if (options.calls) return control.measured_claimed.fetch_add(1) < *options.calls;
  return start <
         MeasureStart(options, control, start) + absl::ToInt64Nanoseconds(*options.duration);
}

void RunThread(const LoadOptions& options, RunControl& control, ThreadState& state) {
  const bool open_loop = options.rate > 0.0;
  const double interval = open_loop ? 1e9 / options.rate : 0.0;
  while (!control.stop.load(std::memory_order_relaxed)) {
    if (MonotonicNanos() >= control.hard_stop) {
      control.truncated = true;
      control.stop = true;
      break;
    }
    const int64_t ticket = control.next_ticket.fetch_add(1);
    SessionWorkload& session = *state.sessions[state.next_session++ % state.sessions.size()];
    // Untimed, and before the scheduled start so that it delays nothing.
    const absl::Status prepared = session.Prepare(&state.setup);
    int64_t start = 0;
    if (open_loop) {
      start = control.origin + static_cast<int64_t>(static_cast<double>(ticket) * interval);
      if (start >= control.hard_stop) {
        control.truncated = true;
        control.stop = true;
        break;
      }
      SleepUntilNanos(start);
    } else {
      start = MonotonicNanos();
    }
    const bool warm = IsWarmup(options, control, ticket, start);
    if (!warm && !ClaimMeasured(options, control, start)) {
      control.stop = true;
      break;
    }
    CallRecorder& recorder = warm ? state.warmup : state.measured;
    const int64_t actual_start = MonotonicNanos();
    const absl::Status status = prepared.ok() ? session.Call(&recorder) : prepared;
    const int64_t end = MonotonicNanos();
    // Open loop: from the scheduled start, so that a call delayed because
    // every thread was busy counts its waiting (no coordinated omission).
    recorder.Record(kCallOp, status, end - start);
    if (warm) {
      ++state.warmup_calls;
      continue;
    }
    recorder.NoteSpan(start, end);
    if (open_loop && actual_start - start > kLateStartNanos) ++state.late_starts;
  }
}

// Creates thread `t`'s sessions: indices t, t + C, t + 2C, ...
void SetupThread(const LoadOptions& options, const WorkloadContext& context, int thread,
                 int64_t hard_stop, std::atomic<bool>& abort, ThreadState& state,
                 std::mutex& error_mutex, absl::Status& error) {
  for (int index = thread; index < options.effective_sessions(); index += options.concurrency) {
    if (abort.load()) return;
    absl::Status failed;
    if (MonotonicNanos() >= hard_stop) {
      failed = absl::DeadlineExceededError("--max-time ran out while creating the sessions");
    } else {
      absl::StatusOr<std::unique_ptr<SessionWorkload>> session =
          SessionWorkload::Create(context, index, &state.setup);
      if (session.ok()) {
        state.sessions.push_back(*std::move(session));
        continue;
      }
      failed = session.status();
    }
    abort = true;
    std::lock_guard<std::mutex> lock(error_mutex);
    if (error.ok()) {
      error = absl::Status(failed.code(),
                           absl::StrCat("creating session ", index, ": ", failed.message()));
    }
    return;
  }
}

void ReadRss(const LoadOptions& options, std::optional<int64_t>& into, std::string& error) {
  if (options.server_pid <= 0) return;
  absl::StatusOr<int64_t> kib = ReadVmRssKib(options.server_pid);
  if (kib.ok()) {
    into = *kib;
  } else if (error.empty()) {
    error = std::string(kib.status().message());
  }
}

}  // namespace

absl::Duration LoadResult::total_time() const {
  if (!measured.has_span()) return absl::ZeroDuration();
  return absl::Nanoseconds(measured.last_end_nanos() - measured.first_start_nanos());
}

absl::StatusOr<LoadResult> RunLoad(const LoadOptions& options) {
  if (absl::Status valid = options.Validate(); !valid.ok()) return valid;
  const int64_t began = MonotonicNanos();
  const int64_t hard_stop = began + absl::ToInt64Nanoseconds(options.max_time);
  absl::StatusOr<std::vector<std::unique_ptr<client::PlanningClient>>> clients = Connect(options);
  if (!clients.ok()) return clients.status();

  LoadResult result;
  result.options = options;
  absl::StatusOr<rbplan::v1::SessionConfig> config = options.CreateConfig();
  if (!config.ok()) return config.status();
  if (options.mode != LoadMode::kPlan) {
    // The worlds of step and run modes come from the config's scenario: one
    // that cannot be read, or of a model without a world, fails here, before
    // a session is made, rather than as every call of the run.
    absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
        server::ScenarioFromProto(*config, &options.models->codecs());
    if (!scenario.ok()) return scenario.status();
    absl::StatusOr<std::unique_ptr<sim::TrueWorld>> world =
        options.models->worlds().Create(**scenario, options.world_seed);
    if (!world.ok()) return world.status();
  }

  const int threads = options.concurrency;
  std::vector<WorkloadContext> contexts(static_cast<size_t>(threads));
  for (int t = 0; t < threads; ++t) {
    WorkloadContext& context = contexts[static_cast<size_t>(t)];
    context.client = (*clients)[static_cast<size_t>(t % options.connections)].get();
    context.options = &result.options;
    context.config = *config;
    context.total_sessions = options.effective_sessions();
    context.run_deadline = absl::Now() + options.max_time;
  }
  std::vector<ThreadState> states(static_cast<size_t>(threads));

  ReadRss(options, result.rss_before_kib, result.rss_error);
  std::atomic<bool> abort{false};
  std::mutex error_mutex;
  absl::Status setup_error;
  OnThreads(threads, [&](int t) {
    SetupThread(options, contexts[static_cast<size_t>(t)], t, hard_stop, abort,
                states[static_cast<size_t>(t)], error_mutex, setup_error);
  });
  result.setup_time = absl::Nanoseconds(MonotonicNanos() - began);
  ReadRss(options, result.rss_after_setup_kib, result.rss_error);

  if (setup_error.ok()) {
    RunControl control;
    control.origin = MonotonicNanos();
    control.hard_stop = hard_stop;
    OnThreads(threads, [&](int t) { RunThread(options, control, states[static_cast<size_t>(t)]); });
    result.truncated = control.truncated.load();
    ReadRss(options, result.rss_after_run_kib, result.rss_error);
  }

  // Deleting runs even past --max-time (each call has its own deadline):
  // sessions left behind would hold server memory until their idle TTL.
  const int64_t teardown_began = MonotonicNanos();
  OnThreads(threads, [&](int t) {
    ThreadState& state = states[static_cast<size_t>(t)];
    for (auto& session : state.sessions) session->Close(&state.setup).IgnoreError();
  });
  result.teardown_time = absl::Nanoseconds(MonotonicNanos() - teardown_began);

  for (ThreadState& state : states) {
    result.measured.Merge(state.measured);
    result.setup.Merge(state.setup);
    result.warmup_calls += state.warmup_calls;
    result.late_starts += state.late_starts;
    for (const auto& session : state.sessions) {
      result.episodes_restarted += session->episodes_restarted();
    }
  }
  if (!setup_error.ok()) return setup_error;
  return result;
}

}  // namespace rbplan::load
