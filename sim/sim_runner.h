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
  // In episode order, failed ones included, without their step logs (those
  // went to the callback).
  std::vector<EpisodeRecord> episodes;
  double wall_seconds = 0.0;
  // Episodes that failed (their records are in `episodes`, status set).
  int failed = 0;
  // Not OK when the run stopped before its last episode: an episode failed
  // for another reason than a lost session, or the callback failed.
  absl::Status error;
};

// Runs driver.options().episodes episodes with driver.options().concurrency
// threads. Every episode played is handed to the callback, a failed one too
// (with the steps it played). An episode whose session the server lost is
// failed and the run goes on; any other failure, or the callback's, stops the
// threads from starting more episodes and becomes the result's error once
// the running ones have ended (and been handed on). `progress`, when not
// null, gets a line at most once a second from the second second on, so
// short runs stay quiet. Fails only for invalid options.
absl::StatusOr<SimRunResult> RunEpisodes(const RemoteEpisodeDriver& driver,
                                         const EpisodeCallback& on_episode, std::FILE* progress);

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_RUNNER_H_
