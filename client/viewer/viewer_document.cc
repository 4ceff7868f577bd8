#include "client/viewer/viewer_document.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <string>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rbplan::viewer {
namespace {

// A minimal JSON writer: the document is small and fixed in shape, so a
// dependency for it would be more than it saves. Commas are placed by the
// writer, so the callers only open, name and close.
class JsonWriter {
 public:
  void BeginObject() { Open('{'); }
  void EndObject() { Close('}'); }
  void BeginArray() { Open('['); }
  void EndArray() { Close(']'); }
  void Key(const std::string& key) {
    Separate();
    String(key);
    out_ += ':';
    after_key_ = true;
  }
  void Value(double value) {
    Separate();
    // 9 significant digits: positions in mm and probabilities far below the
    // page's resolution, at a third of the bytes of round-trip precision.
    if (std::isfinite(value)) {
      absl::StrAppendFormat(&out_, "%.9g", value);
    } else {
      out_ += "null";
    }
  }
  void Value(int64_t value) {
    Separate();
    absl::StrAppend(&out_, value);
  }
  void Value(int value) { Value(static_cast<int64_t>(value)); }
  void Value(uint64_t value) {
    Separate();
    absl::StrAppend(&out_, value);
  }
  void Value(bool value) {
    Separate();
    out_ += value ? "true" : "false";
  }
  void Value(const std::string& value) {
    Separate();
    String(value);
  }
  void Null() {
    Separate();
    out_ += "null";
  }
  template <typename Container>
  void Numbers(const Container& values) {
    BeginArray();
    for (double v : values) Value(v);
    EndArray();
  }
  template <typename T>
  void Field(const std::string& key, const T& value) {
    Key(key);
    Value(value);
  }
  std::string Take() { return std::move(out_); }

 private:
  void Open(char bracket) {
    Separate();
    out_ += bracket;
    first_ = true;
  }
  void Close(char bracket) {
    out_ += bracket;
    first_ = false;
  }
  void Separate() {
    if (after_key_) {
      after_key_ = false;
      first_ = false;
      return;
    }
    if (!first_ && !out_.empty()) out_ += ',';
    first_ = false;
  }
  // '<', '>' and '&' are escaped too, so that the JSON can sit inside the
  // page's <script> element whatever a label holds ("</script>" cannot end it).
  void String(const std::string& text) {
    out_ += '"';
    for (unsigned char c : text) {
      switch (c) {
        case '"':
          out_ += "\\\"";
          break;
        case '\\':
          out_ += "\\\\";
          break;
        case '\n':
          out_ += "\\n";
          break;
        case '\r':
          out_ += "\\r";
          break;
        case '\t':
          out_ += "\\t";
          break;
        case '<':
        case '>':
        case '&':
          absl::StrAppendFormat(&out_, "\\u%04x", c);
          break;
        default:
          if (c < 0x20) {
            absl::StrAppendFormat(&out_, "\\u%04x", c);
          } else {
            out_ += static_cast<char>(c);
          }
      }
    }
    out_ += '"';
  }

