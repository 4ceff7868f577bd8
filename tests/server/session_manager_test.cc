// The session manager with fake agents: life cycle, expected_step, bad
// input, limits, serialization per session, parallelism across sessions,
// admission, eviction and stream attachment.

#include "server/session_manager.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "core/util/clock.h"
#include "server/store/in_memory_session_store.h"
#include "tests/server/fake_agent.h"
#include "tests/server/manager_test_util.h"

namespace rbplan::server {
namespace {

using testing::Await;
using testing::FakeAgentFactory;
using testing::FakeAgentHooks;
using ::testing::HasSubstr;
using testing::PendingReply;
using testing::UpdateRequest;

class SessionManagerTest : public ::testing::Test {
 protected:
  void StartManager(SessionLimits limits) {
    manager_ = std::make_unique<SessionManager>(limits, std::make_shared<InMemorySessionStore>(),
                                                FakeAgentFactory(hooks_), nullptr);
  }
  void SetUp() override {
    SessionLimits limits;
    limits.workers = 2;
    limits.session_idle_ttl = absl::ZeroDuration();
    StartManager(limits);
  }

  std::string Create(const std::string& id = "") {
    v1::CreateSessionRequest request;
    request.set_session_id(id);
    absl::StatusOr<v1::Session> session = Await<v1::Session>(
        [&](Reply<v1::Session> reply) { manager_->CreateSession(request, {}, reply); });
    EXPECT_TRUE(session.ok()) << session.status();
    return session.ok() ? session->name() : "";
  }

  absl::StatusOr<v1::UpdateBeliefResponse> Update(const v1::UpdateBeliefRequest& request,
                                                  CallContext call = {}) {
    return Await<v1::UpdateBeliefResponse>([&](Reply<v1::UpdateBeliefResponse> reply) {
      manager_->UpdateBelief(request, call, reply);
    });
  }

  absl::StatusOr<v1::PlanResponse> Plan(const std::string& name, CallContext call = {},
                                        std::optional<absl::Duration> budget = std::nullopt,
                                        std::optional<int64_t> max_iterations = std::nullopt) {
    v1::PlanRequest request;
    request.set_name(name);
    if (max_iterations.has_value()) request.set_max_iterations(*max_iterations);
    if (budget.has_value()) {
      request.mutable_budget()->set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(*budget)));
    }
    return Await<v1::PlanResponse>(
        [&](Reply<v1::PlanResponse> reply) { manager_->Plan(request, call, reply); });
  }

  // The fake belief's one number (the sum of every applied observation).
  double BeliefValue(const std::string& name) {
    v1::GetBeliefRequest request;
    request.set_name(name + "/belief");
    absl::StatusOr<v1::Belief> belief = Await<v1::Belief>(
        [&](Reply<v1::Belief> reply) { manager_->GetBelief(request, {}, reply); });
    EXPECT_TRUE(belief.ok()) << belief.status();
    if (!belief.ok() || belief->particles_size() != 1) return std::nan("");
    return belief->particles(0).sampled(0);
  }

  int64_t Step(const std::string& name) {
    v1::GetSessionRequest request;
    request.set_name(name);
    absl::StatusOr<v1::Session> session = manager_->GetSession(request);
    EXPECT_TRUE(session.ok()) << session.status();
    return session.ok() ? session->step() : -1;
  }

  std::shared_ptr<FakeAgentHooks> hooks_ = std::make_shared<FakeAgentHooks>();
  // Declared before the manager, which may hold it: it outlives the manager.
  ManualClock manual_clock_;
  std::unique_ptr<SessionManager> manager_;
};

