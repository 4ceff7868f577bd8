// Sessions over the wire: the full life cycle, determinism against an
// in-process agent, the error table (each bad input gets its code and leaves
// the belief as it was) and retry-safe updates.

#include <google/protobuf/util/message_differencer.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "absl/strings/str_cat.h"
#include "core/agent/planning_agent.h"
#include "core/models/search_rescue/search_rescue_scenario.h"
#include "core/quadrature/rule_cache.h"
#include "core/version/version.h"
#include "tests/integration/service_test_util.h"
#include "tests/integration/test_world.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

using google::protobuf::util::MessageDifferencer;

class SessionLifecycleTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { server_.Start({"--max-particles=5000", "--metrics-port=-1"}); }
  static void TearDownTestSuite() { server_.Stop(); }
  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    client_ = std::make_unique<PlanningClient>(server_->Channel());
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
};

SuiteServer SessionLifecycleTest::server_;

TEST_F(SessionLifecycleTest, CreateUpdatePlanGetBeliefDelete) {
  const std::string name = client_->MustCreate(SmallConfig(3));
  ASSERT_FALSE(name.empty());

  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.step(), 0);
  EXPECT_EQ(session.actions_size(), 6);
  EXPECT_EQ(session.actions(0).name(), "forward");
  EXPECT_EQ(session.observation_dim(), 8);
  EXPECT_EQ(session.belief().mean_size(), 3);
  EXPECT_EQ(session.belief().covariance_size(), 9);
  EXPECT_EQ(session.config().filter().particles(), 64);
  EXPECT_EQ(session.config().seed(), 3u);

  TestWorld world(99);
  int action = 0;
  for (int step = 0; step < 3; ++step) {
    v1::UpdateBeliefResponse updated;
    const grpc::Status status = client_->Update(name, action, world.Step(action), step, &updated);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_EQ(updated.step(), step + 1);
    EXPECT_GT(updated.normalized_ess(), 0.0);
    EXPECT_TRUE(std::isfinite(updated.log_marginal_likelihood()));
    v1::PlanResponse planned;
    ASSERT_TRUE(client_->PlanIterations(name, 20, &planned).ok());
    EXPECT_EQ(planned.step(), step + 1);
    EXPECT_GE(planned.action(), 0);
    EXPECT_LT(planned.action(), 6);
    EXPECT_EQ(planned.action_parameters_size(), 2);
    EXPECT_EQ(planned.action_name(), session.actions(planned.action()).name());
    EXPECT_GT(planned.statistics().iterations(), 0);
    EXPECT_LE(planned.statistics().iterations(), 20);
    EXPECT_GT(planned.statistics().tree_nodes(), 0);
    EXPECT_FALSE(planned.statistics().actions().empty());
    action = planned.action();
  }

  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.step(), 3);

  const v1::Belief belief = client_->MustBelief(name);
  EXPECT_EQ(belief.name(), name + "/belief");
  EXPECT_EQ(belief.step(), 3);
  EXPECT_EQ(belief.filter(), v1::FILTER_KIND_RBPF);
  ASSERT_EQ(belief.particles_size(), 64);
  double total = 0.0;
  for (const v1::Particle& particle : belief.particles()) {
    EXPECT_EQ(particle.sampled_size(), 1);
    EXPECT_EQ(particle.mean_size(), 2);
    EXPECT_EQ(particle.covariance_size(), 4);
    total += particle.weight();
  }
  EXPECT_NEAR(total, 1.0, 1e-9);

  grpc::ClientContext context;
  SetTimeout(&context, kCallTimeout);
  v1::ListSessionsResponse listed;
  ASSERT_TRUE(client_->stub().ListSessions(&context, v1::ListSessionsRequest(), &listed).ok());
  bool found = false;
  for (const v1::Session& listed_session : listed.sessions()) {
    found = found || listed_session.name() == name;
  }
  EXPECT_TRUE(found);

  ASSERT_TRUE(client_->Delete(name).ok());
  EXPECT_EQ(client_->Get(name, &session).error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_EQ(client_->Delete(name).error_code(), grpc::StatusCode::NOT_FOUND);
}

