// Budgets against deadlines, and admission control under overload. The
// checks are deadline checks with generous margins, not benchmarks.

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/time/clock.h"
#include "tests/integration/service_test_util.h"
#include "tests/support/server_process.h"

namespace rbplan::testing {
namespace {

// One worker and a wide margin: plans queue, and answers have room to travel.
std::vector<std::string> OneWorkerFlags() {
  return {"--workers=1", "--deadline-margin=200ms", "--metrics-port=-1"};
}

// A plan that would use its whole time budget: the iteration cap is out of
// reach.
v1::PlanRequest LongPlan(const std::string& name, absl::Duration budget) {
  v1::PlanRequest request;
  request.set_name(name);
  request.set_max_iterations(10000000);
  request.mutable_budget()->set_seconds(absl::ToInt64Seconds(budget));
  request.mutable_budget()->set_nanos(
      static_cast<int32_t>(absl::ToInt64Nanoseconds(budget % absl::Seconds(1))));
  return request;
}

TEST(DeadlineTest, DeadlineShorterThanTheBudgetIsMetWithASmallerBudget) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(OneWorkerFlags());
  ASSERT_TRUE(server.ok()) << server.status();
  PlanningClient client((*server)->Channel());
  const std::string name = client.MustCreate(SmallConfig(1));

  constexpr absl::Duration kDeadline = absl::Seconds(1);
  v1::PlanResponse response;
  const absl::Time sent = absl::Now();
  const grpc::Status status = client.Plan(LongPlan(name, absl::Seconds(5)), &response, kDeadline);
  const absl::Duration took = absl::Now() - sent;
  ASSERT_TRUE(status.ok()) << status.error_message();  // not DEADLINE_EXCEEDED
  EXPECT_LT(took, kDeadline);
  const absl::Duration effective =
      absl::Seconds(response.statistics().effective_budget().seconds()) +
      absl::Nanoseconds(response.statistics().effective_budget().nanos());
  // The server sees the deadline as its receipt time plus the timeout the
  // client sent (rounded up), a little later than the client's: the margin
  // is what absorbs that, so the budget is about deadline − margin.
  EXPECT_LE(effective, kDeadline - absl::Milliseconds(100));
  EXPECT_GT(effective, absl::ZeroDuration());
  EXPECT_EQ(response.statistics().stop_reason(), v1::PLAN_STOP_REASON_DEADLINE);
  EXPECT_EQ((*server)->Stop(), 0);
}

TEST(OverloadTest, MorePlansThanWorkersAreRefusedFastAndTheAcceptedOnesAreOnTime) {
  absl::StatusOr<std::unique_ptr<ServerProcess>> server = ServerProcess::Start(OneWorkerFlags());
  ASSERT_TRUE(server.ok()) << server.status();
  PlanningClient client((*server)->Channel());
  constexpr int kCalls = 6;
  std::vector<std::string> names;
  for (int i = 0; i < kCalls; ++i) names.push_back(client.MustCreate(SmallConfig(i + 1)));

  // 6 × 600 ms of work for one worker, each due within 2 s: at most three fit.
  constexpr absl::Duration kBudget = absl::Milliseconds(600);
  constexpr absl::Duration kDeadline = absl::Seconds(2);
  struct Outcome {
    grpc::StatusCode code = grpc::StatusCode::UNKNOWN;
    absl::Duration took;
    std::string message;
  };
  std::vector<Outcome> outcomes(kCalls);
  std::vector<std::thread> callers;
  for (int i = 0; i < kCalls; ++i) {
    callers.emplace_back([&, i] {
      v1::PlanResponse response;
      const absl::Time sent = absl::Now();
      const grpc::Status status = client.Plan(LongPlan(names[i], kBudget), &response, kDeadline);
      outcomes[i] = {status.error_code(), absl::Now() - sent, status.error_message()};
    });
  }
  for (std::thread& caller : callers) caller.join();

  int accepted = 0;
  int refused = 0;
  for (const Outcome& outcome : outcomes) {
    if (outcome.code == grpc::StatusCode::OK) {
      ++accepted;
      EXPECT_LT(outcome.took, kDeadline);
    } else {
      EXPECT_EQ(outcome.code, grpc::StatusCode::RESOURCE_EXHAUSTED) << outcome.message;
      ++refused;
      // "At once": far sooner than the deadline, let alone the plans.
      EXPECT_LT(outcome.took, absl::Milliseconds(500)) << outcome.message;
    }
  }
  EXPECT_GE(accepted, 1);
  EXPECT_GE(refused, 1);
  EXPECT_EQ((*server)->Stop(), 0);
}

}  // namespace
}  // namespace rbplan::testing
