// The viewer's JSON and page (client/viewer/) without a browser: escaping
// that keeps the data inside its <script> element, NaN as null, the
// particle cap, a tree node's observation and belief from the wire to the
// JSON, and the compiled-in template with its data in place.
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "client/viewer/viewer_document.h"
#include "client/viewer/viewer_page.h"
#include "client/viewer/viewer_proto.h"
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