TEST_F(SessionLifecycleTest, SameSeedPlansLikeAnInProcessAgent) {
  constexpr uint64_t kSeed = 4242;
  const std::string name = client_->MustCreate(SmallConfig(kSeed));

  AgentConfig config;
  config.seed = kSeed;
  config.rbpf.num_particles = 64;
  config.planner.max_iterations = 20;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
      PlanningAgent::Create(config, std::make_shared<QuadratureRuleCache>());
  ASSERT_TRUE(agent.ok()) << agent.status();

  TestWorld world(5);
  int action = 0;
  for (int step = 0; step < 4; ++step) {
    const std::vector<double> observation = world.Step(action);
    v1::UpdateBeliefResponse updated;
    ASSERT_TRUE(client_->Update(name, action, observation, step, &updated).ok());
    absl::StatusOr<FilterStepReport> local = (*agent)->UpdateBelief(action, observation);
    ASSERT_TRUE(local.ok()) << local.status();
    EXPECT_DOUBLE_EQ(updated.normalized_ess(), local->normalized_ess);
    const BeliefSummary summary = (*agent)->Summary();
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(updated.belief().mean(i), summary.mean(i));

    v1::PlanResponse remote;
    ASSERT_TRUE(client_->PlanIterations(name, 20, &remote).ok());
    PlannerBudget budget;
    budget.max_iterations = 20;
    absl::StatusOr<PlanResult> plan = (*agent)->Plan(budget);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_EQ(remote.action(), plan->best_action) << "step " << step;
    EXPECT_DOUBLE_EQ(remote.statistics().q(), plan->best_q);
    EXPECT_EQ(remote.statistics().iterations(), plan->iterations);
    action = remote.action();
  }
}

// Each bad input of docs/API.md's error table: its status code, and the
// belief exactly as it was.
TEST_F(SessionLifecycleTest, ErrorTable) {
  const std::string name = client_->MustCreate(SmallConfig(8));
  TestWorld world(8);
  const std::vector<double> good = world.Step(0);
  v1::UpdateBeliefResponse updated;
  ASSERT_TRUE(client_->Update(name, 0, good, 0, &updated).ok());
  const v1::Belief before = client_->MustBelief(name);

  auto update = [&](int action, std::vector<double> observation, int64_t expected_step) {
    v1::UpdateBeliefRequest request;
    request.set_name(name);
    request.set_action(action);
    for (const double value : observation) request.add_observation(value);
    request.set_expected_step(expected_step);
    return request;
  };
  std::vector<double> with_nan = good;
  with_nan[3] = std::nan("");
  std::vector<double> with_inf = good;
  with_inf[0] = std::numeric_limits<double>::infinity();
  std::vector<double> too_short(good.begin(), good.end() - 1);
  std::vector<double> too_long = good;
  too_long.push_back(1.0);
  v1::UpdateBeliefRequest no_action = update(0, good, 1);
  no_action.clear_action();
  v1::UpdateBeliefRequest no_step = update(0, good, 1);
  no_step.clear_expected_step();
  v1::UpdateBeliefRequest bad_name = update(0, good, 1);
  bad_name.set_name("session/oops");
  v1::UpdateBeliefRequest unknown = update(0, good, 1);
  unknown.set_name("sessions/0123456789abcdef0123456789abcdef");

  struct Case {
    std::string what;
    v1::UpdateBeliefRequest request;
    grpc::StatusCode code;
    std::string field;  // the message starts with it
  };
  const std::vector<Case> updates = {
      {"NaN observation", update(0, with_nan, 1), grpc::StatusCode::INVALID_ARGUMENT,
       "observation[3]"},
      {"Inf observation", update(0, with_inf, 1), grpc::StatusCode::INVALID_ARGUMENT,
       "observation[0]"},
      {"short observation", update(0, too_short, 1), grpc::StatusCode::INVALID_ARGUMENT,
       "observation"},
      {"long observation", update(0, too_long, 1), grpc::StatusCode::INVALID_ARGUMENT,
       "observation"},
      {"unknown action", update(6, good, 1), grpc::StatusCode::INVALID_ARGUMENT, "action"},
      {"negative action", update(-1, good, 1), grpc::StatusCode::INVALID_ARGUMENT, "action"},
      {"missing action", no_action, grpc::StatusCode::INVALID_ARGUMENT, "action"},
      {"missing expected_step", no_step, grpc::StatusCode::INVALID_ARGUMENT, "expected_step"},
      {"step ahead", update(0, good, 7), grpc::StatusCode::FAILED_PRECONDITION, "expected_step"},
      {"step behind, different", update(1, good, 0), grpc::StatusCode::FAILED_PRECONDITION,
       "expected_step"},
      {"malformed name", bad_name, grpc::StatusCode::INVALID_ARGUMENT, "name"},
      {"unknown session", unknown, grpc::StatusCode::NOT_FOUND, "name"},
  };
  for (const Case& c : updates) {
    v1::UpdateBeliefResponse response;
    const grpc::Status status = client_->Update(c.request, &response);
    EXPECT_EQ(status.error_code(), c.code) << c.what << ": " << status.error_message();
    EXPECT_EQ(status.error_message().rfind(c.field, 0), 0u)
        << c.what << ": \"" << status.error_message() << "\"";
  }

  struct PlanCase {
    std::string what;
    v1::PlanRequest request;
    grpc::StatusCode code;
  };
  v1::PlanRequest zero_budget;
  zero_budget.set_name(name);
  zero_budget.mutable_budget();
  v1::PlanRequest negative_budget;
  negative_budget.set_name(name);
  negative_budget.mutable_budget()->set_nanos(-1000);
  v1::PlanRequest negative_iterations;
  negative_iterations.set_name(name);
  negative_iterations.set_max_iterations(-1);
  v1::PlanRequest plan_unknown;
  plan_unknown.set_name("sessions/nobody-here");
  for (const PlanCase& c : std::vector<PlanCase>{
           {"zero budget", zero_budget, grpc::StatusCode::INVALID_ARGUMENT},
           {"negative budget", negative_budget, grpc::StatusCode::INVALID_ARGUMENT},
           {"negative iterations", negative_iterations, grpc::StatusCode::INVALID_ARGUMENT},
           {"unknown session", plan_unknown, grpc::StatusCode::NOT_FOUND}}) {
    v1::PlanResponse response;
    EXPECT_EQ(client_->Plan(c.request, &response).error_code(), c.code) << c.what;
  }

  v1::Belief missing;
  EXPECT_EQ(client_->Belief("sessions/nobody-here", &missing).error_code(),
            grpc::StatusCode::NOT_FOUND);

  const v1::Belief after = client_->MustBelief(name);
  EXPECT_TRUE(MessageDifferencer::Equals(before, after));
  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.step(), 1);
}

