// The viewer's JSON and page (client/viewer/) without a browser: escaping
// that keeps the data inside its <script> element, NaN as null, the
// particle cap, a tree node's observation and belief from the wire to the
// JSON, the generic document of a model without a scene, and the
// compiled-in template with its data in place.
#include <array>
#include <cmath>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "client/viewer/viewer_document.h"
#include "client/viewer/viewer_page.h"
#include "client/viewer/viewer_proto.h"
#include "client/viewer/viewer_scene.h"
#include "gtest/gtest.h"

namespace rbplan::viewer {
namespace {

TEST(ViewerJsonTest, EscapesWhatCouldEndTheScriptElement) {
  ViewerDocument document;
  document.title = "a </script><b> & \"quoted\"\n";
  const std::string json = ViewerJson(document);
  EXPECT_EQ(json.find("</script>"), std::string::npos) << json;
  EXPECT_EQ(json.find('<'), std::string::npos) << json;
  EXPECT_NE(json.find("\\u003c/script\\u003e\\u003cb\\u003e \\u0026 \\\"quoted\\\"\\n"),
            std::string::npos)
      << json;
}

TEST(ViewerJsonTest, NonFiniteNumbersAreNull) {
  ViewerDocument document;
  ViewerEpisode episode;
  ViewerFrame frame;
  ViewerBelief belief;
  belief.ess = std::numeric_limits<double>::quiet_NaN();
  belief.mean = {1.5, -2.25, std::numeric_limits<double>::infinity()};
  frame.belief = belief;
  episode.frames.push_back(frame);
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"mean\":[1.5,-2.25,null]"), std::string::npos) << json;
  EXPECT_NE(json.find("\"ess\":null"), std::string::npos) << json;
  EXPECT_EQ(json.find("nan"), std::string::npos) << json;
  EXPECT_EQ(json.find("inf"), std::string::npos) << json;
}

TEST(ViewerJsonTest, FrameWithoutBeliefOrPlan) {
  ViewerDocument document;
  ViewerEpisode episode;
  episode.frames.emplace_back();
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"true_state\":null"), std::string::npos) << json;
  EXPECT_NE(json.find("\"belief\":null,\"plan\":null"), std::string::npos) << json;
}

// A tree's belief node from the wire: its observation and belief summary
// reach the page's JSON; the heading's deviation is the θ angle's (component
// 2), and a summary of another shape than (ξ, η, θ) is left out.
TEST(ViewerTreeTest, BeliefNodesCarryTheirObservationAndBelief) {
  rbplan::v1::PlanResponse plan;
  rbplan::v1::PlanTree* tree = plan.mutable_statistics()->add_trees();
  rbplan::v1::PlanTreeNode* root = tree->add_nodes();
  root->set_kind(rbplan::v1::PLAN_TREE_NODE_KIND_BELIEF);
  root->add_children(1);
  rbplan::v1::PlanTreeNode* action = tree->add_nodes();
  action->set_kind(rbplan::v1::PLAN_TREE_NODE_KIND_ACTION);
  action->add_children(2);
  action->add_children(3);
  rbplan::v1::PlanTreeNode* node = tree->add_nodes();
  node->set_kind(rbplan::v1::PLAN_TREE_NODE_KIND_BELIEF);
  node->set_depth(1);
  for (double v : {5.25, -0.5, 7.0, 1.25}) node->add_observation(v);
  rbplan::v1::PlanTreeBelief* belief = node->mutable_belief();
  for (double v : {1.5, -2.0, 3.0}) belief->add_mean(v);
  for (double v : {0.25, 0.01, 0.0, 0.01, 0.5, 0.0, 0.0, 0.0, 0.04}) belief->add_covariance(v);
  rbplan::v1::AngleSummary* angle = belief->add_angles();
  angle->set_component(2);
  angle->set_circular_stddev(0.125);
  belief->set_normalized_ess(0.75);
  rbplan::v1::PlanTreeNode* odd = tree->add_nodes();
  odd->set_kind(rbplan::v1::PLAN_TREE_NODE_KIND_BELIEF);
  odd->set_depth(1);
  odd->mutable_belief()->add_mean(1.0);  // one value: not a localization state
  odd->mutable_belief()->add_covariance(1.0);

  const ViewerPlan view = PlanFromProto(plan, 1.0, 1);
  ASSERT_EQ(view.trees.size(), 1u);
  ASSERT_EQ(view.trees[0].nodes.size(), 4u);
  const ViewerTreeNode& shown = view.trees[0].nodes[2];
  EXPECT_EQ(shown.observation, (std::vector<double>{5.25, -0.5, 7.0, 1.25}));
  ASSERT_TRUE(shown.node_belief.has_value());
  EXPECT_EQ(shown.node_belief->mean, (std::array<double, 3>{1.5, -2.0, 3.0}));
  EXPECT_EQ(shown.node_belief->covariance[4], 0.5);
  EXPECT_EQ(shown.node_belief->heading_stddev, 0.125);
  EXPECT_EQ(shown.node_belief->ess, 0.75);
  EXPECT_FALSE(view.trees[0].nodes[3].node_belief.has_value());
  EXPECT_FALSE(view.trees[0].nodes[0].node_belief.has_value());
  EXPECT_TRUE(view.trees[0].nodes[0].observation.empty());

  ViewerDocument document;
  ViewerEpisode episode;
  ViewerFrame frame;
  frame.plan = view;
  episode.frames.push_back(frame);
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"observation\":[5.25,-0.5,7,1.25],\"belief\":{\"mean\":[1.5,-2,3],"
                      "\"covariance\":[0.25,0.01,0,0.01,0.5,0,0,0,0.04],\"heading_sd\":0.125,"
                      "\"ess\":0.75}"),
            std::string::npos)
      << json;
  // The root and the odd node: neither an observation nor a belief key.
  EXPECT_EQ(json.find("\"observation\""), json.rfind("\"observation\"")) << json;
}