TEST_F(SessionManagerTest, LifeCycle) {
  const std::string name = Create();
  EXPECT_THAT(name, ::testing::MatchesRegex("sessions/[0-9a-f]{32}"));
  EXPECT_EQ(manager_->session_count().value_or(-1), 1);

  v1::GetSessionRequest get;
  get.set_name(name);
  absl::StatusOr<v1::Session> session = manager_->GetSession(get);
  ASSERT_TRUE(session.ok()) << session.status();
  EXPECT_EQ(session->step(), 0);
  EXPECT_EQ(session->actions_size(), testing::FakeAgent::kActions);
  EXPECT_EQ(session->observation_dim(), testing::FakeAgent::kObservationDim);
  EXPECT_TRUE(session->config().has_seed());
  EXPECT_GT(session->create_time().seconds(), 0);

  absl::StatusOr<v1::UpdateBeliefResponse> updated = Update(UpdateRequest(name, 1, {2, 3}, 0));
  ASSERT_TRUE(updated.ok()) << updated.status();
  EXPECT_EQ(updated->step(), 1);
  EXPECT_EQ(updated->normalized_ess(), 0.75);
  EXPECT_EQ(updated->belief().mean(0), 5.0);
  EXPECT_FALSE(updated->replayed());
  EXPECT_EQ(Step(name), 1);

  absl::StatusOr<v1::PlanResponse> planned = Plan(name);
  ASSERT_TRUE(planned.ok()) << planned.status();
  EXPECT_EQ(planned->action(), 1);  // the fake plans step % 3
  EXPECT_EQ(planned->action_name(), "action-1");
  EXPECT_EQ(planned->step(), 1);
  EXPECT_EQ(planned->statistics().max_iterations(), 0);  // no cap: the budget rule

  v1::ListSessionsRequest list;
  absl::StatusOr<v1::ListSessionsResponse> listed = manager_->ListSessions(list);
  ASSERT_TRUE(listed.ok());
  ASSERT_EQ(listed->sessions_size(), 1);
  EXPECT_EQ(listed->sessions(0).name(), name);

  v1::DeleteSessionRequest remove;
  remove.set_name(name);
  EXPECT_TRUE(manager_->DeleteSession(remove).ok());
  EXPECT_EQ(manager_->GetSession(get).status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(manager_->DeleteSession(remove).code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(manager_->session_count().value_or(-1), 0);
}

TEST_F(SessionManagerTest, ChosenIdsAndTheirConflicts) {
  EXPECT_EQ(Create("robot-1"), "sessions/robot-1");
  v1::CreateSessionRequest again;
  again.set_session_id("robot-1");
  absl::StatusOr<v1::Session> duplicate = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager_->CreateSession(again, {}, reply); });
  EXPECT_EQ(duplicate.status().code(), absl::StatusCode::kAlreadyExists);
  again.set_session_id("Bad Id");
  absl::StatusOr<v1::Session> bad = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager_->CreateSession(again, {}, reply); });
  EXPECT_EQ(bad.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(bad.status().message()), HasSubstr("session_id"));
}

TEST_F(SessionManagerTest, BadConfigIsInvalidArgumentAndCreatesNothing) {
  v1::CreateSessionRequest request;
  request.mutable_session_config()->mutable_filter()->set_particles(1000000);
  absl::StatusOr<v1::Session> session = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager_->CreateSession(request, {}, reply); });
  EXPECT_EQ(session.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(session.status().message()),
              HasSubstr("session_config.filter.particles"));
  EXPECT_EQ(manager_->session_count().value_or(-1), 0);
  EXPECT_EQ(hooks_->agents_created.load(), 0);
}

TEST_F(SessionManagerTest, RetriedUpdateIsAnsweredAgainNotAppliedTwice) {
  const std::string name = Create();
  const v1::UpdateBeliefRequest request = UpdateRequest(name, 2, {1.5, 2.5}, 0);
  absl::StatusOr<v1::UpdateBeliefResponse> first = Update(request);
  ASSERT_TRUE(first.ok()) << first.status();
  absl::StatusOr<v1::UpdateBeliefResponse> retry = Update(request);
  ASSERT_TRUE(retry.ok()) << retry.status();
  EXPECT_TRUE(retry->replayed());
  EXPECT_EQ(retry->step(), 1);
  EXPECT_EQ(retry->belief().mean(0), first->belief().mean(0));
  EXPECT_EQ(Step(name), 1);
  EXPECT_EQ(BeliefValue(name), 4.0);
}

TEST_F(SessionManagerTest, StepMismatchesAreFailedPreconditionAndChangeNothing) {
  const std::string name = Create();
  ASSERT_TRUE(Update(UpdateRequest(name, 0, {1, 1}, 0)).ok());
  // Same step, different observation: not a retry.
  absl::StatusOr<v1::UpdateBeliefResponse> changed = Update(UpdateRequest(name, 0, {1, 2}, 0));
  EXPECT_EQ(changed.status().code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(changed.status().message()), HasSubstr("expected_step"));
  // Ahead and behind.
  EXPECT_EQ(Update(UpdateRequest(name, 0, {1, 1}, 5)).status().code(),
            absl::StatusCode::kFailedPrecondition);
  ASSERT_TRUE(Update(UpdateRequest(name, 0, {1, 1}, 1)).ok());
  EXPECT_EQ(Update(UpdateRequest(name, 0, {1, 1}, 0)).status().code(),
            absl::StatusCode::kFailedPrecondition);
  EXPECT_EQ(Step(name), 2);
  EXPECT_EQ(BeliefValue(name), 4.0);
}

