#ifndef RBPLAN_SIM_SIM_RUNNER_H_
#define RBPLAN_SIM_SIM_RUNNER_H_

// Runs rbplan-sim's episodes over several sessions at once: `concurrency`
// threads, each playing one episode at a time against its own session, and
// hands the finished episodes on in episode order, so that the output (text
// and CSV) is the same whatever the concurrency.

#include <cstdio>
#include <functional>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "sim/remote_episode.h"
#include "sim/sim_records.h"

namespace rbplan::sim {

// Called once per episode, in episode order, one call at a time.
using EpisodeCallback = std::function<absl::Status(const EpisodeRecord&)>;

struct SimRunResult {
  // In episode order, without their step logs (those went to the callback).
  std::vector<EpisodeRecord> episodes;
  double wall_seconds = 0.0;
};

// Runs driver.options().episodes episodes with driver.options().concurrency
// threads. The first error (an episode's or the callback's) stops the
// threads from starting more episodes and is returned once the running ones
// have ended. `progress`, when not null, gets a line at most once a second
// from the second second on, so short runs stay quiet.
absl::StatusOr<SimRunResult> RunEpisodes(const RemoteEpisodeDriver& driver,
                                         const EpisodeCallback& on_episode, std::FILE* progress);

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_RUNNER_H_
