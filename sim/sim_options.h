#ifndef RBPLAN_SIM_SIM_OPTIONS_H_
#define RBPLAN_SIM_SIM_OPTIONS_H_

// rbplan-sim's settings in one struct (the flags only fill it in, in
// sim_main.cc), with the seed rule that ties an episode to its world and its
// session. Everything that must be identical between a run over the wire and
// a replay in process (tests/sim/) is decided here.

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/time/time.h"
#include "client/model_catalog.h"
#include "client/retry_policy.h"
#include "rbplan/v1/config.pb.h"

namespace rbplan::sim {

enum class SimMode {
  kRun,    // one PlanningService.Run stream per episode (the default)
  kUnary,  // Plan, world step, UpdateBelief(expected_step) per step
};
std::string SimModeName(SimMode mode);  // "run", "unary"
absl::StatusOr<SimMode> ParseSimMode(const std::string& text);

struct SimOptions {
  std::string server = "127.0.0.1:50051";
  SimMode mode = SimMode::kRun;
  int episodes = 1;
  // Episode i (0-based) uses world seed `seed + i` and the session seed
  // SessionSeedForWorld(seed + i).
  uint64_t seed = 1;
  // Episodes run over this many sessions at once, one thread each.
  int concurrency = 1;
  // Per plan; unset fields take the session's defaults (PlannerConfig).
  std::optional<absl::Duration> budget;
  std::optional<int64_t> iterations;
  // The session's configuration before the per-episode seed is set: the
  // canonical problem, or a --config_json file, with the filter/planner flags
  // applied (client::ApplySessionSettings). Its own seed, if any, is replaced.
  rbplan::v1::SessionConfig session_config;
  // The models whose scenarios this client reads and whose worlds it makes:
  // the built-in ones, and the plug-ins of --model-plugin-dir
  // (client/model_catalog.h). Never null. A plug-in model's world is the
  // plug-in's generative model, so rbplan-sim loads the same plug-in the
  // server serves.
  std::shared_ptr<const client::ModelCatalog> models = client::ModelCatalog::BuiltIn();
  // Deadline of each unary call and of each Run-stream message (the start
  // and every step: the client's per-step watchdog). A Run stream as a whole
  // gets this times the scenario's step limit plus one.
  absl::Duration call_deadline = absl::Seconds(30);
  // A call or stream message that fails with UNAVAILABLE, DEADLINE_EXCEEDED,
  // RESOURCE_EXHAUSTED or ABORTED (replicas racing on a shared store) is
  // tried again after a capped exponential back-off with full jitter, at
  // most max_retries times in a row (a success starts the count again); the
  // episode resumes on the same session.
  client::RetryPolicy retry{/*max_retries=*/5, /*initial_backoff=*/absl::Milliseconds(200),
                            /*max_backoff=*/absl::Seconds(10), /*multiplier=*/2.0};
  // Empty: not written.
  std::string steps_csv;
  std::string episodes_csv;
  // One row per step per landmark (models that map landmarks: search and
  // rescue). Empty: not written.
  std::string landmark_csv;
  // Print a line per step to stdout (the episode lines and the summary are
  // always printed).
  bool print_steps = false;
  // A progress line on stderr, at most once a second, while episodes run.
  bool progress = true;
  // Leave each episode's session on the server when the episode ends
  // (instead of deleting it), so that a test can read its final step back
  // and check it against the steps this run confirmed (scripts/chaos.py).
  bool keep_sessions = false;
  // A line on stderr when an episode's session is first opened and when
  // each step is confirmed, so that a reader timing the lines as they
  // arrive has every step's latency, retries included (scripts/chaos.py).
  bool log_steps = false;
  // Non-empty: write the episode viewer (docs/VIEWER.md) to this HTML file.
  // The belief's particles are then fetched (GetBelief) after every update,
  // one call more per step.
  std::string html;
  // The page holds the first html_episodes episodes played (a page of many
  // hundred episodes of particles would be too heavy to open), each with at
  // most html_particles particles per step drawn, the heaviest.
  int html_episodes = 20;
  int html_particles = 300;
  // Set: plans also return their search trees to this depth (PlanRequest.
  // tree_depth) for the viewer's tree view, at the steps in tree_steps (all
  // when empty). Unary mode only: a Run stream's step cannot ask for a tree.
  std::optional<int32_t> tree_depth;
  std::vector<int> tree_steps;

  // OK, or INVALID_ARGUMENT naming the option.
  absl::Status Validate() const;
};

// Whether the true world of `config`'s scenario has landmarks
// (TrueWorld::true_landmarks; search and rescue): then the episodes CSV has
// the victims' columns and --landmark_csv may be written. Asks the world
// layer, so that rbplan-sim names no model. INVALID_ARGUMENT for a scenario
// that does not validate, UNIMPLEMENTED for a model without a world.
absl::StatusOr<bool> RunMapsLandmarks(const rbplan::v1::SessionConfig& config,
                                      const client::ModelCatalog& models);

// OK unless `config` names a model (NamedScenario) that `models` does not
// know: rbplan-sim could create its sessions but never make their world,
// so it says at once that --model-plugin-dir is missing (INVALID_ARGUMENT).
absl::Status CheckModelKnown(const rbplan::v1::SessionConfig& config,
                             const client::ModelCatalog& models);

// `options` with the run's model known: --landmark_csv needs landmarks.
absl::Status ValidateForModel(const SimOptions& options, bool maps_landmarks);

// Whether step `step` (1-based) of an episode asks its plan for a tree.
bool WantsTree(const SimOptions& options, int64_t step);

// The world seed of episode `episode`.
uint64_t WorldSeedForEpisode(uint64_t base_seed, int episode);

// The seed of the session (belief and plans) that plays against the world of
// `world_seed`: world_seed + 1000, the rule rbplan-episode uses, so that an
// rbplan-sim episode can be replayed in process with rbplan-episode
// --seed=<world seed> and the same planner settings. Distinct from the world
// seed so that the belief's draws never mirror the world's.
uint64_t SessionSeedForWorld(uint64_t world_seed);

// The SessionConfig an episode's session is created with: the options'
// config with the episode's session seed.
rbplan::v1::SessionConfig EpisodeSessionConfig(const SimOptions& options, int episode);

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_OPTIONS_H_