TEST_F(SessionManagerTest, BadUpdatesAreInvalidArgumentAndLeaveTheBelief) {
  const std::string name = Create();
  ASSERT_TRUE(Update(UpdateRequest(name, 0, {1, 1}, 0)).ok());
  struct Case {
    v1::UpdateBeliefRequest request;
    std::string field;
  };
  std::vector<Case> cases;
  cases.push_back({UpdateRequest(name, 3, {1, 1}, 1), "action"});
  cases.push_back({UpdateRequest(name, -1, {1, 1}, 1), "action"});
  cases.push_back({UpdateRequest(name, 0, {1}, 1), "observation"});
  cases.push_back({UpdateRequest(name, 0, {1, 1, 1}, 1), "observation"});
  cases.push_back({UpdateRequest(name, 0, {1, std::nan("")}, 1), "observation[1]"});
  cases.push_back({UpdateRequest(name, 0, {HUGE_VAL, 1}, 1), "observation[0]"});
  cases.push_back({UpdateRequest(name, 0, {1, 1}, std::nullopt), "expected_step"});
  cases.push_back({UpdateRequest(name, 0, {1, 1}, -2), "expected_step"});
  v1::UpdateBeliefRequest no_action = UpdateRequest(name, 0, {1, 1}, 1);
  no_action.clear_action();
  cases.push_back({no_action, "action"});
  for (const Case& c : cases) {
    absl::StatusOr<v1::UpdateBeliefResponse> result = Update(c.request);
    EXPECT_EQ(result.status().code(), absl::StatusCode::kInvalidArgument)
        << c.request.ShortDebugString();
    EXPECT_THAT(std::string(result.status().message()), ::testing::StartsWith(c.field));
  }
  EXPECT_EQ(Step(name), 1);
  EXPECT_EQ(BeliefValue(name), 2.0);
}

TEST_F(SessionManagerTest, UnknownAndMalformedNames) {
  EXPECT_EQ(Update(UpdateRequest("sessions/nobody", 0, {1, 1}, 0)).status().code(),
            absl::StatusCode::kNotFound);
  EXPECT_EQ(Plan("sessions/nobody").status().code(), absl::StatusCode::kNotFound);
  EXPECT_EQ(Plan("nobody").status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_EQ(Plan("").status().code(), absl::StatusCode::kInvalidArgument);
}

TEST_F(SessionManagerTest, PlanRequestFieldsAreChecked) {
  const std::string name = Create();
  v1::PlanRequest request;
  request.set_name(name);
  request.mutable_budget()->set_seconds(-1);
  absl::StatusOr<v1::PlanResponse> negative = Await<v1::PlanResponse>(
      [&](Reply<v1::PlanResponse> reply) { manager_->Plan(request, {}, reply); });
  EXPECT_EQ(negative.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(negative.status().message()), ::testing::StartsWith("budget"));
  request.clear_budget();
  request.set_max_iterations(-1);
  absl::StatusOr<v1::PlanResponse> negative_cap = Await<v1::PlanResponse>(
      [&](Reply<v1::PlanResponse> reply) { manager_->Plan(request, {}, reply); });
  EXPECT_EQ(negative_cap.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(negative_cap.status().message()),
              ::testing::StartsWith("max_iterations: must be in [0, "));
}

TEST_F(SessionManagerTest, BudgetIsCappedByTheServerAndReported) {
  SessionLimits limits;
  limits.workers = 1;
  limits.max_budget = absl::Milliseconds(20);
  limits.session_idle_ttl = absl::ZeroDuration();
  StartManager(limits);
  const std::string name = Create();
  absl::StatusOr<v1::PlanResponse> planned = Plan(name, {}, absl::Milliseconds(500));
  ASSERT_TRUE(planned.ok()) << planned.status();
  EXPECT_EQ(planned->statistics().effective_budget().nanos(), 20000000);
}

TEST_F(SessionManagerTest, DeadlineTooCloseForTheMarginIsDeadlineExceeded) {
  const std::string name = Create();
  CallContext call;
  call.deadline = absl::Now() + absl::Milliseconds(1);  // inside the 5 ms margin
  EXPECT_EQ(Plan(name, call).status().code(), absl::StatusCode::kDeadlineExceeded);
}

TEST_F(SessionManagerTest, SessionCapIsResourceExhausted) {
  SessionLimits limits;
  limits.workers = 1;
  limits.max_sessions = 2;
  limits.session_idle_ttl = absl::ZeroDuration();
  StartManager(limits);
  Create();
  Create();
  v1::CreateSessionRequest request;
  absl::StatusOr<v1::Session> third = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager_->CreateSession(request, {}, reply); });
  EXPECT_EQ(third.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(third.status().message()), HasSubstr("--max-sessions"));
}