// A 1 MB session name: INVALID_ARGUMENT naming the field, with a message a
// client with default settings can read (before: the whole name came back,
// and such a client saw RESOURCE_EXHAUSTED instead).
// GetServerInfo: the build's version (project(VERSION), semantic
// versioning) and the contract's package, with no session needed.
TEST_F(SessionLifecycleTest, GetServerInfoReportsTheBuildVersion) {
  v1::ServerInfo info;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  const grpc::Status status =
      client_->stub().GetServerInfo(&context, v1::GetServerInfoRequest(), &info);
  ASSERT_TRUE(status.ok()) << status.error_message();
  EXPECT_EQ(info.version(), rbplan::kVersion);
  EXPECT_EQ(info.version(), absl::StrCat(rbplan::kVersionMajor, ".", rbplan::kVersionMinor, ".",
                                         rbplan::kVersionPatch));
  EXPECT_EQ(info.api_package(), "rbplan.v1");
}

// ListModels: every served model in name order, each with the sizes and
// actions of an agent of its default scenario built here independently, and
// a scenario_field that CreateSession takes (an empty message in it opens a
// session of the model whose Session agrees with the description).
TEST_F(SessionLifecycleTest, ListModelsDescribesEveryServedModelAsItsSessionsAre) {
  v1::ListModelsResponse listed;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  const grpc::Status status =
      client_->stub().ListModels(&context, v1::ListModelsRequest(), &listed);
  ASSERT_TRUE(status.ok()) << status.error_message();

  // The built-in models (wire/scenario_codecs.cc), spelled out: a model
  // dropped from the registry, or one added without a line here, fails this.
  const std::vector<std::string> expected_names = {"localization", "search_rescue"};
  std::vector<std::string> names;
  for (const v1::ModelDescription& model : listed.models()) names.push_back(model.name());
  EXPECT_EQ(names, expected_names);

  const std::map<std::string, std::shared_ptr<const Scenario>> default_scenarios = {
      {"localization", CanonicalScenario()}, {"search_rescue", MakeSearchRescueScenario()}};
  const std::map<std::string, std::string> expected_fields = {{"localization", "localization"},
                                                              {"search_rescue", "search_rescue"}};
  for (const v1::ModelDescription& model : listed.models()) {
    SCOPED_TRACE(model.name());
    EXPECT_EQ(model.version(), rbplan::kVersion);
    EXPECT_EQ(model.source(), "built-in");
    EXPECT_EQ(model.scenario_field(), expected_fields.at(model.name()));
    EXPECT_FALSE(model.description().empty());
    EXPECT_EQ(model.description().find('\n'), std::string::npos);
    EXPECT_TRUE(model.parameters().empty());

    AgentConfig agent_config;
    agent_config.scenario = default_scenarios.at(model.name());
    absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
        PlanningAgent::Create(agent_config, std::make_shared<QuadratureRuleCache>());
    ASSERT_TRUE(agent.ok()) << agent.status();
    const int analytic_dim = agent_config.scenario->analytic_dim();
    EXPECT_EQ(model.analytic_state_dim(), analytic_dim);
    EXPECT_EQ(model.sampled_state_dim(), (*agent)->state_dim() - analytic_dim);
    EXPECT_GT(model.sampled_state_dim(), 0);
    EXPECT_EQ(model.observation_dim(), (*agent)->observation_dim());
    std::vector<std::string> agent_actions;
    for (int i = 0; i < (*agent)->num_actions(); ++i) {
      agent_actions.push_back((*agent)->action(i).name);
    }
    EXPECT_EQ(std::vector<std::string>(model.action_names().begin(), model.action_names().end()),
              agent_actions);

    // The field by its name, as a client that knows only the listing would.
    v1::SessionConfig config = SmallConfig(5);
    const google::protobuf::FieldDescriptor* field =
        v1::SessionConfig::descriptor()->FindFieldByName(model.scenario_field());
    ASSERT_NE(field, nullptr) << model.scenario_field();
    config.GetReflection()->MutableMessage(&config, field);
    if (model.scenario_field() == "named") config.mutable_named()->set_model(model.name());
    v1::Session session;
    const grpc::Status created = client_->Create(config, &session);
    ASSERT_TRUE(created.ok()) << created.error_message();
    EXPECT_EQ(session.observation_dim(), model.observation_dim());
    ASSERT_EQ(session.actions_size(), model.action_names_size());
    for (int i = 0; i < session.actions_size(); ++i) {
      EXPECT_EQ(session.actions(i).name(), model.action_names(i));
    }
    EXPECT_TRUE(client_->Delete(session.name()).ok());
  }
}

