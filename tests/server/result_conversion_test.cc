// What the core's plan becomes on the wire (wire/result_conversion.h): a
// returned tree's nodes keep their counts, and a belief node's observation
// and belief summary (PlanTreeNode.observation, .belief) arrive value for
// value; nodes without them send none.

#include "wire/result_conversion.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <vector>

#include "tests/server/fake_agent.h"

namespace rbplan::server {
namespace {

TEST(ResultConversionTest, TreeNodesCarryTheirObservationAndBelief) {
  PlanResult result;
  result.iterations = 3;
  result.actions.push_back({1, 3, 0.5});
  result.best_action = 1;
  PlanTree tree;
  PlanTreeNode root;
  root.visits = 3;
  root.children = {1};
  PlanTreeNode action;
  action.kind = PlanTreeNode::Kind::kAction;
  action.action = 1;
  action.visits = 3;
  action.q = 0.5;
  action.children = {2, 3};
  PlanTreeNode with_belief;
  with_belief.depth = 1;
  with_belief.visits = 2;
  with_belief.observation_count = 1;
  with_belief.particles = 2;
  with_belief.observation = {4.5, -0.25};
  PlanTreeBelief belief;
  belief.mean = {1.0, -2.0, 3.1};
  belief.covariance = {0.5, 0.1, 0.0, 0.1, 0.25, 0.0, 0.0, 0.0, 0.01};
  belief.angles.push_back({2, 3.1, 0.995, std::numeric_limits<double>::infinity()});
  belief.normalized_ess = 0.8;
  with_belief.belief = belief;
  PlanTreeNode keyed;  // a POMCP node: an observation, no particles
  keyed.depth = 1;
  keyed.observation = {5.0, 0.0};
  tree.nodes = {root, action, with_belief, keyed};
  result.trees.push_back(tree);

  AgentConfig config;
  const testing::FakeAgent agent(config, std::make_shared<testing::FakeAgentHooks>());
  const v1::PlanResponse response = PlanResponseFromResult(result, agent, PlanRunInfo());
  ASSERT_EQ(response.statistics().trees_size(), 1);
  const v1::PlanTree& wire = response.statistics().trees(0);
  ASSERT_EQ(wire.nodes_size(), 4);
  for (const int i : {0, 1}) {
    EXPECT_EQ(wire.nodes(i).observation_size(), 0) << i;
    EXPECT_FALSE(wire.nodes(i).has_belief()) << i;
  }
  const v1::PlanTreeNode& node = wire.nodes(2);
  EXPECT_EQ(node.particles(), 2);
  ASSERT_EQ(node.observation_size(), 2);
  EXPECT_EQ(node.observation(0), 4.5);
  EXPECT_EQ(node.observation(1), -0.25);
  ASSERT_TRUE(node.has_belief());
  ASSERT_EQ(node.belief().mean_size(), 3);
  EXPECT_EQ(node.belief().mean(2), 3.1);
  ASSERT_EQ(node.belief().covariance_size(), 9);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(node.belief().covariance(i), belief.covariance[i]) << i;
  ASSERT_EQ(node.belief().angles_size(), 1);
  EXPECT_EQ(node.belief().angles(0).component(), 2);
  EXPECT_EQ(node.belief().angles(0).circular_mean(), 3.1);
  EXPECT_EQ(node.belief().angles(0).mean_resultant_length(), 0.995);
  EXPECT_TRUE(std::isinf(node.belief().angles(0).circular_stddev()));
  EXPECT_EQ(node.belief().normalized_ess(), 0.8);
  ASSERT_EQ(wire.nodes(3).observation_size(), 2);
  EXPECT_EQ(wire.nodes(3).observation(0), 5.0);
  EXPECT_FALSE(wire.nodes(3).has_belief());
}

}  // namespace
}  // namespace rbplan::server