TEST(ViewerTreeTest, TreeBeliefNeedsTheLocalizationStatesShape) {
  EXPECT_TRUE(TreeBeliefFromSummary({1, 2, 3}, std::vector<double>(9, 0.0), 0.1, 1.0).has_value());
  EXPECT_FALSE(TreeBeliefFromSummary({1, 2}, std::vector<double>(9, 0.0), 0.1, 1.0).has_value());
  EXPECT_FALSE(TreeBeliefFromSummary({1, 2, 3}, std::vector<double>(4, 0.0), 0.1, 1.0).has_value());
  EXPECT_FALSE(TreeBeliefFromSummary({}, {}, 0.1, 1.0).has_value());
}

TEST(HeaviestParticlesTest, KeepsTheHeaviestInTheirOrder) {
  std::vector<ViewerParticle> particles;
  for (double w : {0.1, 0.4, 0.05, 0.3, 0.15}) particles.push_back(ViewerParticle{w, {w}, {}, {}});
  const std::vector<ViewerParticle> kept = HeaviestParticles(particles, 3);
  ASSERT_EQ(kept.size(), 3u);
  EXPECT_DOUBLE_EQ(kept[0].weight, 0.4);
  EXPECT_DOUBLE_EQ(kept[1].weight, 0.3);
  EXPECT_DOUBLE_EQ(kept[2].weight, 0.15);
  EXPECT_EQ(HeaviestParticles(particles, 10).size(), 5u);
  EXPECT_TRUE(HeaviestParticles(particles, 0).empty());
}

// A search-and-rescue session's config as the server reports it: three
// landmarks, one of them without a covariance or a victim probability (the
// contract's defaults, I and 0.5), sensors that are not the defaults.
rbplan::v1::SessionConfig SearchRescueConfig() {
  rbplan::v1::SessionConfig config;
  rbplan::v1::SearchRescueScenario* sar = config.mutable_search_rescue();
  const double means[3][2] = {{3.5, 1.25}, {-2.0, 4.0}, {7.0, -1.5}};
  for (int n = 0; n < 3; ++n) {
    rbplan::v1::SearchRescueLandmark* landmark = sar->add_landmarks();
    landmark->mutable_mean()->set_x(means[n][0]);
    landmark->mutable_mean()->set_y(means[n][1]);
    if (n < 2) {
      landmark->mutable_covariance()->set_xx(0.25 * (n + 1));
      landmark->mutable_covariance()->set_xy(0.05 * (n + 1));
      landmark->mutable_covariance()->set_yy(0.5 * (n + 1));
      landmark->set_victim_probability(0.2 + 0.3 * n);
    }
  }
  sar->set_sensing_range(5.5);
  sar->set_scan_radius(1.75);
  sar->set_max_steps(77);
  return config;
}

