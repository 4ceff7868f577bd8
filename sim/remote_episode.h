#ifndef RBPLAN_SIM_REMOTE_EPISODE_H_
#define RBPLAN_SIM_REMOTE_EPISODE_H_

// The remote agent driver: one episode of the true world (world/world.h)
// against a session on rbplan-server. The world lives here, the belief and
// the planner on the server; only actions and observations cross the wire
// (docs/ARCHITECTURE.md, Layers).
//
//   Run mode:   RunStart(create) → first plan; per step: world.Step(action)
//               → RunStep(action, observation, expected_step) → update and
//               the next plan; DeleteSession at the end.
//   Unary mode: CreateSession; per step: Plan → world.Step(action) →
//               UpdateBelief(action, observation, expected_step);
//               DeleteSession at the end.
//
// Failures that may pass (UNAVAILABLE, DEADLINE_EXCEEDED — the Run stream's
// per-step watchdog included —, RESOURCE_EXHAUSTED, ABORTED) are retried with capped
// exponential back-off and full jitter, and the episode resumes on the same
// session: the world is here, so the step the server did not confirm is sent
// again unchanged with the same expected_step (on a new stream attached with
// RunStart.name in Run mode); the server applies it, or replays its stored
// answer if the lost attempt had been applied. A world step is never played
// twice. The session's id is chosen here (128 random bits, as the server's),
// so that a create whose answer was lost is found again.

#include <functional>
#include <string>

#include "client/planning_client.h"
#include "sim/sim_options.h"
#include "sim/sim_records.h"

namespace rbplan::sim {

// Gets a line for each retry and each recovery ("episode 2: retry 1 of 5 in
// 132ms after DEADLINE_EXCEEDED: run step 7: ..."), from the episode threads,
// possibly at the same time.
using EpisodeEventLog = std::function<void(const std::string& line)>;

class RemoteEpisodeDriver {
 public:
  // `client` is shared by every thread (PlanningClient is thread-safe) and
  // must outlive the driver; the driver itself is stateless, so one driver
  // may run several episodes at once. `log` may be null.
  RemoteEpisodeDriver(client::PlanningClient* client, SimOptions options,
                      EpisodeEventLog log = nullptr);

  // Episode `episode` (0-based): world seed WorldSeedForEpisode(options.seed,
  // episode), session config EpisodeSessionConfig(options, episode). The
  // session is deleted when this returns (best effort after a failure; the
  // server's idle TTL reclaims what a dead server could not delete). A failed
  // episode comes back with its status set ("episode 3: run step 7: ...")
  // and every step played until then in steps_log.
  EpisodeRecord RunEpisode(int episode) const;

  const SimOptions& options() const { return options_; }

 private:
  client::PlanningClient* client_;
  SimOptions options_;
  EpisodeEventLog log_;
};

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_REMOTE_EPISODE_H_