// Sessions are admitted against the memory budget, refused with
// RESOURCE_EXHAUSTED naming it when they do not fit, and a delete or an
// eviction gives the memory back. The sessions of one map share its
// cost-to-go field, which the budget counts once.
TEST_F(SessionManagerTest, MemoryBudgetAdmitsWhatFitsAndDeletesGiveItBack) {
  const AgentMemoryEstimate memory = EstimateAgentMemory(AgentConfig());  // RBPF, 100 particles
  ASSERT_GT(memory.table_bytes, memory.own_bytes);  // the canonical map's field
  const int64_t per_session = memory.total();
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::ZeroDuration();
  // The field once and three sessions and a half: counted each with its own
  // field, not even two would fit.
  limits.session_memory_budget_bytes =
      memory.table_bytes + 3 * memory.own_bytes + memory.own_bytes / 2;
  ASSERT_LT(limits.session_memory_budget_bytes, 2 * per_session);
  StartManager(limits);
  const std::string first = Create();
  Create();
  Create();
  v1::CreateSessionRequest request;
  absl::StatusOr<v1::Session> fourth = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager_->CreateSession(request, {}, reply); });
  EXPECT_EQ(fourth.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(fourth.status().message()),
              ::testing::StartsWith("session_config: a session of 100 rbpf particles needs about"));
  EXPECT_THAT(std::string(fourth.status().message()), HasSubstr("--session-memory-budget-mib"));
  EXPECT_EQ(manager_->session_count().value_or(-1), 3);

  v1::DeleteSessionRequest remove;
  remove.set_name(first);
  ASSERT_TRUE(manager_->DeleteSession(remove).ok());
  EXPECT_EQ(manager_->DeleteSession(remove).code(), absl::StatusCode::kNotFound);  // no double give-back
  Create();  // fits again
  absl::StatusOr<v1::Session> over = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager_->CreateSession(request, {}, reply); });
  EXPECT_EQ(over.status().code(), absl::StatusCode::kResourceExhausted);

  // A session larger than the whole budget is refused even on an empty server
  // (a budget of two default sessions: 20,000 particles need more than that,
  // the model's own bytes being the same in both).
  AgentConfig large_config;
  large_config.rbpf.num_particles = 20000;
  ASSERT_GT(EstimatedAgentMemoryBytes(large_config), 2 * per_session);
  limits.session_memory_budget_bytes = 2 * per_session;
  StartManager(limits);
  v1::CreateSessionRequest large;
  large.mutable_session_config()->mutable_filter()->set_particles(20000);
  absl::StatusOr<v1::Session> refused = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager_->CreateSession(large, {}, reply); });
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(std::string(refused.status().message()), HasSubstr("20000 rbpf particles"));
  EXPECT_TRUE(Await<v1::Session>([&](Reply<v1::Session> reply) {
                manager_->CreateSession(request, {}, reply);
              }).ok());
}

TEST_F(SessionManagerTest, CallsOnOneSessionNeverOverlap) {
  const std::string name = Create();
  hooks_->plan_uses_whole_budget = true;
  constexpr int kCalls = 8;
  std::vector<std::unique_ptr<PendingReply<v1::PlanResponse>>> plans;
  std::vector<std::unique_ptr<PendingReply<v1::UpdateBeliefResponse>>> updates;
  for (int i = 0; i < kCalls; ++i) {
    v1::PlanRequest plan;
    plan.set_name(name);
    plan.mutable_budget()->set_nanos(2000000);
    plans.push_back(std::make_unique<PendingReply<v1::PlanResponse>>());
    manager_->Plan(plan, {}, plans.back()->callback());
    updates.push_back(std::make_unique<PendingReply<v1::UpdateBeliefResponse>>());
    manager_->UpdateBelief(UpdateRequest(name, 0, {1, 0}, i), {}, updates.back()->callback());
  }
  for (int i = 0; i < kCalls; ++i) {
    absl::StatusOr<v1::PlanResponse> planned = plans[i]->Wait();
    ASSERT_TRUE(planned.ok()) << planned.status();
    // Arrival order is kept: plan i comes after update i − 1 and before update i.
    EXPECT_EQ(planned->step(), i);
    ASSERT_TRUE(updates[i]->Wait().ok());
  }
  EXPECT_EQ(hooks_->max_plans_running.load(), 1);
  EXPECT_EQ(Step(name), kCalls);
}

