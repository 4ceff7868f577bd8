// The budget rule over the wire (docs/API.md, "The budget rule"): a budget
// buys search — with no iteration cap asked for, a plan runs until its time
// budget; an explicit cap, the request's or the session's, still wins; a cap
// without a budget runs to the cap; the session's default budget applies when
// a plan names neither.

#include <gtest/gtest.h>

#include <algorithm>
#include <memory>
#include <string>

#include "tests/integration/service_test_util.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

constexpr int64_t kNanosPerMilli = 1000000;

class BudgetRuleTest : public ::testing::Test {
 protected:
  // The server's defaults, but for the metrics port: --default-budget 100 ms,
  // --max-budget 10 s.
  static void SetUpTestSuite() { server_.Start({"--metrics-port=-1"}); }
  static void TearDownTestSuite() { server_.Stop(); }
  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    client_ = std::make_unique<PlanningClient>(server_->Channel());
  }

  static v1::SessionConfig Seeded(uint64_t seed) {
    v1::SessionConfig config;
    config.set_seed(seed);
    return config;
  }

  v1::PlanResponse MustPlan(const std::string& name, std::optional<int64_t> budget_millis,
                            std::optional<int64_t> max_iterations) {
    v1::PlanRequest request;
    request.set_name(name);
    if (budget_millis) {
      request.mutable_budget()->set_seconds(*budget_millis / 1000);
      request.mutable_budget()->set_nanos(static_cast<int32_t>(*budget_millis % 1000) *
                                          kNanosPerMilli);
    }
    if (max_iterations) request.set_max_iterations(*max_iterations);
    v1::PlanResponse response;
    const grpc::Status status = client_->Plan(request, &response);
    EXPECT_TRUE(status.ok()) << status.error_message();
    return response;
  }

  static SuiteServer server_;
  std::unique_ptr<PlanningClient> client_;
};

SuiteServer BudgetRuleTest::server_;

// The case: a 20 ms budget on a default session used to stop after
// the hidden default cap of 50 iterations (about 1 ms). It now searches until
// the budget, ≥ 10× those iterations. The best of a few plans is kept so
// that a moment of CPU contention on the test machine is not read as the
// defect; a cap that stopped the search would fail every one of them.
TEST_F(BudgetRuleTest, ABudgetWithoutACapSearchesUntilTheBudget) {
  const std::string name = client_->MustCreate(Seeded(11));
  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.config().planner().max_iterations(), 0);  // no cap in force

  constexpr int64_t kOldDefaultCap = 50;
  int64_t most_iterations = 0;
  for (int attempt = 0; attempt < 5 && most_iterations < 10 * kOldDefaultCap; ++attempt) {
    const v1::PlanResponse plan = MustPlan(name, 20, std::nullopt);
    const v1::PlanStatistics& stats = plan.statistics();
    EXPECT_EQ(stats.stop_reason(), v1::PLAN_STOP_REASON_DEADLINE);
    EXPECT_EQ(stats.max_iterations(), 0);
    EXPECT_EQ(stats.effective_budget().nanos(), 20 * kNanosPerMilli);
    most_iterations = std::max(most_iterations, stats.iterations());
  }
  EXPECT_GE(most_iterations, 10 * kOldDefaultCap);
}

TEST_F(BudgetRuleTest, ARequestsCapStillWins) {
  const std::string name = client_->MustCreate(Seeded(12));
  const v1::PlanStatistics stats = MustPlan(name, 2000, 30).statistics();
  EXPECT_EQ(stats.iterations(), 30);
  EXPECT_EQ(stats.max_iterations(), 30);
  EXPECT_EQ(stats.stop_reason(), v1::PLAN_STOP_REASON_ITERATIONS);
}

// A session's cap binds a plan that names none; a request's 0 lifts it for
// that plan.
TEST_F(BudgetRuleTest, ASessionsCapBindsAndARequestsZeroLiftsIt) {
  v1::SessionConfig config = Seeded(13);
  config.mutable_planner()->set_max_iterations(40);
  const std::string name = client_->MustCreate(config);
  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.config().planner().max_iterations(), 40);

  const v1::PlanStatistics capped = MustPlan(name, 2000, std::nullopt).statistics();
  EXPECT_EQ(capped.iterations(), 40);
  EXPECT_EQ(capped.stop_reason(), v1::PLAN_STOP_REASON_ITERATIONS);

  const v1::PlanStatistics lifted = MustPlan(name, 20, 0).statistics();
  EXPECT_EQ(lifted.max_iterations(), 0);
  EXPECT_EQ(lifted.stop_reason(), v1::PLAN_STOP_REASON_DEADLINE);
}

