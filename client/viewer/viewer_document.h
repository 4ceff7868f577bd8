#ifndef RBPLAN_CLIENT_VIEWER_VIEWER_DOCUMENT_H_
#define RBPLAN_CLIENT_VIEWER_VIEWER_DOCUMENT_H_

// What the episode viewer (docs/VIEWER.md) shows, as plain data: episodes of
// frames (true state, belief, the plan made from that belief, its trees),
// written as JSON into one self-contained HTML page (viewer_page.h).
//
// It lives in client/ because both the simulator programs (sim/, which may
// depend on the client) and the rbplan CLI (which may not depend on sim/)
// write it. The structs say nothing of where the numbers came from: the
// simulator fills them from the server's answers, rbplan-episode from the
// in-process agent, the CLI from one Plan call.

#include <array>
#include <cstdint>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <vector>

namespace rbplan::viewer {

// Every particle is drawn up to this many; beyond it the heaviest are drawn
// and the page says how many of how many (a few hundred SVG ellipses keep
// the page responsive; the mean and covariance still cover every particle).
inline constexpr int kDefaultParticleCap = 300;

struct ViewerDisc {
  double x = 0.0;
  double y = 0.0;
  double radius = 0.0;
};

// One landmark of a search-and-rescue map as the scenario gives it: the
// prior over its position (mean, covariance row-major 2 × 2) and the prior
// probability that it holds a victim.
struct ViewerLandmarkPrior {
  double x = 0.0;
  double y = 0.0;
  std::array<double, 4> covariance = {1.0, 0.0, 0.0, 1.0};
  double victim_probability = 0.5;
};

// What the page draws of a search-and-rescue world besides its landmarks'
// truth (ViewerFrame::true_landmarks): the sensors' reach around the robot
// (NaN: not known) and the priors.
struct ViewerSearchRescue {
  double sensing_range = std::numeric_limits<double>::quiet_NaN();
  double scan_radius = std::numeric_limits<double>::quiet_NaN();
  std::vector<ViewerLandmarkPrior> landmarks;
};

// The state of a model without a scene of its own (a plug-in model,
// docs/MODELS.md), for the page's generic view (docs/VIEWER.md, Models
// without a scene): its components in the state's order (Session.belief's),
// the first `sampled_dim` of them the sampled part s^π, the rest the
// analytic part s^α (a plug-in numbers them so).
struct ViewerStateLayout {
  // The model's name (SessionConfig.named.model); empty when not known.
  std::string model;
  // One per component; empty: not known, and the document names them s0,
  // s1, ... (the wire does not carry a plug-in's component names).
  std::vector<std::string> names;
  // -1: not known, and the document takes it from the particles (an RBPF
  // particle's `sampled` length; a SIR particle samples every component).
  int sampled_dim = -1;
};

// The map under the belief, as a model's scene gives it
// (client/viewer/viewer_scene.h): the localization model's landmarks, goal
// and obstacles; search and rescue's sensors and priors; empty (no goal,
// no model) for a model that draws none.
struct ViewerScenario {
  // The scene's model ("localization", "search_rescue"), by which the page
  // chooses what to draw and how to read the particles; empty for a model
  // without a scene, which the page shows in its generic view.
  std::string model;
  std::vector<std::array<double, 2>> landmarks;
  std::optional<ViewerDisc> goal;
  std::vector<ViewerDisc> obstacles;
  std::optional<ViewerSearchRescue> search_rescue;
  // Models without a scene: what is known of their state (the rest is
  // taken from the episode when the document is written, CompleteLayout).
  // Never written for a model with a scene.
  std::optional<ViewerStateLayout> state;
  int max_steps = 0;
};

// A mapped landmark's truth (models that map landmarks): its position,
// whether it holds a victim, whether a scan has reported on it.
struct ViewerTrueLandmark {
  double x = 0.0;
  double y = 0.0;
  bool victim = false;
  bool visited = false;
};

// What the belief says of a mapped landmark (BeliefSummary.landmarks): the
// particles' merged Gaussian (covariance row-major 2 × 2), the probability
// that it holds a victim, and whether a scan has reported on it.
struct ViewerLandmarkBelief {
  double x = 0.0;
  double y = 0.0;
  std::array<double, 4> covariance = {};
  double victim_probability = 0.0;
  bool visited = false;
};

// GetBelief's particle (Particle), as the model lays it out. Localization:
// RBPF `sampled` is θ and (`mean`, `covariance`) the position Gaussian (2,
// 2×2 row-major); SIRPF `sampled` is (ξ, η, θ) and the Gaussian is empty.
// Search and rescue (docs/SEARCH_AND_RESCUE.md, The wire): FastSLAM
// `sampled` is the pose (x, y, θ), `mean` (μ_1, …, μ_N, p_1, …, p_N) and
// `covariance` Σ_1, …, Σ_N (each 2 × 2 row-major); SIR `sampled` is the full
// state (x, y, θ, l_1, …, l_N, e_1, …, e_N). A plug-in model
// (docs/MODELS.md): RBPF `sampled` is s^π and the Gaussian is over s^α
// (row-major); SIR `sampled` is the full state, s^π then s^α.
struct ViewerParticle {
  double weight = 0.0;
  std::vector<double> sampled;
  std::vector<double> mean;
  std::vector<double> covariance;
};

struct ViewerBelief {
  std::string filter;  // "rbpf", "sirpf"
  // Over the pose (ξ, η, θ), the state's first three components (every
  // built-in model's state starts with the pose): the mean and the
  // covariance's 3 × 3 block; θ's entries circular, as the server's. A
  // state of fewer components leaves the rest NaN.
  std::array<double, 3> mean = {0.0, 0.0, 0.0};
  std::array<double, 9> covariance = {};
  // Over the whole state (BeliefSummary.mean and the covariance's
  // diagonal), in the state's order. Written only for a model without a
  // scene (the generic view's mean ± 2σ per component).
  std::vector<double> state_mean;
  std::vector<double> state_variance;
  // Models that map landmarks: one per landmark, in the scenario's order.
  std::vector<ViewerLandmarkBelief> landmarks;
  double ess = std::numeric_limits<double>::quiet_NaN();
  // Particles in the belief; `particles` holds the heaviest of them, at most
  // the document's particle cap.
  int total_particles = 0;
  std::vector<ViewerParticle> particles;
};

struct ViewerActionStatistics {
  int action = 0;
  std::string name;
  int64_t visits = 0;
  double q = 0.0;
};

// What a tree node's particles believe (PlanTreeBelief), over (ξ, η, θ):
// the mean (θ circular), the covariance row-major (θ's entries with wrapped
// deviations), θ's circular standard deviation and the weights' normalized
// ESS.
struct ViewerTreeBelief {
  std::array<double, 3> mean = {0.0, 0.0, 0.0};
  std::array<double, 9> covariance = {};
  double heading_stddev = std::numeric_limits<double>::quiet_NaN();
  double ess = std::numeric_limits<double>::quiet_NaN();
};

// A node's belief from a PlanTreeBelief's numbers: none unless there are 3
// mean values and 9 covariance values (the localization state the page
// draws), so that a summary of another shape is left out rather than
// misdrawn. `heading_stddev`: NaN when the summary had no angle.
std::optional<ViewerTreeBelief> TreeBeliefFromSummary(const std::vector<double>& mean,
                                                      const std::vector<double>& covariance,
                                                      double heading_stddev, double ess);

// One node of a search tree as the server flattens it (PlanTree): children
// by index into ViewerTree::nodes, nodes[0] the root.
struct ViewerTreeNode {
  bool belief = true;  // belief node h (else action node ha)
  int depth = 0;
  int action = -1;
  std::string action_name;  // action nodes
  int64_t visits = 0;       // N(h) or N(ha)
  double q = 0.0;           // action nodes: Q(ha)
  int64_t observation_count = 0;  // belief nodes under an action: M(hao)
  int particles = 0;              // belief nodes: |B(hao)|
  // Belief nodes under an action: the observation the search branched on
  // (ρ₁, φ₁, ρ₂, φ₂, …: range and bearing to each landmark), and what the
  // node's particles believe (the POMCPOW family only).
  std::vector<double> observation;
  std::optional<ViewerTreeBelief> node_belief;
  std::vector<int> children;
};
struct ViewerTree {
  std::vector<ViewerTreeNode> nodes;
};

struct ViewerPlan {
  int action = 0;
  std::string action_name;
  double q = 0.0;
  int64_t visits = 0;
  int64_t iterations = 0;
  double plan_ms = 0.0;
  // The call's round trip seen by the client; NaN when there was no call
  // (in process).
  double call_ms = std::numeric_limits<double>::quiet_NaN();
  int64_t tree_nodes = 0;
  int max_depth_reached = 0;
  std::string stop_reason;  // "iterations", "deadline", "cancelled"
  std::vector<ViewerActionStatistics> actions;
  // The depth the trees were asked to (-1: not asked), and one tree per
  // planning thread.
  int tree_depth = -1;
  std::vector<ViewerTree> trees;
};

// Frame k: the world after k steps, the belief after k updates, and the
// plan made from that belief (the action of step k + 1; none on the last
// frame).
struct ViewerFrame {
  int step = 0;
  // The true state in the model's state order (the localization and
  // search-and-rescue pages draw its first three, the pose); none when
  // the page's program does not know the world (the rbplan CLI).
  std::optional<std::vector<double>> true_state;
  // Frames after the first: the action of step k and its reward.
  std::string action_taken;
  double reward = 0.0;
  // "applied", "replayed", "unconfirmed" (the belief is then unknown).
  std::string update = "applied";
  // Models that map landmarks: their truth after the step, in the
  // scenario's order; empty for other models.
  std::vector<ViewerTrueLandmark> true_landmarks;
  std::optional<ViewerBelief> belief;
  std::optional<ViewerPlan> plan;
};

struct ViewerEpisode {
  std::string label;
  int episode = 0;
  uint64_t world_seed = 0;
  uint64_t session_seed = 0;
  std::string session;
  std::string filter;
  std::string planner;
  ViewerScenario scenario;
  std::string outcome;  // "goal", "obstacle", "step_limit", "running"
  int steps = 0;
  double discounted_return = 0.0;
  double undiscounted_return = 0.0;
  double upper_bound = std::numeric_limits<double>::quiet_NaN();
  // Empty, or why the episode failed.
  std::string status;
  std::vector<ViewerFrame> frames;
};

struct ViewerDocument {
  std::string title = "rbplan episode viewer";
  std::string generator;  // "rbplan-sim", "rbplan-episode", "rbplan plan"
  int particle_cap = kDefaultParticleCap;
  std::vector<ViewerEpisode> episodes;
};

// A true state for ViewerFrame::true_state from any container of numbers
// (a record's std::array pose, a world's std::vector state).
template <typename Container>
std::vector<double> StateVector(const Container& state) {
  return std::vector<double>(std::begin(state), std::end(state));
}

// The state layout the page's generic view is drawn by, for an episode of
// a model without a scene: the scenario's, with what it leaves unknown
// taken from the episode — the state's length from the first belief's
// state_mean (else the first true state, else the scenario's names),
// sampled_dim from the first particle (an RBPF's `sampled` length, when it
// has a Gaussian; else every component). The names are cut to the length,
// or padded with s<i> (i the component's index).
ViewerStateLayout CompleteLayout(const ViewerEpisode& episode);

// Keeps the `cap` heaviest particles (ties: the earlier first), in their
// original order. A cap < 1 keeps none.
std::vector<ViewerParticle> HeaviestParticles(std::vector<ViewerParticle> particles, int cap);

// The document as JSON (format "rbplan-viewer/1"; docs/VIEWER.md). NaN and
// infinities become null; 64-bit integers are numbers (every count here is
// far below 2^53).
std::string ViewerJson(const ViewerDocument& document);

}  // namespace rbplan::viewer

#endif  // RBPLAN_CLIENT_VIEWER_VIEWER_DOCUMENT_H_