TEST_F(SessionLifecycleTest, AHugeNameGetsASmallInvalidArgument) {
  v1::GetSessionRequest request;
  request.set_name("sessions/" + std::string(1 << 20, 'z'));
  v1::Session session;
  grpc::ClientContext context;
  context.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(30));
  const grpc::Status status = client_->stub().GetSession(&context, request, &session);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << status.error_message();
  EXPECT_EQ(status.error_message().rfind("name: ", 0), 0u) << status.error_message();
  EXPECT_LT(status.error_message().size(), 600u);
  EXPECT_NE(status.error_message().find("(1048585 characters)"), std::string::npos)
      << status.error_message();
}

// PlanRequest.tree_depth: "Unset or negative: no trees" — any negative value
// plans and returns no tree; 0 returns the roots.
TEST_F(SessionLifecycleTest, NegativeTreeDepthPlansWithoutTrees) {
  const std::string name = client_->MustCreate(SmallConfig(8));
  for (const int depth : {-7, 0}) {
    v1::PlanRequest request;
    request.set_name(name);
    request.set_max_iterations(20);
    request.set_tree_depth(depth);
    v1::PlanResponse response;
    const grpc::Status status = client_->Plan(request, &response);
    ASSERT_TRUE(status.ok()) << depth << ": " << status.error_message();
    EXPECT_EQ(response.statistics().trees_size() > 0, depth >= 0) << depth;
  }
}