TEST(SearchRescueSceneTest, TheSceneIsTheConfigs) {
  const rbplan::v1::SessionConfig config = SearchRescueConfig();
  const rbplan::v1::SearchRescueScenario& sar = config.search_rescue();
  const ViewerScenario scene = SceneFromConfig(config);
  EXPECT_EQ(scene.model, "search_rescue");
  // Nothing of the localization map: the page draws no goal, no obstacles.
  EXPECT_FALSE(scene.goal.has_value());
  EXPECT_TRUE(scene.obstacles.empty());
  EXPECT_TRUE(scene.landmarks.empty());
  EXPECT_EQ(scene.max_steps, sar.max_steps());
  ASSERT_TRUE(scene.search_rescue.has_value());
  EXPECT_EQ(scene.search_rescue->sensing_range, sar.sensing_range());
  EXPECT_EQ(scene.search_rescue->scan_radius, sar.scan_radius());
  ASSERT_EQ(scene.search_rescue->landmarks.size(), static_cast<size_t>(sar.landmarks_size()));
  for (int n = 0; n < sar.landmarks_size(); ++n) {
    SCOPED_TRACE(n);
    const rbplan::v1::SearchRescueLandmark& in = sar.landmarks(n);
    const ViewerLandmarkPrior& out = scene.search_rescue->landmarks[n];
    EXPECT_EQ(out.x, in.mean().x());
    EXPECT_EQ(out.y, in.mean().y());
    if (in.has_covariance()) {
      EXPECT_EQ(out.covariance,
                (std::array<double, 4>{in.covariance().xx(), in.covariance().xy(),
                                       in.covariance().xy(), in.covariance().yy()}));
      EXPECT_EQ(out.victim_probability, in.victim_probability());
    } else {
      // scenario.proto: "Unset: I", "Unset: 0.5".
      EXPECT_EQ(out.covariance, (std::array<double, 4>{1.0, 0.0, 0.0, 1.0}));
      EXPECT_EQ(out.victim_probability, 0.5);
    }
  }
  // The JSON the page reads: the model, and the sensors' numbers.
  ViewerDocument document;
  ViewerEpisode episode;
  episode.scenario = scene;
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"model\":\"search_rescue\""), std::string::npos) << json;
  EXPECT_NE(json.find("\"sensing_range\":5.5,\"scan_radius\":1.75"), std::string::npos) << json;
  EXPECT_NE(json.find("{\"x\":-2,\"y\":4,\"covariance\":[0.5,0.1,0.1,1],"
                      "\"victim_probability\":0.5}"),
            std::string::npos)
      << json;
}

TEST(SearchRescueSceneTest, UnsetSensorsAreUnknownNotGuessed) {
  rbplan::v1::SessionConfig config;
  config.mutable_search_rescue();
  const ViewerScenario scene = SceneFromConfig(config);
  ASSERT_TRUE(scene.search_rescue.has_value());
  EXPECT_TRUE(std::isnan(scene.search_rescue->sensing_range));
  EXPECT_TRUE(std::isnan(scene.search_rescue->scan_radius));
  ViewerDocument document;
  ViewerEpisode episode;
  episode.scenario = scene;
  document.episodes.push_back(episode);
  EXPECT_NE(ViewerJson(document).find("\"sensing_range\":null,\"scan_radius\":null"),
            std::string::npos);
}

