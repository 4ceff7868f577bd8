// The search's termination (docs/ARCHITECTURE.md, Planners): iteration cap, deadline with the
// "do not start an iteration expected to overrun" rule, and cancellation.
// The deadline logic is checked exactly with fake clocks; one test uses the
// real clock, with a generous margin.

#include "core/planners/planner_budget.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "core/planners/planner.h"
#include "core/planners/planner_options.h"
#include "tests/core/planner_test_models.h"

namespace rbplan {
namespace {

using testing_models::InitialRbParticles;
using testing_models::InitialStates;

// Advances by a fixed step at every reading.
class SteppingClock final : public PlannerClock {
 public:
  SteppingClock(int64_t start, int64_t step) : start_(start), now_(start), step_(step) {}
  int64_t NowNanos() const override { return now_.fetch_add(step_) + step_; }
  int64_t readings() const { return (now_.load() - start()) / step_; }
  int64_t start() const { return start_; }

 private:
  int64_t start_;
  mutable std::atomic<int64_t> now_;
  int64_t step_;
};

// Advances by the next duration of a list at each reading, so that
// iterations can take different times.
class ScriptedClock final : public PlannerClock {
 public:
  explicit ScriptedClock(std::vector<int64_t> advances) : advances_(std::move(advances)) {}
  int64_t NowNanos() const override {
    const size_t i = next_++;
    now_ += i < advances_.size() ? advances_[i] : advances_.back();
    return now_;
  }

 private:
  std::vector<int64_t> advances_;
  mutable size_t next_ = 0;
  mutable int64_t now_ = 1000;
};

// Sets a flag when it has been read `cancel_at` times.
class CancellingClock final : public PlannerClock {
 public:
  CancellingClock(std::atomic<bool>* flag, int cancel_at) : flag_(flag), cancel_at_(cancel_at) {}
  int64_t NowNanos() const override {
    if (++readings_ >= cancel_at_) flag_->store(true);
    return readings_;
  }

 private:
  std::atomic<bool>* flag_;
  int cancel_at_;
  mutable int readings_ = 0;
};

class PlannerBudgetTest : public ::testing::TestWithParam<PlannerAlgorithm> {
 protected:
  void SetUp() override {
    absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(LocalizationOptions());
    ASSERT_TRUE(model.ok()) << model.status();
    model_ = std::make_shared<const LocalizationModel>(*model);
    Rng rng(17);
    particles_ = InitialRbParticles(*model_, 100, rng);
    weights_.assign(particles_.size(), 1.0);
  }

  absl::StatusOr<PlanResult> Plan(const PlannerBudget& budget, int threads = 1) {
    PlannerOptions options;
    options.algorithm = GetParam();
    options.threads = threads;
    absl::StatusOr<Planner<LocalizationModel>> planner =
        Planner<LocalizationModel>::Create(model_, options, nullptr);
    EXPECT_TRUE(planner.ok()) << planner.status();
    return planner->PlanFromRb(particles_, weights_, UkfOptions(), budget, 3, -1);
  }

  std::shared_ptr<const LocalizationModel> model_;
  std::vector<RbParticle<LocalizationModel>> particles_;
  std::vector<double> weights_;
};

TEST_P(PlannerBudgetTest, IterationCapFromTheBudgetOrTheOptions) {
  PlannerBudget budget;
  budget.max_iterations = 37;
  absl::StatusOr<PlanResult> plan = Plan(budget);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->iterations, 37);
  EXPECT_EQ(plan->stop_reason, PlanStopReason::kIterations);
  budget.max_iterations = 0;  // the options' cap
  plan = Plan(budget);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->iterations, PlannerOptions().max_iterations);
  // Over several trees the cap is the total.
  budget.max_iterations = 37;
  plan = Plan(budget, 3);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->iterations, 37);
}

TEST_P(PlannerBudgetTest, StopsExactlyWhenTheNextIterationWouldOverrun) {
  // The clock advances 1 ms per reading: one reading at the start, one after
  // each iteration, so each iteration "takes" 1 ms. With 10.5 ms, the
  // 10th iteration ends at 10 ms and an 11th would end at 11 ms > 10.5 ms.
  constexpr int64_t kStep = 1000000;
  SteppingClock clock(0, kStep);
  PlannerBudget budget;
  budget.max_iterations = 1000000;
  budget.time_budget_nanos = 10 * kStep + kStep / 2;
  budget.clock = &clock;
  absl::StatusOr<PlanResult> plan = Plan(budget);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->iterations, 10);
  EXPECT_EQ(plan->stop_reason, PlanStopReason::kDeadline);
  // The readings: start, ten iterations, end.
  EXPECT_EQ(clock.readings(), 12);
  EXPECT_EQ(plan->elapsed_nanos, 11 * kStep);

  // With exactly 10 ms, the 10th iteration still fits (ends at the deadline).
  SteppingClock exact(0, kStep);
  budget.clock = &exact;
  budget.time_budget_nanos = 10 * kStep;
  plan = Plan(budget);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->iterations, 10);
}