TEST_F(SessionManagerTest, DifferentSessionsPlanInParallel) {
  const std::string a = Create();
  const std::string b = Create();
  // Each plan waits until both are running: serialized, they would never meet.
  std::atomic<int> arrived{0};
  testing::Notification both;
  std::atomic<bool> met{true};
  hooks_->on_plan = [&](int64_t) {
    if (++arrived == 2) both.Notify();
    if (!both.WaitForNotificationWithTimeout(testing::kHangTimeout)) met = false;
  };
  PendingReply<v1::PlanResponse> first;
  PendingReply<v1::PlanResponse> second;
  v1::PlanRequest request;
  request.set_name(a);
  manager_->Plan(request, {}, first.callback());
  request.set_name(b);
  manager_->Plan(request, {}, second.callback());
  EXPECT_TRUE(first.Wait().ok());
  EXPECT_TRUE(second.Wait().ok());
  EXPECT_TRUE(met.load());
  EXPECT_EQ(hooks_->max_plans_running.load(), 2);
}

// A call without a deadline may wait at most --max-queue-wait: behind a
// flood of long deadline-less plans, further ones are refused at once, so
// that a caller with a deadline is not locked out for the whole flood.
TEST_F(SessionManagerTest, ACallWithoutADeadlineWaitsAtMostTheMaxQueueWait) {
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::ZeroDuration();
  limits.max_queue_wait = absl::Milliseconds(500);
  StartManager(limits);
  hooks_->plan_uses_whole_budget = true;
  testing::Notification first_plan_running;
  std::atomic<bool> notified{false};
  hooks_->on_plan = [&](int64_t) {
    if (!notified.exchange(true)) first_plan_running.Notify();
  };
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  v1::PlanRequest request;
  request.mutable_budget()->set_seconds(2);
  // The first runs (2 s on the only worker); every later one would wait
  // about 2 s or more, over the 500 ms allowed: refused before Plan() returns.
  std::vector<std::string> names;
  for (int i = 0; i < 5; ++i) names.push_back(Create());
  std::vector<std::unique_ptr<PendingReply<v1::PlanResponse>>> flood;
  for (int i = 0; i < 5; ++i) {
    request.set_name(names[i]);
    flood.push_back(std::make_unique<PendingReply<v1::PlanResponse>>());
    manager_->Plan(request, CallContext{absl::InfiniteFuture(), cancel, "client", {}},
                   flood.back()->callback());
  }
  EXPECT_FALSE(flood[0]->done());
  for (int i = 1; i < 5; ++i) {
    ASSERT_TRUE(flood[i]->done()) << i;
    const absl::Status refused = flood[i]->Wait().status();
    EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted);
    EXPECT_NE(refused.message().find("--max-queue-wait"), absl::string_view::npos)
        << refused.message();
  }
  // A caller with a deadline that allows for the running plan is served.
  PendingReply<v1::PlanResponse> patient;
  request.set_name(names[1]);
  request.mutable_budget()->set_seconds(0);
  request.mutable_budget()->set_nanos(10000000);
  manager_->Plan(request, CallContext{absl::Now() + absl::Seconds(30), nullptr, "client", {}},
                 patient.callback());
  ASSERT_TRUE(first_plan_running.WaitForNotificationWithTimeout(testing::kHangTimeout));
  cancel->store(true);
  EXPECT_TRUE(flood[0]->Wait().ok());
  EXPECT_TRUE(patient.Wait().ok());
}