// GetBelief of a search-and-rescue session with N = 2: the state is
// (x, y, θ, l_1x, l_1y, l_2x, l_2y, e_1, e_2), 9 wide. The pose's mean and
// its 3 × 3 block of the 9 × 9 covariance, and the landmarks' summaries.
TEST(SearchRescueBeliefTest, PoseBlockAndLandmarks) {
  constexpr int kDim = 9;
  rbplan::v1::Belief belief;
  belief.set_filter(rbplan::v1::FILTER_KIND_RBPF);
  rbplan::v1::BeliefSummary* summary = belief.mutable_summary();
  for (int i = 0; i < kDim; ++i) summary->add_mean(0.5 * i + 0.25);
  // Entry (r, c) is 100 r + c, so that a misplaced block shows.
  for (int r = 0; r < kDim; ++r) {
    for (int c = 0; c < kDim; ++c) summary->add_covariance(100.0 * r + c);
  }
  for (int n = 0; n < 2; ++n) {
    rbplan::v1::LandmarkSummary* landmark = summary->add_landmarks();
    landmark->set_x(summary->mean(3 + 2 * n));
    landmark->set_y(summary->mean(4 + 2 * n));
    for (double v : {0.3 + n, 0.01, 0.01, 0.4 + n}) landmark->add_covariance(v);
    landmark->set_victim_probability(0.125 + 0.5 * n);
    landmark->set_visited(n == 1);
  }
  rbplan::v1::Particle* particle = belief.add_particles();
  particle->set_weight(1.0);
  for (double v : {1.0, 2.0, 0.5}) particle->add_sampled(v);
  for (int i = 0; i < 6; ++i) particle->add_mean(i);
  for (int i = 0; i < 8; ++i) particle->add_covariance(i);

  const ViewerBelief view = BeliefFromProto(belief, 10);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(view.mean[i], summary->mean(i));
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) EXPECT_EQ(view.covariance[3 * r + c], 100.0 * r + c) << r << c;
  }
  ASSERT_EQ(view.landmarks.size(), 2u);
  for (int n = 0; n < 2; ++n) {
    SCOPED_TRACE(n);
    const rbplan::v1::LandmarkSummary& in = summary->landmarks(n);
    EXPECT_EQ(view.landmarks[n].x, in.x());
    EXPECT_EQ(view.landmarks[n].y, in.y());
    for (int i = 0; i < 4; ++i) EXPECT_EQ(view.landmarks[n].covariance[i], in.covariance(i));
    EXPECT_EQ(view.landmarks[n].victim_probability, in.victim_probability());
    EXPECT_EQ(view.landmarks[n].visited, in.visited());
  }
  // The particle as the wire laid it out: the page reads it by the model.
  ASSERT_EQ(view.particles.size(), 1u);
  EXPECT_EQ(view.particles[0].sampled.size(), 3u);
  EXPECT_EQ(view.particles[0].mean.size(), 6u);
  EXPECT_EQ(view.particles[0].covariance.size(), 8u);

  ViewerDocument document;
  ViewerEpisode episode;
  ViewerFrame frame;
  frame.belief = view;
  frame.true_landmarks = {{3.0, 4.0, true, false}, {-1.0, 2.5, false, true}};
  episode.frames.push_back(frame);
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"true_landmarks\":[{\"x\":3,\"y\":4,\"victim\":true,\"visited\":false},"
                      "{\"x\":-1,\"y\":2.5,\"victim\":false,\"visited\":true}]"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"landmarks\":[{\"x\":1.75,\"y\":2.25,\"covariance\":[0.3,0.01,0.01,0.4],"
                      "\"victim_probability\":0.125,\"visited\":false}"),
            std::string::npos)
      << json;
}

// A localization document has none of the landmark keys: what its page
// draws is what it was.
TEST(SearchRescueBeliefTest, LocalizationDocumentsHaveNoLandmarkKeys) {
  rbplan::v1::SessionConfig config;
  config.mutable_localization()->set_max_steps(12);
  ViewerDocument document;
  ViewerEpisode episode;
  episode.scenario = SceneFromConfig(config);
  EXPECT_EQ(episode.scenario.model, "localization");
  EXPECT_FALSE(episode.scenario.search_rescue.has_value());
  ViewerFrame frame;
  frame.belief = ViewerBelief{};
  episode.frames.push_back(frame);
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_EQ(json.find("search_rescue"), std::string::npos) << json;
  EXPECT_EQ(json.find("true_landmarks"), std::string::npos) << json;
  EXPECT_EQ(json.find("victim"), std::string::npos) << json;
}

// A model without a scene (a plug-in's, served by name): a synthetic
// episode of a 1 + 3 state (s^π one component, s^α three: light-dark at
// d = 4), its beliefs from the wire. The document carries the whole true
// state, the state's layout and each belief's whole-state mean and
// variances; the particles keep the wire's layout.
rbplan::v1::Belief GenericBelief(double shift) {
  constexpr int kDim = 4;
  rbplan::v1::Belief belief;
  belief.set_filter(rbplan::v1::FILTER_KIND_RBPF);
  rbplan::v1::BeliefSummary* summary = belief.mutable_summary();
  summary->set_normalized_ess(0.5);
  for (int i = 0; i < kDim; ++i) summary->add_mean(shift + i);
  // Entry (r, c) is 10 r + c + 1: the diagonal 1, 12, 23, 34.
  for (int r = 0; r < kDim; ++r) {
    for (int c = 0; c < kDim; ++c) summary->add_covariance(10.0 * r + c + 1);
  }
  for (int n = 0; n < 2; ++n) {
    rbplan::v1::Particle* particle = belief.add_particles();
    particle->set_weight(n == 0 ? 0.25 : 0.75);
    particle->add_sampled(shift + 0.5 * n);
    for (int i = 0; i < 3; ++i) particle->add_mean(shift + 1 + i + 0.25 * n);
    for (int i = 0; i < 9; ++i) particle->add_covariance(i % 4 == 0 ? 0.5 : 0.0);
  }
  return belief;
}

