#ifndef RBPLAN_SIM_SIM_RECORDS_H_
#define RBPLAN_SIM_SIM_RECORDS_H_

// What rbplan-sim records of an episode: one StepRecord per world step and
// one EpisodeRecord per episode. Plain data, shared by the driver that fills
// them, the text log and the CSV writers, so that the three cannot disagree
// on what a column means.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "client/viewer/viewer_document.h"
#include "world/world.h"

namespace rbplan::sim {

// What became of a step's belief update.
enum class StepUpdate {
  kApplied,      // answered the first time it reached the server
  kReplayed,     // resent after a failure; the server had applied it and replayed its answer
  kUnconfirmed,  // played in the world, never answered (the episode failed): no belief
};
inline const char* StepUpdateName(StepUpdate update) {
  switch (update) {
    case StepUpdate::kApplied:
      return "applied";
    case StepUpdate::kReplayed:
      return "replayed";
    case StepUpdate::kUnconfirmed:
      return "unconfirmed";
  }
  return "unknown";
}

// What the belief says of one landmark (BeliefSummary.landmarks): its merged
// Gaussian over the particles, the probability that it holds a victim, and
// whether a scan has reported on it.
struct LandmarkBelief {
  double x = 0.0;
  double y = 0.0;
  std::array<double, 4> covariance = {};  // row-major 2 × 2
  double victim_probability = 0.0;
  bool visited = false;
};

// Step k (1-based): the action planned from the belief after step k − 1,
// what the world did with it, and the belief after the update with the
// observation that followed.
struct StepRecord {
  int episode = 0;
  int step = 0;
  // The true state after the step (ξ, η, θ), θ wrapped to (−π, π].
  std::array<double, 3> true_state = {0.0, 0.0, 0.0};
  // Every component of it, as the world gives it (TrueWorld::true_state):
  // the truth of a model without a scene's generic view, which charts each
  // component (a plug-in's state may have more than three).
  std::vector<double> full_true_state;
  int action = 0;
  std::string action_name;
  double reward = 0.0;
  // The belief after the update: mean (ξ, η, θ) and covariance, row-major.
  std::array<double, 3> belief_mean = {0.0, 0.0, 0.0};
  std::array<double, 9> belief_covariance = {};
  // Normalized ESS after reweighting, before any resampling.
  double ess = 1.0;
  bool resampled = false;
  // The plan that chose `action`: Q and visits of that action at the root,
  // iterations, search time on the server and the call's round trip seen by
  // the client (Run mode: the round trip of the message that returned the
  // plan, which includes the previous belief update).
  double plan_q = 0.0;
  int64_t plan_visits = 0;
  int64_t plan_iterations = 0;
  double plan_ms = 0.0;
  double call_ms = 0.0;
  // kUnconfirmed: the belief fields above are NaN.
  StepUpdate update = StepUpdate::kApplied;
  // Models that map landmarks (TrueWorld::true_landmarks not empty): the
  // landmarks' truth after the step, and the belief's landmarks after the
  // update (empty when kUnconfirmed). Empty for other models.
  std::vector<TrueLandmark> true_landmarks;
  std::vector<LandmarkBelief> belief_landmarks;
  // Only for the viewer (SimOptions::html): the plan that chose `action`
  // with every root action's Q and visits (and its trees when asked for),
  // and the belief's particles after the update (capped).
  std::optional<viewer::ViewerPlan> viewer_plan;
  std::optional<viewer::ViewerBelief> viewer_belief;
};

struct EpisodeRecord {
  int episode = 0;
  uint64_t world_seed = 0;
  uint64_t session_seed = 0;
  std::string session;  // "sessions/{id}", deleted when the episode ended
  std::array<double, 3> start_state = {0.0, 0.0, 0.0};
  // Every component of the start state (StepRecord::full_true_state).
  std::vector<double> full_start_state;
  // Models that map landmarks: the landmarks' truth at the start and after
  // the last step played (what victims_found counts). Empty for other
  // models, and when the episode failed before its world was made.
  std::vector<TrueLandmark> start_landmarks;
  std::vector<TrueLandmark> final_landmarks;
  EpisodeOutcome outcome = EpisodeOutcome::kRunning;
  // The world's outcome_name(): EpisodeOutcomeName(outcome) but for a
  // model's own terminal event (kTerminal), which it names ("miss"). Empty
  // when the episode failed before its world was made.
  std::string outcome_name;
  int steps = 0;
  double discounted_return = 0.0;
  double undiscounted_return = 0.0;
  double upper_bound = 0.0;
  // Sum over the steps of StepRecord::plan_ms (server search time).
  double total_plan_ms = 0.0;
  double wall_seconds = 0.0;
  std::vector<StepRecord> steps_log;
  // Calls (or stream messages) tried again after UNAVAILABLE,
  // DEADLINE_EXCEEDED, RESOURCE_EXHAUSTED or ABORTED, over the whole episode.
  int retries = 0;
  // Not OK: the episode failed ("episode 3: ..."); steps_log holds every
  // step played until then, `steps` and the returns count them.
  absl::Status status;
  // The failure was the server losing the session (NOT_FOUND after it had
  // been there, e.g. a restart of a server with in-memory sessions): the
  // episode cannot go on, but the next ones can.
  bool session_lost = false;

  // Only for the viewer (SimOptions::html): the session's map, filter and
  // planner, and the belief before the first step.
  viewer::ViewerScenario scenario;
  std::string filter;
  std::string planner;
  std::optional<viewer::ViewerBelief> initial_belief;

  bool failed() const { return !status.ok(); }
};

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_RECORDS_H_