// A returned tree's belief nodes under an action arrive with the observation
// they branched on (observation_dim values, ranges and bearings) and their
// particles' belief summary (RB-POMCPOW, the default: (ξ, η, θ), a 3 × 3
// symmetric covariance with positive position variances, the heading's
// circular moments agreeing with the mean); the root has neither.
TEST_F(SessionLifecycleTest, TreeNodesArriveWithTheirObservationAndBelief) {
  v1::Session session;
  ASSERT_TRUE(client_->Create(SmallConfig(31), &session).ok());
  v1::PlanRequest request;
  request.set_name(session.name());
  request.set_max_iterations(60);
  request.set_tree_depth(2);
  v1::PlanResponse response;
  const grpc::Status status = client_->Plan(request, &response);
  ASSERT_TRUE(status.ok()) << status.error_message();
  ASSERT_GT(response.statistics().trees_size(), 0);
  int described = 0;
  for (const v1::PlanTree& tree : response.statistics().trees()) {
    ASSERT_GT(tree.nodes_size(), 0);
    EXPECT_EQ(tree.nodes(0).observation_size(), 0);
    EXPECT_FALSE(tree.nodes(0).has_belief());
    for (const v1::PlanTreeNode& node : tree.nodes()) {
      if (node.kind() != v1::PLAN_TREE_NODE_KIND_BELIEF || node.depth() == 0) {
        EXPECT_EQ(node.observation_size(), 0);
        EXPECT_FALSE(node.has_belief());
        continue;
      }
      ASSERT_EQ(node.observation_size(), session.observation_dim());
      for (int i = 0; i < node.observation_size(); ++i) {
        EXPECT_TRUE(std::isfinite(node.observation(i))) << i;
      }
      ASSERT_GT(node.particles(), 0);
      ASSERT_TRUE(node.has_belief());
      const v1::PlanTreeBelief& belief = node.belief();
      ASSERT_EQ(belief.mean_size(), 3);
      ASSERT_EQ(belief.covariance_size(), 9);
      EXPECT_GT(belief.covariance(0), 0.0);
      EXPECT_GT(belief.covariance(4), 0.0);
      EXPECT_DOUBLE_EQ(belief.covariance(1), belief.covariance(3));
      ASSERT_EQ(belief.angles_size(), 1);
      EXPECT_EQ(belief.angles(0).component(), 2);
      EXPECT_EQ(belief.angles(0).circular_mean(), belief.mean(2));
      EXPECT_GT(belief.normalized_ess(), 0.0);
      EXPECT_LE(belief.normalized_ess(), 1.0 + 1e-12);
      ++described;
    }
  }
  EXPECT_GE(described, 2);
  EXPECT_TRUE(client_->Delete(session.name()).ok());
}

// A planner preset with fields on top: Session.config spells out the values
// in force (the preset's, the overrides) and names no preset, and the plans
// are those of an in-process agent given the same options.
TEST_F(SessionLifecycleTest, PaperPresetWithAnOverrideIsResolvedAndPlans) {
  constexpr uint64_t kSeed = 515;
  v1::SessionConfig config = SmallConfig(kSeed);  // its max_iterations 20 overrides the preset's
  config.mutable_planner()->set_preset("paper");
  config.mutable_planner()->set_leaf_value(v1::LEAF_VALUE_ZERO);
  v1::Session session;
  const grpc::Status created = client_->Create(config, &session);
  ASSERT_TRUE(created.ok()) << created.error_message();

  absl::StatusOr<PlannerOptions> paper = PlannerPreset("paper");
  ASSERT_TRUE(paper.ok()) << paper.status();
  const v1::PlannerConfig& resolved = session.config().planner();
  EXPECT_EQ(resolved.preset(), "");
  EXPECT_EQ(resolved.leaf_value(), v1::LEAF_VALUE_ZERO);
  EXPECT_EQ(resolved.max_iterations(), 20);
  EXPECT_EQ(resolved.algorithm(), v1::PLANNER_ALGORITHM_RB_POMCPOW);
  ASSERT_TRUE(resolved.has_condition_on_survival());
  EXPECT_EQ(resolved.condition_on_survival(), paper->condition_on_survival);
  EXPECT_EQ(resolved.exploration_constant(), paper->exploration_constant);
  EXPECT_EQ(resolved.action_widening_k(), paper->action_widening_k);
  EXPECT_EQ(resolved.observation_widening_alpha(), paper->observation_widening_alpha);
  EXPECT_EQ(resolved.simulate_quadrature().order(), paper->simulate_quadrature.order);
  ASSERT_EQ(paper->rollout_policy, RolloutPolicyKind::kHeuristic);  // the paper's goal-seeking one
  EXPECT_EQ(resolved.rollout_policy(), v1::ROLLOUT_POLICY_HEURISTIC);
  // GetSession reports the same.
  v1::Session got;
  ASSERT_TRUE(client_->Get(session.name(), &got).ok());
  EXPECT_TRUE(MessageDifferencer::Equals(got.config(), session.config()));

  AgentConfig local_config;
  local_config.seed = kSeed;
  local_config.rbpf.num_particles = 64;
  local_config.planner = *paper;
  local_config.planner.max_iterations = 20;
  local_config.planner.leaf_value = LeafValueKind::kZero;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
      PlanningAgent::Create(local_config, std::make_shared<QuadratureRuleCache>());
  ASSERT_TRUE(agent.ok()) << agent.status();
  TestWorld world(8);
  int action = 0;
  for (int step = 0; step < 2; ++step) {
    const std::vector<double> observation = world.Step(action);
    v1::UpdateBeliefResponse updated;
    ASSERT_TRUE(client_->Update(session.name(), action, observation, step, &updated).ok());
    ASSERT_TRUE((*agent)->UpdateBelief(action, observation).ok());
    v1::PlanResponse remote;
    const grpc::Status planned = client_->PlanIterations(session.name(), 20, &remote);
    ASSERT_TRUE(planned.ok()) << planned.error_message();
    EXPECT_GT(remote.statistics().iterations(), 0);
    PlannerBudget budget;
    budget.max_iterations = 20;
    absl::StatusOr<PlanResult> plan = (*agent)->Plan(budget);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_EQ(remote.action(), plan->best_action) << "step " << step;
    EXPECT_DOUBLE_EQ(remote.statistics().q(), plan->best_q) << "step " << step;
    action = remote.action();
  }
  EXPECT_TRUE(client_->Delete(session.name()).ok());
}