ViewerEpisode GenericEpisode() {
  rbplan::v1::SessionConfig config;
  config.mutable_named()->set_model("light-dark");
  ViewerEpisode episode;
  episode.scenario = SceneFromConfig(config);
  for (int k = 0; k < 3; ++k) {
    ViewerFrame frame;
    frame.step = k;
    frame.true_state = std::vector<double>{k + 0.5, -1.0 * k, 2.0, 3.25};
    frame.belief = BeliefFromProto(GenericBelief(k), 10);
    episode.frames.push_back(frame);
  }
  return episode;
}

TEST(GenericDocumentTest, ANamedModelHasNoSceneAndTheWholeState) {
  const ViewerEpisode episode = GenericEpisode();
  EXPECT_EQ(episode.scenario.model, "");
  ASSERT_TRUE(episode.scenario.state.has_value());
  EXPECT_EQ(episode.scenario.state->model, "light-dark");
  EXPECT_TRUE(episode.scenario.state->names.empty());
  const ViewerBelief& belief = *episode.frames[1].belief;
  EXPECT_EQ(belief.state_mean, (std::vector<double>{1, 2, 3, 4}));
  EXPECT_EQ(belief.state_variance, (std::vector<double>{1, 12, 23, 34}));
  // The pose fields keep their meaning: the first three components.
  EXPECT_EQ(belief.mean, (std::array<double, 3>{1, 2, 3}));
  EXPECT_EQ(belief.covariance[4], 12.0);

  const ViewerStateLayout layout = CompleteLayout(episode);
  EXPECT_EQ(layout.names, (std::vector<std::string>{"s0", "s1", "s2", "s3"}));
  EXPECT_EQ(layout.sampled_dim, 1);  // the RBPF particle's `sampled`

  ViewerDocument document;
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"scenario\":{\"model\":\"\",\"landmarks\":[],\"obstacles\":[],"
                      "\"state\":{\"model\":\"light-dark\",\"names\":[\"s0\",\"s1\",\"s2\",\"s3\"],"
                      "\"sampled_dim\":1,\"analytic_dim\":3},\"max_steps\":0}"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"step\":2,\"true_state\":[2.5,-2,2,3.25],"), std::string::npos) << json;
  EXPECT_NE(json.find("\"mean\":[2,3,4],\"covariance\":[1,2,3,11,12,13,21,22,23],"
                      "\"state_mean\":[2,3,4,5],\"state_variance\":[1,12,23,34],\"ess\":0.5,"
                      "\"total_particles\":2,"),
            std::string::npos)
      << json;
  EXPECT_NE(json.find("\"particles\":[{\"w\":0.25,\"s\":[2],\"m\":[3,4,5],"
                      "\"c\":[0.5,0,0,0,0.5,0,0,0,0.5]},{\"w\":0.75,\"s\":[2.5],\"m\":[3.25,4.25,5.25],"),
            std::string::npos)
      << json;
}

