#include "sim/sim_runner.h"

#include <algorithm>
#include <map>
#include <string>
#include <thread>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/synchronization/mutex.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"

namespace rbplan::sim {
namespace {

// Shared by the episode threads; every field under `mu`.
struct RunState {
  absl::Mutex mu;
  int next_to_start = 0;
  int next_to_emit = 0;
  int running_threads = 0;
  // Finished episodes waiting for an earlier one before they can be emitted.
  std::map<int, EpisodeRecord> pending;
  // The first failure that stops new episodes (an episode's or the callback's).
  absl::Status error;
  // The callback's failure also stops the emitting.
  bool emit_failed = false;
  SimRunResult result;
  int goal = 0;
  int obstacle = 0;
  int step_limit = 0;
  int terminal = 0;  // a model's own terminal events (a plug-in's)
};

void EmitReady(RunState& state, const EpisodeCallback& on_episode)
    ABSL_EXCLUSIVE_LOCKS_REQUIRED(state.mu) {
  while (!state.emit_failed) {
    auto it = state.pending.find(state.next_to_emit);
    if (it == state.pending.end()) return;
    EpisodeRecord record = std::move(it->second);
    state.pending.erase(it);
    ++state.next_to_emit;
    if (absl::Status s = on_episode(record); !s.ok()) {
      if (state.error.ok()) state.error = s;
      state.emit_failed = true;
      return;
    }
    if (record.failed()) {
      ++state.result.failed;
    } else {
      switch (record.outcome) {
        case EpisodeOutcome::kGoal:
          ++state.goal;
          break;
        case EpisodeOutcome::kObstacle:
          ++state.obstacle;
          break;
        case EpisodeOutcome::kTerminal:
          ++state.terminal;
          break;
        default:
          ++state.step_limit;
          break;
      }
    }
    record.steps_log.clear();
    record.steps_log.shrink_to_fit();
    state.result.episodes.push_back(std::move(record));
  }
}

void EpisodeThread(const RemoteEpisodeDriver& driver, const EpisodeCallback& on_episode,
                   RunState& state) {
  const int episodes = driver.options().episodes;
  while (true) {
    int episode = 0;
    {
      absl::MutexLock lock(&state.mu);
      if (!state.error.ok() || state.next_to_start >= episodes) break;
      episode = state.next_to_start++;
    }
    EpisodeRecord record = driver.RunEpisode(episode);
    absl::MutexLock lock(&state.mu);
    // A lost session ends its episode only; anything else would end the
    // next ones the same way.
    if (record.failed() && !record.session_lost && state.error.ok()) state.error = record.status;
    state.pending.emplace(episode, std::move(record));
    EmitReady(state, on_episode);
  }
  absl::MutexLock lock(&state.mu);
  --state.running_threads;
}

}  // namespace

absl::StatusOr<SimRunResult> RunEpisodes(const RemoteEpisodeDriver& driver,
                                         const EpisodeCallback& on_episode, std::FILE* progress) {
  const SimOptions& options = driver.options();
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  const absl::Time start = absl::Now();
  RunState state;
  const int threads = std::min(options.concurrency, options.episodes);
  state.running_threads = threads;
  std::vector<std::thread> workers;
  workers.reserve(static_cast<size_t>(threads));
  for (int i = 0; i < threads; ++i) {
    workers.emplace_back(
        [&driver, &on_episode, &state] { EpisodeThread(driver, on_episode, state); });
  }
  {
    // Each wait ends when every thread is done or after a second; the
    // threads end because every episode is bounded by the scenario's step
    // limit and every call by its deadline.
    absl::MutexLock lock(&state.mu);
    auto all_done = [&state]() ABSL_EXCLUSIVE_LOCKS_REQUIRED(state.mu) {
      return state.running_threads == 0;
    };
    while (!state.mu.AwaitWithTimeout(absl::Condition(&all_done), absl::Seconds(1))) {
      if (progress == nullptr) continue;
      absl::FPrintF(
          progress, "rbplan-sim: %d/%d episodes (goal %d, obstacle %d, step limit %d%s%s), %.0f s\n",
          state.next_to_emit, options.episodes, state.goal, state.obstacle, state.step_limit,
          state.terminal > 0 ? absl::StrCat(", terminal events ", state.terminal) : "",
          state.result.failed > 0 ? absl::StrCat(", failed ", state.result.failed) : "",
          absl::ToDoubleSeconds(absl::Now() - start));
      std::fflush(progress);
    }
  }
  for (std::thread& worker : workers) worker.join();
  state.result.error = state.error;
  state.result.wall_seconds = absl::ToDoubleSeconds(absl::Now() - start);
  return std::move(state.result);
}

}  // namespace rbplan::sim