TEST_F(SessionLifecycleTest, BadConfigsAreInvalidArgumentNamingTheField) {
  struct Case {
    std::string what;
    v1::SessionConfig config;
    std::string message_start;
  };
  v1::SessionConfig over_cap;
  over_cap.mutable_filter()->set_particles(6000);
  v1::SessionConfig nan_dt;
  nan_dt.mutable_localization()->set_dt(std::nan(""));
  v1::SessionConfig bad_enum;
  bad_enum.mutable_planner()->set_rollout_policy(static_cast<v1::RolloutPolicy>(77));
  v1::SessionConfig bad_leaf;
  bad_leaf.mutable_planner()->set_leaf_value(static_cast<v1::LeafValue>(77));
  v1::SessionConfig bad_preset;
  bad_preset.mutable_planner()->set_preset("fastest");
  v1::SessionConfig mismatch;
  mismatch.mutable_filter()->set_kind(v1::FILTER_KIND_SIRPF);
  mismatch.mutable_planner()->set_algorithm(v1::PLANNER_ALGORITHM_RB_POMCP);
  v1::SessionConfig bad_obstacle;
  for (int i = 0; i < 3; ++i) bad_obstacle.mutable_localization()->add_obstacles();
  bad_obstacle.mutable_localization()->mutable_obstacles(2)->set_radius(-1.0);
  v1::SessionConfig both_obstacles;
  both_obstacles.mutable_localization()->add_obstacles();
  both_obstacles.mutable_localization()->set_no_obstacles(true);
  for (const Case& c : std::vector<Case>{
           {"particles over cap", over_cap,
            "session_config.filter.particles: must be <= 5000 (server --max-particles)"},
           {"NaN dt", nan_dt, "session_config.localization.dt"},
           {"unknown enum", bad_enum, "session_config.planner.rollout_policy"},
           {"unknown leaf value", bad_leaf, "session_config.planner.leaf_value: unknown"},
           {"unknown preset", bad_preset, "session_config.planner.preset: "},
           {"planner needs RBPF", mismatch, "session_config.planner.algorithm"},
           {"negative obstacle radius", bad_obstacle,
            "session_config.localization.obstacles[2].radius:"},
           {"no_obstacles with a list", both_obstacles,
            "session_config.localization.no_obstacles:"}}) {
    v1::Session session;
    const grpc::Status status = client_->Create(c.config, &session);
    EXPECT_EQ(status.error_code(), grpc::StatusCode::INVALID_ARGUMENT) << c.what;
    EXPECT_EQ(status.error_message().rfind(c.message_start, 0), 0u)
        << c.what << ": \"" << status.error_message() << "\"";
  }
}