TEST_P(PlannerBudgetTest, TheExpectedDurationIsTheRunningMean) {
  // Start at 1000 + 1; iterations take 1, 1, 7 units: after them the clock
  // reads 1002, 1003, 1010 and the mean is 3, so a fourth iteration would be
  // expected to end at 1013. A deadline at 1001 + 12 = 1013 lets it start;
  // at 1012 it does not.
  for (const int64_t budget_nanos : {int64_t{12}, int64_t{11}}) {
    ScriptedClock clock({1, 1, 1, 7, 100});
    PlannerBudget budget;
    budget.max_iterations = 100;
    budget.time_budget_nanos = budget_nanos;
    budget.clock = &clock;
    absl::StatusOr<PlanResult> plan = Plan(budget);
    ASSERT_TRUE(plan.ok()) << plan.status();
    EXPECT_EQ(plan->iterations, budget_nanos == 12 ? 4 : 3) << budget_nanos;
    EXPECT_EQ(plan->stop_reason, PlanStopReason::kDeadline);
  }
}

TEST_P(PlannerBudgetTest, CancellationStopsTheSearch) {
  // The flag is raised at the 5th reading (after the 4th iteration) and
  // polled before the 5th.
  std::atomic<bool> cancelled(false);
  CancellingClock clock(&cancelled, 5);
  PlannerBudget budget;
  budget.max_iterations = 1000;
  budget.time_budget_nanos = int64_t{1} << 50;  // far away: readings each iteration
  budget.clock = &clock;
  budget.cancelled = &cancelled;
  absl::StatusOr<PlanResult> plan = Plan(budget);
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->iterations, 4);
  EXPECT_EQ(plan->stop_reason, PlanStopReason::kCancelled);

  // Cancelled before the first iteration: there is no answer.
  std::atomic<bool> already(true);
  PlannerBudget before;
  before.max_iterations = 1000;
  before.cancelled = &already;
  plan = Plan(before);
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kCancelled);
  // ... also with several trees.
  plan = Plan(before, 2);
  EXPECT_EQ(plan.status().code(), absl::StatusCode::kCancelled);
}

INSTANTIATE_TEST_SUITE_P(AllAlgorithms, PlannerBudgetTest,
                         ::testing::Values(PlannerAlgorithm::kRbPomcpow, PlannerAlgorithm::kPomcpow,
                                           PlannerAlgorithm::kRbPomcp, PlannerAlgorithm::kPomcp),
                         [](const ::testing::TestParamInfo<PlannerAlgorithm>& param_info) {
                           std::string name = PlannerAlgorithmName(param_info.param);
                           for (char& c : name) {
                             if (c == '-') c = '_';
                           }
                           return name;
                         });

TEST(PlannerWallClockTest, ReturnsWithinTheBudgetWithAMargin) {
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(LocalizationOptions());
  ASSERT_TRUE(model.ok()) << model.status();
  const auto shared_model = std::make_shared<const LocalizationModel>(*model);
  PlannerOptions options;
  options.threads = 2;
  absl::StatusOr<Planner<LocalizationModel>> planner =
      Planner<LocalizationModel>::Create(shared_model, options, nullptr);
  ASSERT_TRUE(planner.ok()) << planner.status();
  Rng rng(2);
  const auto particles = InitialRbParticles(*shared_model, 100, rng);
  PlannerBudget budget;
  budget.max_iterations = 100000000;
  budget.time_budget_nanos = 50000000;  // 50 ms
  const auto start = std::chrono::steady_clock::now();
  absl::StatusOr<PlanResult> plan = planner->PlanFromRb(
      particles, std::vector<double>(particles.size(), 1.0), UkfOptions(), budget, 1, -1);
  const auto elapsed = std::chrono::steady_clock::now() - start;
  ASSERT_TRUE(plan.ok()) << plan.status();
  EXPECT_EQ(plan->stop_reason, PlanStopReason::kDeadline);
  EXPECT_GT(plan->iterations, 0);
  EXPECT_LT(elapsed, std::chrono::milliseconds(150));
  EXPECT_LT(plan->elapsed_nanos, 150000000);
}

}  // namespace
}  // namespace rbplan