TEST(GenericDocumentTest, TheLayoutTakesWhatItIsGivenAndFillsTheRest) {
  ViewerEpisode episode = GenericEpisode();
  // Names a builder knew (a plug-in's StateComponentName), fewer than the
  // components: the rest are named by index.
  episode.scenario.state->names = {"x1", "x2"};
  ViewerStateLayout layout = CompleteLayout(episode);
  EXPECT_EQ(layout.names, (std::vector<std::string>{"x1", "x2", "s2", "s3"}));
  episode.scenario.state->names = {"a", "b", "c", "d", "e"};
  EXPECT_EQ(CompleteLayout(episode).names, (std::vector<std::string>{"a", "b", "c", "d"}));
  episode.scenario.state->names.clear();
  episode.scenario.state->sampled_dim = 2;
  layout = CompleteLayout(episode);
  EXPECT_EQ(layout.names.size(), 4u);
  EXPECT_EQ(layout.sampled_dim, 2);
  // A SIR belief samples the whole state.
  episode.scenario.state = std::nullopt;
  for (ViewerFrame& frame : episode.frames) {
    for (ViewerParticle& p : frame.belief->particles) {
      p.sampled = {1, 2, 3, 4};
      p.mean.clear();
      p.covariance.clear();
    }
  }
  layout = CompleteLayout(episode);
  EXPECT_EQ(layout.model, "");
  EXPECT_EQ(layout.sampled_dim, 4);
  // No belief: the true state's length.
  for (ViewerFrame& frame : episode.frames) frame.belief = std::nullopt;
  episode.frames[1].true_state = std::vector<double>{1, 2};
  episode.frames[0].true_state = std::nullopt;
  layout = CompleteLayout(episode);
  EXPECT_EQ(layout.names, (std::vector<std::string>{"s0", "s1"}));
  EXPECT_EQ(layout.sampled_dim, 2);
}

// A state of one component: the pose fields hold it and NaN (null).
TEST(GenericDocumentTest, AStateShorterThanThePose) {
  rbplan::v1::Belief belief;
  belief.mutable_summary()->add_mean(1.5);
  belief.mutable_summary()->add_covariance(0.25);
  const ViewerBelief view = BeliefFromProto(belief, 10);
  EXPECT_EQ(view.mean[0], 1.5);
  EXPECT_TRUE(std::isnan(view.mean[1]));
  EXPECT_EQ(view.state_variance, (std::vector<double>{0.25}));
  ViewerDocument document;
  ViewerEpisode episode;
  ViewerFrame frame;
  frame.belief = view;
  episode.frames.push_back(frame);
  document.episodes.push_back(episode);
  const std::string json = ViewerJson(document);
  EXPECT_NE(json.find("\"mean\":[1.5,null,null],"), std::string::npos) << json;
  EXPECT_NE(json.find("\"state\":{\"model\":\"\",\"names\":[\"s0\"],\"sampled_dim\":1,"
                      "\"analytic_dim\":0}"),
            std::string::npos)
      << json;
}

// Documents of the models with a scene are what they were: no layout, no
// whole-state summaries, even for a belief that has them.
TEST(GenericDocumentTest, SceneDocumentsHaveNoGenericKeys) {
  for (const bool sar : {false, true}) {
    SCOPED_TRACE(sar);
    rbplan::v1::SessionConfig config;
    if (sar) {
      config = SearchRescueConfig();
    } else {
      config.mutable_localization()->set_max_steps(12);
    }
    ViewerDocument document;
    ViewerEpisode episode;
    episode.scenario = SceneFromConfig(config);
    ViewerFrame frame;
    frame.true_state = std::vector<double>{1, 2, 3};
    frame.belief = BeliefFromProto(GenericBelief(0), 10);
    episode.frames.push_back(frame);
    document.episodes.push_back(episode);
    const std::string json = ViewerJson(document);
    EXPECT_EQ(json.find("\"state\":"), std::string::npos) << json;
    EXPECT_EQ(json.find("state_mean"), std::string::npos) << json;
    EXPECT_EQ(json.find("state_variance"), std::string::npos) << json;
    EXPECT_NE(json.find("\"true_state\":[1,2,3],"), std::string::npos) << json;
  }
}

TEST(ViewerHtmlTest, TemplateCarriesTheData) {
  ViewerDocument document;
  document.title = "unique-title-1234";
  const std::string html = ViewerHtml(document);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  EXPECT_EQ(html.find("/*RBPLAN_VIEWER_DATA*/"), std::string::npos);
  EXPECT_NE(html.find("<script id=\"episode-data\" type=\"application/json\">{\"format\":"
                      "\"rbplan-viewer/1\",\"title\":\"unique-title-1234\""),
            std::string::npos);
  EXPECT_NE(html.find("</html>"), std::string::npos);
}

TEST(ViewerHtmlTest, WriteRefusesAnEmptyPathAndReportsAMissingDirectory) {
  EXPECT_FALSE(WriteViewerHtml(ViewerDocument{}, "").ok());
  EXPECT_FALSE(WriteViewerHtml(ViewerDocument{}, "/nonexistent-dir/x/page.html").ok());
}

}  // namespace
}  // namespace rbplan::viewer
