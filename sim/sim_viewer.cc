#include "sim/sim_viewer.h"

#include <array>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "sim/sim_report.h"
#include "world/world.h"

namespace rbplan::sim {
namespace {

std::vector<viewer::ViewerTrueLandmark> ViewerLandmarks(const std::vector<TrueLandmark>& truth) {
  std::vector<viewer::ViewerTrueLandmark> out;
  out.reserve(truth.size());
  for (const TrueLandmark& l : truth) out.push_back({l.x, l.y, l.victim, l.visited});
  return out;
}

}  // namespace

viewer::ViewerEpisode ViewerEpisodeFromRecord(const EpisodeRecord& episode) {
  viewer::ViewerEpisode out;
  out.episode = episode.episode;
  out.world_seed = episode.world_seed;
  out.session_seed = episode.session_seed;
  out.session = episode.session;
  out.filter = episode.filter;
  out.planner = episode.planner;
  out.scenario = episode.scenario;
  out.outcome = EpisodeOutcomeText(episode);
  out.steps = static_cast<int>(episode.steps_log.size());
  out.discounted_return = episode.discounted_return;
  out.undiscounted_return = episode.undiscounted_return;
  out.upper_bound = episode.upper_bound;
  if (episode.failed()) out.status = episode.status.ToString();
  out.label = absl::StrCat("episode ", episode.episode, " (world seed ", episode.world_seed,
                           "): ", out.outcome, " after ", out.steps,
                           out.steps == 1 ? " step" : " steps");
  const size_t steps = episode.steps_log.size();
  out.frames.reserve(steps + 1);
  viewer::ViewerFrame start;
  start.step = 0;
  // A model with a scene draws the pose (the first three components, as
  // ever: its documents do not change); the generic view charts every
  // component of the truth.
  const bool generic_view = out.scenario.state.has_value();
  const auto truth = [generic_view](const std::array<double, 3>& pose,
                                    const std::vector<double>& full) {
    return generic_view && !full.empty() ? full : viewer::StateVector(pose);
  };
  start.true_state = truth(episode.start_state, episode.full_start_state);
  start.true_landmarks = ViewerLandmarks(episode.start_landmarks);
  start.belief = episode.initial_belief;
  if (steps > 0) start.plan = episode.steps_log[0].viewer_plan;
  out.frames.push_back(std::move(start));
  for (size_t k = 0; k < steps; ++k) {
    const StepRecord& step = episode.steps_log[k];
    viewer::ViewerFrame frame;
    frame.step = step.step;
    frame.true_state = truth(step.true_state, step.full_true_state);
    frame.true_landmarks = ViewerLandmarks(step.true_landmarks);
    frame.action_taken = step.action_name;
    frame.reward = step.reward;
    frame.update = StepUpdateName(step.update);
    frame.belief = step.viewer_belief;
    if (k + 1 < steps) frame.plan = episode.steps_log[k + 1].viewer_plan;
    out.frames.push_back(std::move(frame));
  }
  return out;
}

}  // namespace rbplan::sim