// Fair shares between callers: a deadline-less flood of long plans from one
// caller, all admitted, delays another caller's plan by at most the plan
// running when it comes (one worker), not by the flood's backlog.
TEST_F(SessionManagerTest, AFloodFromOneCallerDelaysAnotherByAtMostTheRunningCall) {
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::ZeroDuration();
  limits.max_queue_wait = absl::Seconds(30);  // every flood plan admitted
  StartManager(limits);
  hooks_->plan_uses_whole_budget = true;
  constexpr int kFlood = 8;
  std::vector<std::string> names;
  for (int i = 0; i < kFlood; ++i) names.push_back(Create());
  const std::string victim_session = Create();
  testing::Notification flood_running;
  std::atomic<bool> notified{false};
  hooks_->on_plan = [&](int64_t) {
    if (!notified.exchange(true)) flood_running.Notify();
  };
  v1::PlanRequest request;
  request.mutable_budget()->set_nanos(200000000);
  std::vector<std::unique_ptr<PendingReply<v1::PlanResponse>>> flood;
  for (const std::string& name : names) {
    request.set_name(name);
    flood.push_back(std::make_unique<PendingReply<v1::PlanResponse>>());
    manager_->Plan(request, CallContext{absl::InfiniteFuture(), nullptr, "flood", {}},
                   flood.back()->callback());
  }
  ASSERT_TRUE(flood_running.WaitForNotificationWithTimeout(testing::kHangTimeout));
  // 7 × 200 ms are queued, 1.4 s: in arrival order this call would be
  // refused for its 1 s deadline; in fair order it is next.
  absl::StatusOr<v1::PlanResponse> victim =
      Plan(victim_session, CallContext{absl::Now() + absl::Seconds(1), nullptr, "victim", {}},
           absl::Milliseconds(10));
  ASSERT_TRUE(victim.ok()) << victim.status();
  int flood_answered = 0;
  for (const auto& reply : flood) flood_answered += reply->done() ? 1 : 0;
  EXPECT_LE(flood_answered, 1) << "the victim waited for the flood's backlog";
  for (const auto& reply : flood) EXPECT_TRUE(reply->Wait().ok());
}

TEST_F(SessionManagerTest, OverloadIsRefusedAtOnce) {
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::ZeroDuration();
  StartManager(limits);
  const std::string busy = Create();
  const std::string other = Create();
  hooks_->plan_uses_whole_budget = true;
  testing::Notification long_plan_running;
  hooks_->on_plan = [&](int64_t) { long_plan_running.Notify(); };
  // Occupies the only worker for 2 s (cancelled at the end of the test).
  auto cancel = std::make_shared<std::atomic<bool>>(false);
  PendingReply<v1::PlanResponse> long_plan;
  v1::PlanRequest request;
  request.set_name(busy);
  request.mutable_budget()->set_seconds(2);
  manager_->Plan(request, CallContext{absl::InfiniteFuture(), cancel, "client", {}},
                 long_plan.callback());

  // Needs to start within ~200 ms: the estimate says 2 s. Refused before
  // Plan() even returns.
  PendingReply<v1::PlanResponse> refused;
  request.set_name(other);
  request.mutable_budget()->set_seconds(0);
  request.mutable_budget()->set_nanos(50000000);
  manager_->Plan(request, CallContext{absl::Now() + absl::Milliseconds(200), nullptr, "client", {}},
                 refused.callback());
  EXPECT_TRUE(refused.done());
  EXPECT_EQ(refused.Wait().status().code(), absl::StatusCode::kResourceExhausted);

  // Cancelled once it runs: it stops early and answers what it found.
  ASSERT_TRUE(long_plan_running.WaitForNotificationWithTimeout(testing::kHangTimeout));
  cancel->store(true);
  absl::StatusOr<v1::PlanResponse> stopped = long_plan.Wait();
  ASSERT_TRUE(stopped.ok()) << stopped.status();
  EXPECT_EQ(stopped->statistics().stop_reason(), v1::PLAN_STOP_REASON_CANCELLED);
}

TEST_F(SessionManagerTest, ClosedLoopClientAtCapacityIsNeverRefused) {
  // One worker, one session, and a client that asks for the next plan the
  // moment it has the answer, with a deadline that leaves room for the plan
  // and the margin but not for queueing behind a whole plan: the call it was
  // just answered must no longer count against it (the load test's closed
  // loop at 1x capacity, where these were once refused).
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::ZeroDuration();
  StartManager(limits);
  const std::string name = Create();
  hooks_->plan_uses_whole_budget = true;
  constexpr absl::Duration kBudget = absl::Milliseconds(40);
  constexpr int kCalls = 10;
  std::mutex mutex;
  std::vector<absl::Status> answers;
  testing::Notification all_answered;
  std::function<void()> call_next = [&] {
    v1::PlanRequest request;
    request.set_name(name);
    request.mutable_budget()->set_nanos(static_cast<int32_t>(absl::ToInt64Nanoseconds(kBudget)));
    const CallContext call{absl::Now() + limits.deadline_margin + kBudget, nullptr, "client", {}};
    manager_->Plan(request, call, [&](absl::StatusOr<v1::PlanResponse> answer) {
      size_t answered;
      {
        std::lock_guard lock(mutex);
        answers.push_back(answer.status());
        answered = answers.size();
      }
      if (answered == kCalls) {
        all_answered.Notify();
      } else {
        call_next();  // from inside the answer, as a client on loopback
      }
    });
  };
  call_next();
  ASSERT_TRUE(all_answered.WaitForNotificationWithTimeout(testing::kHangTimeout));
  std::lock_guard lock(mutex);
  for (const absl::Status& status : answers) EXPECT_TRUE(status.ok()) << status;
}