// A cap without a budget runs to the cap, bounded only by --max-budget (not
// by the 100 ms default budget), so that it is repeatable.
TEST_F(BudgetRuleTest, ACapWithoutABudgetRunsToTheCap) {
  const std::string name = client_->MustCreate(Seeded(14));
  const v1::PlanStatistics first = MustPlan(name, std::nullopt, 300).statistics();
  EXPECT_EQ(first.iterations(), 300);
  EXPECT_EQ(first.stop_reason(), v1::PLAN_STOP_REASON_ITERATIONS);
  EXPECT_EQ(first.effective_budget().seconds(), 10);  // the server's --max-budget
  const v1::PlanResponse again = MustPlan(name, std::nullopt, 300);
  EXPECT_EQ(again.statistics().q(), first.q());
}

// Neither a budget nor a cap: the session's default budget, the server's
// --default-budget (100 ms) unless the session set one.
TEST_F(BudgetRuleTest, APlanNamingNeitherUsesTheSessionsDefaultBudget) {
  const std::string defaulted = client_->MustCreate(Seeded(15));
  v1::Session session;
  ASSERT_TRUE(client_->Get(defaulted, &session).ok());
  EXPECT_EQ(session.config().planner().default_budget().nanos(), 100 * kNanosPerMilli);
  EXPECT_EQ(session.config().planner().default_budget().seconds(), 0);
  const v1::PlanStatistics by_server = MustPlan(defaulted, std::nullopt, std::nullopt).statistics();
  EXPECT_EQ(by_server.effective_budget().nanos(), 100 * kNanosPerMilli);
  EXPECT_EQ(by_server.stop_reason(), v1::PLAN_STOP_REASON_DEADLINE);

  v1::SessionConfig config = Seeded(16);
  config.mutable_planner()->mutable_default_budget()->set_nanos(15 * kNanosPerMilli);
  const std::string own = client_->MustCreate(config);
  const v1::PlanStatistics by_session = MustPlan(own, std::nullopt, std::nullopt).statistics();
  EXPECT_EQ(by_session.effective_budget().nanos(), 15 * kNanosPerMilli);
  EXPECT_EQ(by_session.stop_reason(), v1::PLAN_STOP_REASON_DEADLINE);
}

// The paper's configuration is 50 iterations: its preset keeps that cap.
TEST_F(BudgetRuleTest, ThePaperPresetKeepsItsFiftyIterations) {
  v1::SessionConfig config = Seeded(17);
  config.mutable_planner()->set_preset("paper");
  const std::string name = client_->MustCreate(config);
  v1::Session session;
  ASSERT_TRUE(client_->Get(name, &session).ok());
  EXPECT_EQ(session.config().planner().max_iterations(), 50);
  EXPECT_EQ(MustPlan(name, 2000, std::nullopt).statistics().iterations(), 50);
}

// Session.config reads back to the same rule: a session made from another's
// config has the same cap and default budget.
TEST_F(BudgetRuleTest, TheResolvedConfigReplaysTheSameRule) {
  const std::string original = client_->MustCreate(Seeded(18));
  v1::Session session;
  ASSERT_TRUE(client_->Get(original, &session).ok());
  const std::string replayed = client_->MustCreate(session.config());
  v1::Session replayed_session;
  ASSERT_TRUE(client_->Get(replayed, &replayed_session).ok());
  EXPECT_EQ(replayed_session.config().planner().max_iterations(), 0);
  const v1::PlanStatistics stats = MustPlan(replayed, 20, std::nullopt).statistics();
  EXPECT_EQ(stats.stop_reason(), v1::PLAN_STOP_REASON_DEADLINE);
}

TEST_F(BudgetRuleTest, NegativeCapsAreInvalidArgumentNamingTheField) {
  v1::SessionConfig config = Seeded(19);
  config.mutable_planner()->set_max_iterations(-1);
  v1::Session session;
  const grpc::Status created = client_->Create(config, &session);
  EXPECT_EQ(created.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(created.error_message().rfind("session_config.planner.max_iterations: must be >= 0", 0),
            0u)
      << created.error_message();

  const std::string name = client_->MustCreate(Seeded(20));
  v1::PlanRequest request;
  request.set_name(name);
  request.set_max_iterations(-1);
  v1::PlanResponse response;
  const grpc::Status planned = client_->Plan(request, &response);
  EXPECT_EQ(planned.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(planned.error_message().rfind("max_iterations: must be in [0, ", 0), 0u)
      << planned.error_message();
}

}  // namespace
}  // namespace rbplan::testing
