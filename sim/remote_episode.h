#ifndef RBPLAN_SIM_REMOTE_EPISODE_H_
#define RBPLAN_SIM_REMOTE_EPISODE_H_

// The remote agent driver: one episode of the true world (sim/world.h)
// against a session on rbplan-server. The world lives here, the belief and
// the planner on the server; only actions and observations cross the wire
// (DESIGN §2, §4.3).
//
//   Run mode:   RunStart(create, delete_on_close) → first plan; per step:
//               world.Step(action) → RunStep(action, observation) → update
//               and the next plan.
//   Unary mode: CreateSession; per step: Plan → world.Step(action) →
//               UpdateBelief(action, observation, expected_step);
//               DeleteSession at the end, whatever happened.

#include "absl/status/statusor.h"
#include "client/planning_client.h"
#include "sim/sim_options.h"
#include "sim/sim_records.h"

namespace rbplan::sim {

class RemoteEpisodeDriver {
 public:
  // `client` is shared by every thread (PlanningClient is thread-safe) and
  // must outlive the driver; the driver itself is stateless, so one driver
  // may run several episodes at once.
  RemoteEpisodeDriver(client::PlanningClient* client, SimOptions options);

  // Episode `episode` (0-based): world seed WorldSeedForEpisode(options.seed,
  // episode), session config EpisodeSessionConfig(options, episode). The
  // session is gone when this returns, on success or failure. Errors are the
  // server's status with what the driver was doing prefixed.
  absl::StatusOr<EpisodeRecord> RunEpisode(int episode) const;

  const SimOptions& options() const { return options_; }

 private:
  absl::StatusOr<EpisodeRecord> RunOverStream(int episode) const;
  absl::StatusOr<EpisodeRecord> RunOverUnary(int episode) const;

  client::PlanningClient* client_;
  SimOptions options_;
};

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_REMOTE_EPISODE_H_