TEST_F(SessionManagerTest, MeasuredPlanTimeReplacesTheBudgetInAdmission) {
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::ZeroDuration();
  StartManager(limits);
  const std::string fresh = Create();
  const std::string measured = Create();
  constexpr int64_t kCap = 50;
  // Stops on its iteration cap: its time is known.
  ASSERT_TRUE(Plan(measured, {}, std::nullopt, kCap).ok());

  // Hold the only worker so that the calls below queue up.
  testing::Notification release;
  testing::Notification entered;
  std::atomic<bool> blocked_once{false};
  hooks_->on_plan = [&](int64_t) {
    if (blocked_once.exchange(true)) return;  // only the first plan blocks
    entered.Notify();
    release.WaitForNotificationWithTimeout(testing::kHangTimeout);
  };
  const std::string blocker = Create();
  PendingReply<v1::PlanResponse> blocking;
  v1::PlanRequest request;
  request.set_name(blocker);
  request.mutable_budget()->set_nanos(1000000);  // charged 1 ms
  manager_->Plan(request, {}, blocking.callback());
  ASSERT_TRUE(entered.WaitForNotificationWithTimeout(testing::kHangTimeout));

  // A cap and no budget: each plan may take up to deadline − margin (~1 s).
  const CallContext due_in_a_second{absl::Now() + absl::Seconds(1), nullptr, "client", {}};
  request.clear_budget();
  request.set_max_iterations(kCap);
  // With a measured plan time, several queued plans fit before the deadline.
  request.set_name(measured);
  std::vector<std::unique_ptr<PendingReply<v1::PlanResponse>>> queued;
  for (int i = 0; i < 3; ++i) {
    queued.push_back(std::make_unique<PendingReply<v1::PlanResponse>>());
    manager_->Plan(request, due_in_a_second, queued.back()->callback());
    EXPECT_FALSE(queued.back()->done());
  }
  // Without a cap, a plan counts at its whole budget: after one such plan
  // on a session, a second cannot start in time.
  request.set_name(fresh);
  request.clear_max_iterations();
  request.mutable_budget()->set_nanos(900000000);
  PendingReply<v1::PlanResponse> fresh_first;
  PendingReply<v1::PlanResponse> fresh_second;
  manager_->Plan(request, due_in_a_second, fresh_first.callback());
  EXPECT_FALSE(fresh_first.done());
  manager_->Plan(request, due_in_a_second, fresh_second.callback());
  EXPECT_TRUE(fresh_second.done());
  EXPECT_EQ(fresh_second.Wait().status().code(), absl::StatusCode::kResourceExhausted);
  release.Notify();
  EXPECT_TRUE(blocking.Wait().ok());
  EXPECT_TRUE(fresh_first.Wait().ok());
  for (auto& pending : queued) EXPECT_TRUE(pending->Wait().ok());
}

TEST_F(SessionManagerTest, CallQueuedBehindADeleteFindsTheSessionGone) {
  const std::string name = Create();
  testing::Notification release;
  testing::Notification entered;
  hooks_->on_plan = [&](int64_t) {
    entered.Notify();
    release.WaitForNotificationWithTimeout(testing::kHangTimeout);
  };
  PendingReply<v1::PlanResponse> running;
  v1::PlanRequest request;
  request.set_name(name);
  manager_->Plan(request, {}, running.callback());
  ASSERT_TRUE(entered.WaitForNotificationWithTimeout(testing::kHangTimeout));
  PendingReply<v1::UpdateBeliefResponse> queued;
  manager_->UpdateBelief(UpdateRequest(name, 0, {1, 1}, 0), {}, queued.callback());
  v1::DeleteSessionRequest remove;
  remove.set_name(name);
  ASSERT_TRUE(manager_->DeleteSession(remove).ok());
  release.Notify();
  EXPECT_TRUE(running.Wait().ok());  // already running: it finishes
  EXPECT_EQ(queued.Wait().status().code(), absl::StatusCode::kNotFound);
}