// Several obstacle discs over the wire: Session.config reports them in the
// list, never in the deprecated field, and a session plans in the map.
TEST_F(SessionLifecycleTest, SeveralObstaclesAreKeptAndReportedAsAList) {
  v1::SessionConfig config = SmallConfig(12);
  v1::LocalizationScenario* scenario = config.mutable_localization();
  for (const auto& [x, y, radius] : {std::tuple{-5.0, -5.0, 1.5}, std::tuple{-8.0, -2.0, 0.75},
                                     std::tuple{2.0, -6.0, 1.0}}) {
    v1::Disc* disc = scenario->add_obstacles();
    disc->mutable_center()->set_x(x);
    disc->mutable_center()->set_y(y);
    disc->set_radius(radius);
  }
  v1::Session session;
  ASSERT_TRUE(client_->Create(config, &session).ok());
  const v1::LocalizationScenario& resolved = session.config().localization();
  ASSERT_EQ(resolved.obstacles_size(), 3);
  EXPECT_EQ(resolved.obstacles(1).center().x(), -8.0);
  EXPECT_EQ(resolved.obstacles(1).center().y(), -2.0);
  EXPECT_EQ(resolved.obstacles(1).radius(), 0.75);
  EXPECT_EQ(resolved.obstacles(2).radius(), 1.0);
  EXPECT_FALSE(resolved.no_obstacles());
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  EXPECT_FALSE(resolved.has_obstacle());
#pragma GCC diagnostic pop
  v1::PlanResponse plan;
  ASSERT_TRUE(client_->PlanIterations(session.name(), 20, &plan).ok());
  EXPECT_GE(plan.action(), 0);
  EXPECT_LT(plan.action(), 6);
  EXPECT_TRUE(client_->Delete(session.name()).ok());

  v1::SessionConfig free_map = SmallConfig(13);
  free_map.mutable_localization()->set_no_obstacles(true);
  ASSERT_TRUE(client_->Create(free_map, &session).ok());
  EXPECT_EQ(session.config().localization().obstacles_size(), 0);
  EXPECT_TRUE(session.config().localization().no_obstacles());
  EXPECT_TRUE(client_->Delete(session.name()).ok());
}

TEST_F(SessionLifecycleTest, ChosenIdAndItsConflict) {
  v1::Session session;
  ASSERT_TRUE(client_->Create(SmallConfig(1), &session, "robot-one").ok());
  EXPECT_EQ(session.name(), "sessions/robot-one");
  EXPECT_EQ(client_->Create(SmallConfig(1), &session, "robot-one").error_code(),
            grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_TRUE(client_->Delete("sessions/robot-one").ok());
}

TEST_F(SessionLifecycleTest, RepeatedExpectedStepIsNeverAppliedTwice) {
  const std::string name = client_->MustCreate(SmallConfig(21));
  TestWorld world(21);
  const std::vector<double> observation = world.Step(2);
  v1::UpdateBeliefResponse first;
  ASSERT_TRUE(client_->Update(name, 2, observation, 0, &first).ok());
  EXPECT_FALSE(first.replayed());
  const v1::Belief after_first = client_->MustBelief(name);

  for (int retry = 0; retry < 3; ++retry) {
    v1::UpdateBeliefResponse again;
    const grpc::Status status = client_->Update(name, 2, observation, 0, &again);
    ASSERT_TRUE(status.ok()) << status.error_message();
    EXPECT_TRUE(again.replayed());
    v1::UpdateBeliefResponse expected = first;
    expected.set_replayed(true);
    EXPECT_TRUE(MessageDifferencer::Equals(again, expected));
  }
  EXPECT_TRUE(MessageDifferencer::Equals(client_->MustBelief(name), after_first));
  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.step(), 1);

  // The next step is applied normally.
  v1::UpdateBeliefResponse next;
  ASSERT_TRUE(client_->Update(name, 0, world.Step(0), 1, &next).ok());
  EXPECT_EQ(next.step(), 2);
  EXPECT_FALSE(next.replayed());
}

TEST(SessionCapTest, FullServerIsResourceExhausted) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server =
      ServerProcess::Start({"--max-sessions=1", "--metrics-port=-1"});
  ASSERT_TRUE(server.ok()) << server.status();
  PlanningClient client((*server)->Channel());
  client.MustCreate(SmallConfig(1));
  v1::Session session;
  const grpc::Status status = client.Create(SmallConfig(2), &session);
  EXPECT_EQ(status.error_code(), grpc::StatusCode::RESOURCE_EXHAUSTED);
  EXPECT_NE(status.error_message().find("--max-sessions"), std::string::npos);
  EXPECT_EQ((*server)->Stop(), 0);
}

}  // namespace
}  // namespace rbplan::testing
