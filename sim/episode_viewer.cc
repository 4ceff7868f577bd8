#include "sim/episode_viewer.h"

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "client/viewer/models/localization/localization_scene.h"
#include "wire/models/localization/localization_codec.h"

namespace rbplan::sim {
namespace {

std::string StopReasonName(PlanStopReason reason) {
  switch (reason) {
    case PlanStopReason::kIterations:
      return "iterations";
    case PlanStopReason::kDeadline:
      return "deadline";
    case PlanStopReason::kCancelled:
      return "cancelled";
  }
  return "unspecified";
}

std::string ActionName(const PlanningAgent& agent, int action) {
  if (action >= 0 && action < agent.num_actions()) return agent.action(action).name;
  return "action " + std::to_string(action);
}

}  // namespace

viewer::ViewerScenario ViewerScenarioFromOptions(const LocalizationOptions& scenario) {
  // The viewer's localization scene reads the scenario as the wire carries
  // it: one drawing of the map, whether the session is in process or remote.
  return viewer::LocalizationScene(server::LocalizationToProto(scenario));
}

viewer::ViewerBelief ViewerBeliefFromAgent(const PlanningAgent& agent, int particle_cap) {
  viewer::ViewerBelief out;
  out.filter = FilterKindName(agent.config().filter);
  const BeliefSummary summary = agent.Summary();
  for (int i = 0; i < 3 && i < summary.mean.size(); ++i) out.mean[i] = summary.mean(i);
  for (int r = 0; r < 3 && r < summary.covariance.rows(); ++r) {
    for (int c = 0; c < 3 && c < summary.covariance.cols(); ++c) {
      out.covariance[3 * r + c] = summary.covariance(r, c);
    }
  }
  out.ess = summary.normalized_ess;
  std::vector<ParticleView> particles = agent.Particles();
  out.total_particles = static_cast<int>(particles.size());
  std::vector<viewer::ViewerParticle> views;
  views.reserve(particles.size());
  for (ParticleView& p : particles) {
    views.push_back(viewer::ViewerParticle{p.weight, std::move(p.sampled), std::move(p.mean),
                                           std::move(p.covariance)});
  }
  out.particles = viewer::HeaviestParticles(std::move(views), particle_cap);
  return out;
}

viewer::ViewerPlan ViewerPlanFromResult(const PlanResult& plan, const PlanningAgent& agent,
                                        int tree_depth) {
  viewer::ViewerPlan out;
  out.action = plan.best_action;
  out.action_name = ActionName(agent, plan.best_action);
  out.q = plan.best_q;
  out.visits = plan.best_visits;
  out.iterations = plan.iterations;
  out.plan_ms = static_cast<double>(plan.elapsed_nanos) * 1e-6;
  out.tree_nodes = plan.tree_nodes;
  out.max_depth_reached = plan.max_depth_reached;
  out.stop_reason = StopReasonName(plan.stop_reason);
  for (const ActionStatistics& a : plan.actions) {
    out.actions.push_back({a.action, ActionName(agent, a.action), a.visits, a.q});
  }
  out.tree_depth = tree_depth;
  for (const PlanTree& tree : plan.trees) {
    viewer::ViewerTree view;
    const int size = static_cast<int>(tree.nodes.size());
    for (const PlanTreeNode& node : tree.nodes) {
      viewer::ViewerTreeNode n;
      n.belief = node.kind == PlanTreeNode::Kind::kBelief;
      n.depth = node.depth;
      n.action = node.action;
      if (!n.belief) n.action_name = ActionName(agent, node.action);
      n.visits = node.visits;
      n.q = node.q;
      n.observation_count = node.observation_count;
      n.particles = node.particles;
      n.observation = node.observation;
      if (node.belief.has_value()) {
        double heading_stddev = std::numeric_limits<double>::quiet_NaN();
        for (const PlanTreeAngle& angle : node.belief->angles) {
          if (angle.component == 2) heading_stddev = angle.circular_stddev;  // θ
        }
        n.node_belief = viewer::TreeBeliefFromSummary(node.belief->mean, node.belief->covariance,
                                                      heading_stddev, node.belief->normalized_ess);
      }
      for (int child : node.children) {
        if (child > 0 && child < size) n.children.push_back(child);
      }
      view.nodes.push_back(std::move(n));
    }
    out.trees.push_back(std::move(view));
  }
  return out;
}

}  // namespace rbplan::sim