  std::string out_;
  bool first_ = true;
  bool after_key_ = false;
};

void WriteScenario(const ViewerScenario& scenario, JsonWriter& json) {
  json.BeginObject();
  json.Key("landmarks");
  json.BeginArray();
  for (const auto& landmark : scenario.landmarks) json.Numbers(landmark);
  json.EndArray();
  auto disc = [&json](const ViewerDisc& d) {
    json.BeginObject();
    json.Field("x", d.x);
    json.Field("y", d.y);
    json.Field("radius", d.radius);
    json.EndObject();
  };
  json.Key("goal");
  disc(scenario.goal);
  json.Key("obstacles");
  json.BeginArray();
  for (const ViewerDisc& obstacle : scenario.obstacles) disc(obstacle);
  json.EndArray();
  json.Field("max_steps", scenario.max_steps);
  json.EndObject();
}

void WriteBelief(const ViewerBelief& belief, JsonWriter& json) {
  json.BeginObject();
  json.Field("filter", belief.filter);
  json.Key("mean");
  json.Numbers(belief.mean);
  json.Key("covariance");
  json.Numbers(belief.covariance);
  json.Field("ess", belief.ess);
  json.Field("total_particles", belief.total_particles);
  json.Key("particles");
  json.BeginArray();
  for (const ViewerParticle& p : belief.particles) {
    json.BeginObject();
    json.Field("w", p.weight);
    json.Key("s");
    json.Numbers(p.sampled);
    if (!p.mean.empty()) {
      json.Key("m");
      json.Numbers(p.mean);
      json.Key("c");
      json.Numbers(p.covariance);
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
    json.Field("kind", std::string(node.belief ? "belief" : "action"));
    json.Field("depth", node.depth);
    json.Field("action", node.action);
    if (!node.belief) json.Field("name", node.action_name);
    json.Field("visits", node.visits);
    if (!node.belief) json.Field("q", node.q);
    if (node.belief) {
      json.Field("observation_count", node.observation_count);
      json.Field("particles", node.particles);
      if (!node.observation.empty()) {
        json.Key("observation");
        json.Numbers(node.observation);
      }
      if (node.node_belief.has_value()) {
        json.Key("belief");
        json.BeginObject();
        json.Key("mean");
        json.Numbers(node.node_belief->mean);
        json.Key("covariance");
        json.Numbers(node.node_belief->covariance);
        json.Field("heading_sd", node.node_belief->heading_stddev);
        json.Field("ess", node.node_belief->ess);
        json.EndObject();
      }
    }
    json.Key("children");
    json.BeginArray();
    for (int child : node.children) json.Value(child);
    json.EndArray();
    json.EndObject();
  }
  json.EndArray();
  json.EndObject();
}

void WritePlan(const ViewerPlan& plan, JsonWriter& json) {
  json.BeginObject();
  json.Field("action", plan.action);
  json.Field("action_name", plan.action_name);
  json.Field("q", plan.q);
  json.Field("visits", plan.visits);
  json.Field("iterations", plan.iterations);
  json.Field("plan_ms", plan.plan_ms);
  json.Field("call_ms", plan.call_ms);
  json.Field("tree_nodes", plan.tree_nodes);
  json.Field("max_depth_reached", plan.max_depth_reached);
  json.Field("stop_reason", plan.stop_reason);
  json.Key("actions");
  json.BeginArray();
  for (const ViewerActionStatistics& a : plan.actions) {
    json.BeginObject();
    json.Field("action", a.action);
    json.Field("name", a.name);
    json.Field("visits", a.visits);
    json.Field("q", a.q);
    json.EndObject();
  }
  json.EndArray();
  json.Field("tree_depth", plan.tree_depth);
  json.Key("trees");
  json.BeginArray();
  for (const ViewerTree& tree : plan.trees) WriteTree(tree, json);
  json.EndArray();
  json.EndObject();
}

void WriteFrame(const ViewerFrame& frame, JsonWriter& json) {
  json.BeginObject();
  json.Field("step", frame.step);
  json.Key("true_state");
  if (frame.true_state.has_value()) {
    json.Numbers(*frame.true_state);
  } else {
    json.Null();
  }
  json.Field("action_taken", frame.action_taken);
  json.Field("reward", frame.reward);
  json.Field("update", frame.update);
  json.Key("belief");
  if (frame.belief.has_value()) {
    WriteBelief(*frame.belief, json);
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
  json.Field("label", episode.label);
  json.Field("episode", episode.episode);
  json.Field("world_seed", episode.world_seed);
  json.Field("session_seed", episode.session_seed);
  json.Field("session", episode.session);
  json.Field("filter", episode.filter);
  json.Field("planner", episode.planner);
  json.Key("scenario");
  WriteScenario(episode.scenario, json);
  json.Field("outcome", episode.outcome);
  json.Field("steps", episode.steps);
  json.Field("discounted_return", episode.discounted_return);
  json.Field("undiscounted_return", episode.undiscounted_return);
  json.Field("upper_bound", episode.upper_bound);
  json.Field("status", episode.status);
  json.Key("frames");
  json.BeginArray();
  for (const ViewerFrame& frame : episode.frames) WriteFrame(frame, json);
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
  JsonWriter json;
  json.BeginObject();
  json.Field("format", std::string("rbplan-viewer/1"));
  json.Field("title", document.title);
  json.Field("generator", document.generator);
  json.Field("particle_cap", document.particle_cap);
  json.Key("episodes");
  json.BeginArray();
  for (const ViewerEpisode& episode : document.episodes) WriteEpisode(episode, json);
  json.EndArray();
  json.EndObject();
  return json.Take();
}

}  // namespace rbplan::viewer
