#include "client/viewer/viewer_document.h"

#include <algorithm>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "client/json_writer.h"

namespace rbplan::viewer {
namespace {

using client::JsonWriter;

// The document is read by the page's script, not by people: compact, with 9
// significant digits (positions in mm and probabilities far below the page's
// resolution, at a third of the bytes of round-trip precision), and '<', '>'
// and '&' escaped so that the JSON can sit inside the page's <script> element
// whatever a label holds ("</script>" cannot end it).
constexpr client::JsonStyle kViewerJsonStyle = {client::JsonLayout::kCompact,
                                                client::JsonNumberFormat::kSignificant9,
                                                /*escape_html=*/true};

template <typename Container>
void Numbers(const Container& values, JsonWriter& json) {
  json.BeginArray();
  for (double v : values) json.Number(v);
  json.EndArray();
}

// A model without a scene of its own: the page draws it in its generic
// view, by the state's layout and the beliefs' whole-state summaries.
bool IsGeneric(const ViewerScenario& scenario) { return scenario.model.empty(); }

void WriteLayout(const ViewerStateLayout& layout, JsonWriter& json) {
  json.BeginObject();
  json.Key("model").String(layout.model);
  json.Key("names");
  json.BeginArray();
  for (const std::string& name : layout.names) json.String(name);
  json.EndArray();
  const int dim = static_cast<int>(layout.names.size());
  json.Key("sampled_dim").Int(layout.sampled_dim);
  json.Key("analytic_dim").Int(dim - layout.sampled_dim);
  json.EndObject();
}

void WriteScenario(const ViewerScenario& scenario, const ViewerStateLayout* layout,
                   JsonWriter& json) {
  json.BeginObject();
  json.Key("model").String(scenario.model);
  json.Key("landmarks");
  json.BeginArray();
  for (const auto& landmark : scenario.landmarks) Numbers(landmark, json);
  json.EndArray();
  auto disc = [&json](const ViewerDisc& d) {
    json.BeginObject();
    json.Key("x").Number(d.x);
    json.Key("y").Number(d.y);
    json.Key("radius").Number(d.radius);
    json.EndObject();
  };
  if (scenario.goal.has_value()) {
    json.Key("goal");
    disc(*scenario.goal);
  }
  json.Key("obstacles");
  json.BeginArray();
  for (const ViewerDisc& obstacle : scenario.obstacles) disc(obstacle);
  json.EndArray();
  if (scenario.search_rescue.has_value()) {
    const ViewerSearchRescue& sar = *scenario.search_rescue;
    json.Key("search_rescue");
    json.BeginObject();
    json.Key("sensing_range").Number(sar.sensing_range);
    json.Key("scan_radius").Number(sar.scan_radius);
    json.Key("landmarks");
    json.BeginArray();
    for (const ViewerLandmarkPrior& prior : sar.landmarks) {
      json.BeginObject();
      json.Key("x").Number(prior.x);
      json.Key("y").Number(prior.y);
      json.Key("covariance");
      Numbers(prior.covariance, json);
      json.Key("victim_probability").Number(prior.victim_probability);
      json.EndObject();
    }
    json.EndArray();
    json.EndObject();
  }
  if (layout != nullptr) {
    json.Key("state");
    WriteLayout(*layout, json);
  }
  json.Key("max_steps").Int(scenario.max_steps);
  json.EndObject();
}

void WriteBelief(const ViewerBelief& belief, bool generic, JsonWriter& json) {
  json.BeginObject();
  json.Key("filter").String(belief.filter);
  json.Key("mean");
  Numbers(belief.mean, json);
  json.Key("covariance");
  Numbers(belief.covariance, json);
  // Only a model without a scene has them: a localization or
  // search-and-rescue document is what it was.
  if (generic) {
    json.Key("state_mean");
    Numbers(belief.state_mean, json);
    json.Key("state_variance");
    Numbers(belief.state_variance, json);
  }
  json.Key("ess").Number(belief.ess);
  json.Key("total_particles").Int(belief.total_particles);
  // Only models that map landmarks have the key: a localization document
  // is what it was.
  if (!belief.landmarks.empty()) {
    json.Key("landmarks");
    json.BeginArray();
    for (const ViewerLandmarkBelief& landmark : belief.landmarks) {
      json.BeginObject();
      json.Key("x").Number(landmark.x);
      json.Key("y").Number(landmark.y);
      json.Key("covariance");
      Numbers(landmark.covariance, json);
      json.Key("victim_probability").Number(landmark.victim_probability);
      json.Key("visited").Bool(landmark.visited);
      json.EndObject();
    }
    json.EndArray();
  }
  json.Key("particles");
  json.BeginArray();
  for (const ViewerParticle& p : belief.particles) {
    json.BeginObject();
    json.Key("w").Number(p.weight);
    json.Key("s");
    Numbers(p.sampled, json);
    if (!p.mean.empty()) {
      json.Key("m");
      Numbers(p.mean, json);
      json.Key("c");
      Numbers(p.covariance, json);
    }
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
}

void WriteTree(const ViewerTree& tree, JsonWriter& json) {
  json.BeginObject();
  json.Key("nodes");
  json.BeginArray();
  for (const ViewerTreeNode& node : tree.nodes) {
    json.BeginObject();
    json.Key("kind").String(node.belief ? "belief" : "action");
    json.Key("depth").Int(node.depth);
    json.Key("action").Int(node.action);
    if (!node.belief) json.Key("name").String(node.action_name);
    json.Key("visits").Int(node.visits);
    if (!node.belief) json.Key("q").Number(node.q);
    if (node.belief) {
      json.Key("observation_count").Int(node.observation_count);
      json.Key("particles").Int(node.particles);
      if (!node.observation.empty()) {
        json.Key("observation");
        Numbers(node.observation, json);
      }
      if (node.node_belief.has_value()) {
        json.Key("belief");
        json.BeginObject();
        json.Key("mean");
        Numbers(node.node_belief->mean, json);
        json.Key("covariance");
        Numbers(node.node_belief->covariance, json);
        json.Key("heading_sd").Number(node.node_belief->heading_stddev);
        json.Key("ess").Number(node.node_belief->ess);
        json.EndObject();
      }
    }
    json.Key("children");
    json.BeginArray();
    for (int child : node.children) json.Int(child);
    json.EndArray();
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
}

void WritePlan(const ViewerPlan& plan, JsonWriter& json) {
  json.BeginObject();
  json.Key("action").Int(plan.action);
  json.Key("action_name").String(plan.action_name);
  json.Key("q").Number(plan.q);
  json.Key("visits").Int(plan.visits);
  json.Key("iterations").Int(plan.iterations);
  json.Key("plan_ms").Number(plan.plan_ms);
  json.Key("call_ms").Number(plan.call_ms);
  json.Key("tree_nodes").Int(plan.tree_nodes);
  json.Key("max_depth_reached").Int(plan.max_depth_reached);
  json.Key("stop_reason").String(plan.stop_reason);
  json.Key("actions");
  json.BeginArray();
  for (const ViewerActionStatistics& a : plan.actions) {
    json.BeginObject();
    json.Key("action").Int(a.action);
    json.Key("name").String(a.name);
    json.Key("visits").Int(a.visits);
    json.Key("q").Number(a.q);
    json.EndObject();
  }
  json.EndArray();
  json.Key("tree_depth").Int(plan.tree_depth);
  json.Key("trees");
  json.BeginArray();
  for (const ViewerTree& tree : plan.trees) WriteTree(tree, json);
  json.EndArray();
  json.EndObject();
}

void WriteFrame(const ViewerFrame& frame, bool generic, JsonWriter& json) {
  json.BeginObject();
  json.Key("step").Int(frame.step);
  json.Key("true_state");
  if (frame.true_state.has_value()) {
    Numbers(*frame.true_state, json);
  } else {
    json.Null();
  }
  json.Key("action_taken").String(frame.action_taken);
  json.Key("reward").Number(frame.reward);
  json.Key("update").String(frame.update);
  if (!frame.true_landmarks.empty()) {
    json.Key("true_landmarks");
    json.BeginArray();
    for (const ViewerTrueLandmark& landmark : frame.true_landmarks) {
      json.BeginObject();
      json.Key("x").Number(landmark.x);
      json.Key("y").Number(landmark.y);
      json.Key("victim").Bool(landmark.victim);
      json.Key("visited").Bool(landmark.visited);
      json.EndObject();
    }
    json.EndArray();
  }
  json.Key("belief");
  if (frame.belief.has_value()) {
    WriteBelief(*frame.belief, generic, json);
  } else {
    json.Null();
  }
  json.Key("plan");
  if (frame.plan.has_value()) {
    WritePlan(*frame.plan, json);
  } else {
    json.Null();
  }
  json.EndObject();
}

void WriteEpisode(const ViewerEpisode& episode, JsonWriter& json) {
  json.BeginObject();
  json.Key("label").String(episode.label);
  json.Key("episode").Int(episode.episode);
  json.Key("world_seed").Uint(episode.world_seed);
  json.Key("session_seed").Uint(episode.session_seed);
  json.Key("session").String(episode.session);
  json.Key("filter").String(episode.filter);
  json.Key("planner").String(episode.planner);
  const bool generic = IsGeneric(episode.scenario);
  const ViewerStateLayout layout = generic ? CompleteLayout(episode) : ViewerStateLayout{};
  json.Key("scenario");
  WriteScenario(episode.scenario, generic ? &layout : nullptr, json);
  json.Key("outcome").String(episode.outcome);
  json.Key("steps").Int(episode.steps);
  json.Key("discounted_return").Number(episode.discounted_return);
  json.Key("undiscounted_return").Number(episode.undiscounted_return);
  json.Key("upper_bound").Number(episode.upper_bound);
  json.Key("status").String(episode.status);
  json.Key("frames");
  json.BeginArray();
  for (const ViewerFrame& frame : episode.frames) WriteFrame(frame, generic, json);
  json.EndArray();
  json.EndObject();
}

}  // namespace

std::optional<ViewerTreeBelief> TreeBeliefFromSummary(const std::vector<double>& mean,
                                                      const std::vector<double>& covariance,
                                                      double heading_stddev, double ess) {
  ViewerTreeBelief out;
  if (mean.size() != out.mean.size() || covariance.size() != out.covariance.size()) {
    return std::nullopt;
  }
  std::copy(mean.begin(), mean.end(), out.mean.begin());
  std::copy(covariance.begin(), covariance.end(), out.covariance.begin());
  out.heading_stddev = heading_stddev;
  out.ess = ess;
  return out;
}

ViewerStateLayout CompleteLayout(const ViewerEpisode& episode) {
  ViewerStateLayout layout =
      episode.scenario.state.has_value() ? *episode.scenario.state : ViewerStateLayout{};
  // The state's length: the first belief's summary, else the first true
  // state, else the names the scenario gives.
  const ViewerBelief* first_belief = nullptr;
  for (const ViewerFrame& frame : episode.frames) {
    if (frame.belief.has_value()) {
      first_belief = &*frame.belief;
      break;
    }
  }
  size_t dim = 0;
  if (first_belief != nullptr) dim = first_belief->state_mean.size();
  for (const ViewerFrame& frame : episode.frames) {
    if (dim > 0) break;
    if (frame.true_state.has_value()) dim = frame.true_state->size();
  }
  if (dim == 0) dim = layout.names.size();
  for (size_t i = layout.names.size(); i < dim; ++i) layout.names.push_back("s" + std::to_string(i));
  layout.names.resize(dim);
  if (layout.sampled_dim < 0) {
    // An RBPF particle carries s^π sampled and s^α as its Gaussian; a SIR
    // particle samples the whole state.
    layout.sampled_dim = static_cast<int>(dim);
    if (first_belief != nullptr && !first_belief->particles.empty() &&
        !first_belief->particles.front().mean.empty()) {
      layout.sampled_dim = static_cast<int>(first_belief->particles.front().sampled.size());
    }
  }
  layout.sampled_dim = std::clamp(layout.sampled_dim, 0, static_cast<int>(dim));
  return layout;
}

std::vector<ViewerParticle> HeaviestParticles(std::vector<ViewerParticle> particles, int cap) {
  if (cap < 1) return {};
  if (particles.size() <= static_cast<size_t>(cap)) return particles;
  std::vector<size_t> order(particles.size());
  std::iota(order.begin(), order.end(), size_t{0});
  std::stable_sort(order.begin(), order.end(), [&particles](size_t a, size_t b) {
    return particles[a].weight > particles[b].weight;
  });
  order.resize(static_cast<size_t>(cap));
  std::sort(order.begin(), order.end());
  std::vector<ViewerParticle> kept;
  kept.reserve(order.size());
  for (size_t i : order) kept.push_back(std::move(particles[i]));
  return kept;
}

std::string ViewerJson(const ViewerDocument& document) {
  JsonWriter json(kViewerJsonStyle);
  json.BeginObject();
  json.Key("format").String("rbplan-viewer/1");
  json.Key("title").String(document.title);
  json.Key("generator").String(document.generator);
  json.Key("particle_cap").Int(document.particle_cap);
  json.Key("episodes");
  json.BeginArray();
  for (const ViewerEpisode& episode : document.episodes) WriteEpisode(episode, json);
  json.EndArray();
  json.EndObject();
  return json.Finish();
}

}  // namespace rbplan::viewer
