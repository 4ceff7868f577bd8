#include "client/viewer/viewer_proto.h"

#include <limits>
#include <string>
#include <vector>

#include "absl/time/time.h"
#include "client/conversions.h"
#include "client/viewer/viewer_scene.h"

namespace rbplan::viewer {
namespace {

std::string StopReasonName(rbplan::v1::PlanStopReason reason) {
  switch (reason) {
    case rbplan::v1::PLAN_STOP_REASON_ITERATIONS:
      return "iterations";
    case rbplan::v1::PLAN_STOP_REASON_DEADLINE:
      return "deadline";
    case rbplan::v1::PLAN_STOP_REASON_CANCELLED:
      return "cancelled";
    default:
      return "unspecified";
  }
}

}  // namespace

ViewerPlan PlanFromProto(const rbplan::v1::PlanResponse& plan, double call_ms, int tree_depth) {
  const rbplan::v1::PlanStatistics& stats = plan.statistics();
  ViewerPlan out;
  out.action = plan.action();
  out.action_name = plan.action_name();
  out.q = stats.q();
  out.visits = stats.visits();
  out.iterations = stats.iterations();
  out.plan_ms = absl::ToDoubleMilliseconds(client::FromProtoDuration(stats.elapsed()));
  out.call_ms = call_ms;
  out.tree_nodes = stats.tree_nodes();
  out.max_depth_reached = stats.max_depth_reached();
  out.stop_reason = StopReasonName(stats.stop_reason());
  // Action names by index, for the tree's action nodes; the root statistics
  // hold every action tried, and a tree names no action the root did not.
  std::vector<std::string> names;
  for (const rbplan::v1::ActionStatistics& a : stats.actions()) {
    out.actions.push_back(ViewerActionStatistics{a.action(), a.name(), a.visits(), a.q()});
    if (a.action() >= 0 && a.action() < 1024) {
      if (names.size() <= static_cast<size_t>(a.action())) names.resize(a.action() + 1);
      names[a.action()] = a.name();
    }
  }
  out.tree_depth = tree_depth;
  for (const rbplan::v1::PlanTree& tree : stats.trees()) {
    ViewerTree view;
    view.nodes.reserve(tree.nodes_size());
    for (const rbplan::v1::PlanTreeNode& node : tree.nodes()) {
      ViewerTreeNode n;
      n.belief = node.kind() != rbplan::v1::PLAN_TREE_NODE_KIND_ACTION;
      n.depth = node.depth();
      n.action = node.action();
      if (!n.belief) {
        n.action_name = node.action() >= 0 && static_cast<size_t>(node.action()) < names.size() &&
                                !names[node.action()].empty()
                            ? names[node.action()]
                            : "action " + std::to_string(node.action());
      }
      n.visits = node.visits();
      n.q = node.q();
      n.observation_count = node.observation_count();
      n.particles = node.particles();
      n.observation.assign(node.observation().begin(), node.observation().end());
      if (node.has_belief()) {
        const rbplan::v1::PlanTreeBelief& belief = node.belief();
        double heading_stddev = std::numeric_limits<double>::quiet_NaN();
        for (const rbplan::v1::AngleSummary& angle : belief.angles()) {
          if (angle.component() == 2) heading_stddev = angle.circular_stddev();  // θ
        }
        n.node_belief =
            TreeBeliefFromSummary({belief.mean().begin(), belief.mean().end()},
                                  {belief.covariance().begin(), belief.covariance().end()},
                                  heading_stddev, belief.normalized_ess());
      }
      // Indices out of range would make the page walk off the array: drop
      // them here rather than trust the wire.
      for (int child : node.children()) {
        if (child > 0 && child < tree.nodes_size()) n.children.push_back(child);
      }
      view.nodes.push_back(std::move(n));
    }
    out.trees.push_back(std::move(view));
  }
  return out;
}

ViewerBelief BeliefFromProto(const rbplan::v1::Belief& belief, int particle_cap) {
  ViewerBelief out;
  out.filter = belief.filter() == rbplan::v1::FILTER_KIND_SIRPF ? "sirpf" : "rbpf";
  const rbplan::v1::BeliefSummary& summary = belief.summary();
  // The pose: the state's first three components and their 3 × 3 block of
  // the covariance (row-major over the whole state: a search-and-rescue
  // state is 3 + 3N wide, so its first nine entries are not the block).
  // A plug-in's state of fewer than three components leaves the rest NaN.
  const int dim = summary.mean_size();
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  if (dim < 3) {
    out.mean.fill(kNone);
    out.covariance.fill(kNone);
  }
  for (int i = 0; i < 3 && i < dim; ++i) out.mean[i] = summary.mean(i);
  if (summary.covariance_size() == dim * dim) {
    for (int r = 0; r < 3 && r < dim; ++r) {
      for (int c = 0; c < 3 && c < dim; ++c)
        out.covariance[3 * r + c] = summary.covariance(r * dim + c);
    }
  }
  // The whole state, for a model without a scene (the generic view): the
  // mean and the covariance's diagonal (NaN if the covariance is not the
  // state's square).
  out.state_mean.assign(summary.mean().begin(), summary.mean().end());
  out.state_variance.assign(dim, kNone);
  if (summary.covariance_size() == dim * dim) {
    for (int i = 0; i < dim; ++i) out.state_variance[i] = summary.covariance(i * dim + i);
  }
  for (const rbplan::v1::LandmarkSummary& landmark : summary.landmarks()) {
    ViewerLandmarkBelief view;
    view.x = landmark.x();
    view.y = landmark.y();
    view.covariance.fill(std::numeric_limits<double>::quiet_NaN());
    for (int i = 0; i < 4 && i < landmark.covariance_size(); ++i) {
      view.covariance[i] = landmark.covariance(i);
    }
    view.victim_probability = landmark.victim_probability();
    view.visited = landmark.visited();
    out.landmarks.push_back(view);
  }
  out.ess = summary.normalized_ess();
  out.total_particles = belief.particles_size();
  std::vector<ViewerParticle> particles;
  particles.reserve(belief.particles_size());
  for (const rbplan::v1::Particle& p : belief.particles()) {
    particles.push_back(ViewerParticle{p.weight(),
                                       {p.sampled().begin(), p.sampled().end()},
                                       {p.mean().begin(), p.mean().end()},
                                       {p.covariance().begin(), p.covariance().end()}});
  }
  out.particles = HeaviestParticles(std::move(particles), particle_cap);
  return out;
}

ViewerScenario ScenarioFromSession(const rbplan::v1::Session& session) {
  return SceneFromConfig(session.config());
}

std::string FilterName(const rbplan::v1::SessionConfig& config) {
  return config.filter().kind() == rbplan::v1::FILTER_KIND_SIRPF ? "sirpf" : "rbpf";
}

std::string PlannerName(const rbplan::v1::SessionConfig& config) {
  switch (config.planner().algorithm()) {
    case rbplan::v1::PLANNER_ALGORITHM_RB_POMCPOW:
      return "rb-pomcpow";
    case rbplan::v1::PLANNER_ALGORITHM_POMCPOW:
      return "pomcpow";
    case rbplan::v1::PLANNER_ALGORITHM_POMCPOW_RB_SAMPLED:
      return "pomcpow-rb-sampled";
    case rbplan::v1::PLANNER_ALGORITHM_RB_POMCP:
      return "rb-pomcp";
    case rbplan::v1::PLANNER_ALGORITHM_POMCP:
      return "pomcp";
    default:
      return FilterName(config) == "sirpf" ? "pomcpow" : "rb-pomcpow";
  }
}

}  // namespace rbplan::viewer