TEST_F(SessionManagerTest, OneStreamPerSession) {
  const std::string name = Create();
  EXPECT_TRUE(manager_->AttachStream(name).ok());
  absl::Status second = manager_->AttachStream(name);
  EXPECT_EQ(second.code(), absl::StatusCode::kFailedPrecondition);
  EXPECT_THAT(std::string(second.message()), HasSubstr("already has an active Run stream"));
  manager_->DetachStream(name, /*delete_session=*/false);
  EXPECT_TRUE(manager_->AttachStream(name).ok());
  manager_->DetachStream(name, /*delete_session=*/true);
  EXPECT_EQ(manager_->session_count().value_or(-1), 0);
  EXPECT_EQ(manager_->AttachStream(name).code(), absl::StatusCode::kNotFound);
}

TEST_F(SessionManagerTest, UpdateAndPlanIsOneStepThenAPlanFromIt) {
  const std::string name = Create();
  UpdateInput update;
  update.action = 1;
  update.observation = {1, 2};
  absl::StatusOr<v1::RunResponse> response =
      Await<v1::RunResponse>([&](Reply<v1::RunResponse> reply) {
        manager_->UpdateAndPlan(name, update, PlanInput{}, {}, reply);
      });
  ASSERT_TRUE(response.ok()) << response.status();
  EXPECT_EQ(response->update().step(), 1);
  EXPECT_EQ(response->plan().step(), 1);
  EXPECT_EQ(response->plan().action(), 1);
  // A bad observation: the stream's error, nothing applied.
  update.observation = {1};
  response = Await<v1::RunResponse>([&](Reply<v1::RunResponse> reply) {
    manager_->UpdateAndPlan(name, update, PlanInput{}, {}, reply);
  });
  EXPECT_EQ(response.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(std::string(response.status().message()), ::testing::StartsWith("step.observation"));
  EXPECT_EQ(Step(name), 1);
}

TEST_F(SessionManagerTest, IdleSessionsAreEvictedButNotAttachedOnes) {
  SessionLimits limits;
  limits.workers = 1;
  limits.session_idle_ttl = absl::Hours(1);  // the evictor thread never fires in the test
  // The manager's clock: the sessions' last use is its time, and two hours
  // pass without waiting them.
  ManualClock& clock = manual_clock_;
  manager_ = std::make_unique<SessionManager>(limits, std::make_shared<InMemorySessionStore>(),
                                              FakeAgentFactory(hooks_), nullptr, &clock);
  const std::string idle = Create();
  const std::string streamed = Create();
  ASSERT_TRUE(manager_->AttachStream(streamed).ok());
  EXPECT_EQ(manager_->EvictIdleSessions(clock.Now()), 0);  // not idle long enough
  clock.Advance(absl::Minutes(59));
  EXPECT_EQ(manager_->EvictIdleSessions(clock.Now()), 0);
  clock.Advance(absl::Hours(1));
  EXPECT_EQ(manager_->EvictIdleSessions(clock.Now()), 1);
  v1::GetSessionRequest get;
  get.set_name(idle);
  EXPECT_EQ(manager_->GetSession(get).status().code(), absl::StatusCode::kNotFound);
  get.set_name(streamed);
  EXPECT_TRUE(manager_->GetSession(get).ok());
}

TEST_F(SessionManagerTest, ListSessionsPages) {
  for (int i = 0; i < 5; ++i) Create();
  v1::ListSessionsRequest request;
  request.set_page_size(2);
  std::vector<std::string> names;
  for (int page = 0; page < 10; ++page) {
    absl::StatusOr<v1::ListSessionsResponse> response = manager_->ListSessions(request);
    ASSERT_TRUE(response.ok()) << response.status();
    for (const v1::Session& session : response->sessions()) names.push_back(session.name());
    if (response->next_page_token().empty()) break;
    request.set_page_token(response->next_page_token());
  }
  EXPECT_EQ(names.size(), 5u);
  EXPECT_TRUE(std::is_sorted(names.begin(), names.end()));
  request.set_page_token("garbage!");
  EXPECT_EQ(manager_->ListSessions(request).status().code(), absl::StatusCode::kInvalidArgument);
  request.clear_page_token();
  request.set_page_size(-1);
  EXPECT_EQ(manager_->ListSessions(request).status().code(), absl::StatusCode::kInvalidArgument);
}

}  // namespace
}  // namespace rbplan::server
