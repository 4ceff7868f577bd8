#include "server/scheduling/fair_queue.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"

namespace rbplan::server {
namespace {

const absl::Time kStart = absl::FromUnixSeconds(1000);
constexpr absl::Time kNever = absl::InfiniteFuture();

absl::Duration Ms(int64_t ms) { return absl::Milliseconds(ms); }

FairQueue::Work NoWork() {
  return [](absl::Duration) { return std::function<void()>(); };
}

FairQueue::Limits Workers(int workers) {
  FairQueue::Limits limits;
  limits.workers = workers;
  return limits;
}

// Adds a call that must succeed; its id.
uint64_t AddOk(FairQueue& queue, const std::string& caller, const std::string& session,
               absl::Duration cost, absl::Time now = kStart) {
  absl::StatusOr<FairQueue::Admitted> admitted =
      queue.Add(caller, session, cost, kNever, now, NoWork());
  EXPECT_TRUE(admitted.ok()) << admitted.status();
  return admitted.ok() ? admitted->id : 0;
}

struct Started {
  uint64_t id;
  std::string session;
  absl::Time at;
};

// Runs the queue on `workers` simulated workers from `start` until it is
// empty or `until`: a free worker takes the next call (PopNext) at once, and
// a call holds its worker for `took(id)`. The calls in the order they
// started.
template <typename Took>
std::vector<Started> Simulate(FairQueue& queue, int workers, absl::Time start, absl::Time until,
                              Took took) {
  using Finish = std::pair<absl::Time, uint64_t>;
  std::priority_queue<Finish, std::vector<Finish>, std::greater<>> running;
  std::vector<Started> started;
  absl::Time now = start;
  int idle = workers;
  while (now < until) {
    for (; idle > 0; --idle) {
      std::optional<FairQueue::Dispatched> call = queue.PopNext(now);
      if (!call.has_value()) break;
      started.push_back({call->id, call->session, now});
      running.emplace(now + took(call->id), call->id);
    }
    if (running.empty()) break;
    const auto [at, id] = running.top();
    running.pop();
    now = at;
    queue.Finish(id, now);
    ++idle;
  }
  return started;
}

// Every call takes exactly its cost.
std::vector<Started> SimulateAtCost(FairQueue& queue, int workers,
                                    const std::map<uint64_t, absl::Duration>& cost,
                                    absl::Time until = kNever) {
  return Simulate(queue, workers, kStart, until, [&](uint64_t id) { return cost.at(id); });
}

// Room for long backlogs: no per-caller bound in the way.
FairQueue::Limits Roomy(int workers) {
  FairQueue::Limits limits = Workers(workers);
  limits.max_queued_calls_per_caller = 1000;
  return limits;
}

// Calls added to a queue, with their costs and callers.
struct Backlog {
  std::map<uint64_t, absl::Duration> cost;
  std::map<uint64_t, std::string> caller_of;

  // `count` calls of `each` from `caller`, on `session` (or, when empty, a
  // session of their own each).
  void Add(FairQueue& queue, const std::string& caller, const std::string& session,
           absl::Duration each, int count, absl::Time now = kStart) {
    for (int i = 0; i < count; ++i) {
      const uint64_t id = AddOk(
          queue, caller, session.empty() ? absl::StrCat(caller, cost.size()) : session, each, now);
      cost[id] = each;
      caller_of[id] = caller;
    }
  }
};

// ---- bounds -----------------------------------------------------------------

// A bounded queue: past max_queued_calls queued-or-running calls a call is
// refused whatever its deadline, and a finished call makes room.
TEST(FairQueueTest, AFullQueueRefusesAtOnceAndAFinishedCallMakesRoom) {
  FairQueue::Limits limits = Workers(1);
  limits.max_queued_calls = 3;
  FairQueue queue(limits);
  for (int i = 0; i < 3; ++i) AddOk(queue, absl::StrCat("caller", i), absl::StrCat("s", i), Ms(1));
  absl::StatusOr<FairQueue::Admitted> full =
      queue.Add("late", "s9", Ms(1), kNever, kStart, NoWork());
  EXPECT_EQ(full.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(full.status().message().find("--max-queued-calls"), absl::string_view::npos)
      << full.status().message();
  std::optional<FairQueue::Dispatched> first = queue.PopNext(kStart);
  ASSERT_TRUE(first.has_value());
  queue.Finish(first->id, kStart + Ms(1));
  EXPECT_TRUE(queue.Add("late", "s9", Ms(1), kNever, kStart, NoWork()).ok());
}

// One client cannot fill the queue for everyone: past its own bound its calls
// are refused, and another client's are still admitted.
TEST(FairQueueTest, OneCallerCannotFillTheQueue) {
  FairQueue::Limits limits = Workers(1);
  limits.max_queued_calls = 10;
  limits.max_queued_calls_per_caller = 4;
  FairQueue queue(limits);
  for (int i = 0; i < 4; ++i) AddOk(queue, "flood", absl::StrCat("f", i), Ms(1));
  absl::StatusOr<FairQueue::Admitted> refused =
      queue.Add("flood", "f9", Ms(1), kNever, kStart, NoWork());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(refused.status().message().find("--max-queued-calls-per-caller"),
            absl::string_view::npos)
      << refused.status().message();
  EXPECT_TRUE(queue.Add("other", "o1", Ms(1), kNever, kStart, NoWork()).ok());
  EXPECT_EQ(queue.outstanding(), 5);  // refusals reserve nothing
}

// ---- the estimate -------------------------------------------------------------

TEST(FairQueueTest, IdleWorkersMeanNoWait) {
  FairQueue queue(Workers(2));
  EXPECT_EQ(queue.EstimatedWait(kStart), absl::ZeroDuration());
  absl::StatusOr<FairQueue::Admitted> a = queue.Add("a", "s1", Ms(100), kNever, kStart, NoWork());
  ASSERT_TRUE(a.ok());
  EXPECT_EQ(a->estimated_wait, absl::ZeroDuration());
  EXPECT_TRUE(a->session_became_ready);
  ASSERT_TRUE(queue.PopNext(kStart).has_value());
  // One worker is still free.
  EXPECT_EQ(queue.EstimatedWait(kStart), absl::ZeroDuration());
}

// A caller's own queued work is spread over the workers as they free up;
// another caller, whose turn comes first, waits only for a worker.
TEST(FairQueueTest, OwnQueuedWorkDelaysACallerAndNotTheOthers) {
  FairQueue queue(Workers(2));
  AddOk(queue, "a", "s1", Ms(100));
  AddOk(queue, "a", "s2", Ms(300));
  ASSERT_TRUE(queue.PopNext(kStart).has_value());
  ASSERT_TRUE(queue.PopNext(kStart).has_value());
  // Both workers busy: the next call starts when the 100 ms one ends.
  EXPECT_EQ(queue.EstimatedWait(kStart), Ms(100));
  absl::StatusOr<FairQueue::Admitted> third =
      queue.Add("a", "s3", Ms(50), kNever, kStart, NoWork());
  ASSERT_TRUE(third.ok());
  EXPECT_EQ(third->estimated_wait, Ms(100));
  // a's next call: after s3's 50 ms on the first worker to free up.
  absl::StatusOr<FairQueue::Admitted> fourth =
      queue.Add("a", "s4", Ms(10), kNever, kStart, NoWork());
  ASSERT_TRUE(fourth.ok());
  EXPECT_EQ(fourth->estimated_wait, Ms(150));
  // A new caller goes before a's queued calls (a is 400 ms ahead in virtual
  // time): it waits only for the first worker.
  EXPECT_EQ(queue.EstimatedWait(kStart), Ms(100));
  // Time passes: the remaining costs shrink.
  EXPECT_EQ(queue.EstimatedWait(kStart + Ms(40)), Ms(60));
}

TEST(FairQueueTest, RefusesWorkThatCannotStartInTime) {
  FairQueue queue(Workers(1));
  AddOk(queue, "a", "s1", Ms(500));
  ASSERT_TRUE(queue.PopNext(kStart).has_value());
  absl::StatusOr<FairQueue::Admitted> late =
      queue.Add("b", "s2", Ms(10), kStart + Ms(200), kStart, NoWork());
  ASSERT_FALSE(late.ok());
  EXPECT_EQ(late.status().code(), absl::StatusCode::kResourceExhausted);
  EXPECT_NE(late.status().message().find("would wait about 500ms"), absl::string_view::npos)
      << late.status().message();
  EXPECT_EQ(queue.outstanding(), 1);
  EXPECT_TRUE(queue.Add("b", "s2", Ms(10), kStart + Ms(600), kStart, NoWork()).ok());
}

// A call waits for its session's earlier calls even with idle workers.
TEST(FairQueueTest, SessionBacklogDelaysEvenWithIdleWorkers) {
  FairQueue queue(Workers(4));
  AddOk(queue, "a", "s", Ms(250));
  ASSERT_TRUE(queue.PopNext(kStart).has_value());
  absl::StatusOr<FairQueue::Admitted> refused =
      queue.Add("b", "s", Ms(10), kStart + Ms(100), kStart, NoWork());
  EXPECT_EQ(refused.status().code(), absl::StatusCode::kResourceExhausted);
  absl::StatusOr<FairQueue::Admitted> admitted =
      queue.Add("b", "s", Ms(10), kStart + Ms(300), kStart, NoWork());
  ASSERT_TRUE(admitted.ok());
  EXPECT_EQ(admitted->estimated_wait, Ms(250));
  EXPECT_FALSE(admitted->session_became_ready);
  // No worker may take it while the session's call runs.
  EXPECT_FALSE(queue.PopNext(kStart).has_value());
}

TEST(FairQueueTest, FinishedAndOverrunningCallsFreeTheirWorker) {
  FairQueue queue(Workers(1));
  AddOk(queue, "a", "s", Ms(1000));
  std::optional<FairQueue::Dispatched> call = queue.PopNext(kStart);
  ASSERT_TRUE(call.has_value());
  EXPECT_EQ(queue.EstimatedWait(kStart), Ms(1000));
  EXPECT_EQ(queue.EstimatedWait(kStart + Ms(1250)), absl::ZeroDuration());  // overran
  EXPECT_FALSE(queue.Finish(call->id, kStart + Ms(10)));                    // stopped early (cap)
  EXPECT_EQ(queue.EstimatedWait(kStart + Ms(10)), absl::ZeroDuration());
  EXPECT_EQ(queue.outstanding(), 0);
  EXPECT_TRUE(queue.SessionIdle("s"));
}

// ---- the order ------------------------------------------------------------------

// A caller with one call does not wait behind another's backlog of many
// sessions: it goes second.
TEST(FairQueueTest, ALightCallerGoesBeforeAHeavyCallersBacklog) {
  FairQueue queue(Workers(1));
  std::map<uint64_t, absl::Duration> cost;
  for (int i = 0; i < 5; ++i) cost[AddOk(queue, "a", absl::StrCat("a", i), Ms(10))] = Ms(10);
  const uint64_t light = AddOk(queue, "b", "b0", Ms(10));
  cost[light] = Ms(10);
  const std::vector<Started> order = SimulateAtCost(queue, 1, cost);
  ASSERT_EQ(order.size(), 6u);
  EXPECT_EQ(order[1].id, light);
  EXPECT_EQ(order[1].at, kStart + Ms(10));
}

// One caller's calls on several sessions run in its arrival order (a later
// one does not overtake an earlier one that can run).
TEST(FairQueueTest, OneCallersCallsRunInArrivalOrder) {
  FairQueue queue(Workers(1));
  std::map<uint64_t, absl::Duration> cost;
  std::vector<uint64_t> added;
  for (const char* session : {"s1", "s1", "s2", "s1", "s3", "s2"}) {
    added.push_back(AddOk(queue, "a", session, Ms(5)));
    cost[added.back()] = Ms(5);
  }
  std::vector<uint64_t> order;
  for (const Started& started : SimulateAtCost(queue, 1, cost)) order.push_back(started.id);
  EXPECT_EQ(order, added);
}

// A session's calls keep their arrival order whoever sends them.
TEST(FairQueueTest, ASessionsCallsRunInArrivalOrderAcrossCallers) {
  FairQueue queue(Workers(2));
  std::map<uint64_t, absl::Duration> cost;
  std::vector<uint64_t> on_shared;
  for (int i = 0; i < 6; ++i) {
    const std::string caller = i % 2 == 0 ? "a" : "b";
    on_shared.push_back(AddOk(queue, caller, "shared", Ms(3)));
    cost[on_shared.back()] = Ms(3);
    cost[AddOk(queue, caller, absl::StrCat(caller, i), Ms(7))] = Ms(7);
  }
  std::vector<uint64_t> shared_order;
  absl::Time previous_end = absl::InfinitePast();
  for (const Started& started : SimulateAtCost(queue, 2, cost)) {
    if (started.session != "shared") continue;
    shared_order.push_back(started.id);
    EXPECT_GE(started.at, previous_end) << "two calls of one session overlapped";
    previous_end = started.at + Ms(3);
  }
  EXPECT_EQ(shared_order, on_shared);
}

// The shares are of worker time, not of calls: a caller of 20 ms calls and
// one of 5 ms calls, both always backlogged, each get half of the worker.
TEST(FairQueueTest, BackloggedCallersGetEqualWorkerTime) {
  FairQueue queue(Roomy(1));
  Backlog backlog;
  backlog.Add(queue, "long", "l", Ms(20), 100);
  backlog.Add(queue, "short", "s", Ms(5), 400);
  std::map<std::string, absl::Duration> served;
  const absl::Time until = kStart + absl::Seconds(1);
  for (const Started& started : SimulateAtCost(queue, 1, backlog.cost, until)) {
    if (started.at < until) served[backlog.caller_of[started.id]] += backlog.cost[started.id];
  }
  // Half a second each, to within one call.
  EXPECT_NEAR(absl::ToDoubleMilliseconds(served["long"]), 500, 20);
  EXPECT_NEAR(absl::ToDoubleMilliseconds(served["short"]), 500, 20);
}

// 200 sessions of one caller (Run streams, one step each) and one session of
// another with a long backlog share two workers half and half.
TEST(FairQueueTest, ManySessionsOfOneCallerDoNotOutweighAnotherCaller) {
  FairQueue queue(Roomy(2));
  Backlog backlog;
  backlog.Add(queue, "streams", "", Ms(20), 200);
  backlog.Add(queue, "unary", "u", Ms(20), 100);
  int unary_served = 0;
  const absl::Time until = kStart + absl::Seconds(1);
  for (const Started& started : SimulateAtCost(queue, 2, backlog.cost, until)) {
    if (started.at < until && backlog.caller_of[started.id] == "unary") ++unary_served;
  }
  // 1 s on 2 workers is 100 calls of 20 ms; half are the unary caller's, but
  // its one session runs them one at a time: 50.
  EXPECT_GE(unary_served, 48);
  EXPECT_LE(unary_served, 51);
}

// The charge is corrected to the time a call really took: a caller whose
// calls are priced ten times what they take is not held to a tenth of the
// calls of a caller priced right.
TEST(FairQueueTest, CallersAreChargedWhatTheirCallsTook) {
  FairQueue queue(Roomy(1));
  Backlog backlog;
  backlog.Add(queue, "overpriced", "o", Ms(100), 200);
  backlog.Add(queue, "priced", "p", Ms(10), 200);
  std::map<std::string, int> calls;
  const absl::Time until = kStart + absl::Seconds(1);
  for (const Started& started :
       Simulate(queue, 1, kStart, until, [](uint64_t) { return Ms(10); })) {
    if (started.at < until) ++calls[backlog.caller_of[started.id]];
  }
  EXPECT_NEAR(calls["overpriced"], 50, 2);
  EXPECT_NEAR(calls["priced"], 50, 2);
}

// A caller that comes late starts at the current virtual time: it gets its
// share from then on, not the share it missed, which would lock the others
// out.
TEST(FairQueueTest, ALateCallerGetsItsShareFromThenOnNotTheShareItMissed) {
  FairQueue queue(Roomy(1));
  Backlog backlog;
  backlog.Add(queue, "busy", "b", Ms(10), 100);
  // "busy" runs alone for 500 ms.
  const std::vector<Started> alone = SimulateAtCost(queue, 1, backlog.cost, kStart + Ms(500));
  const absl::Time rejoin = alone.back().at + Ms(10);
  backlog.Add(queue, "idler", "i", Ms(10), 20, rejoin);
  std::vector<std::string> next;
  for (const Started& started :
       Simulate(queue, 1, rejoin, kNever, [&](uint64_t id) { return backlog.cost.at(id); })) {
    if (next.size() < 10) next.push_back(backlog.caller_of[started.id]);
  }
  // Alternating from the rejoin on, not ten of the idler's in a row.
  EXPECT_EQ(std::count(next.begin(), next.end(), "idler"), 5) << absl::StrJoin(next, ",");
}

// The estimate against the order itself. A random backlog of several callers
// (each with its own call cost, 1-50 ms) on two workers, then a probe call;
// the queue then runs (SimulateAtCost) and the probe's start is compared with
// its estimate. `sessions_per_caller` 0: every call of the backlog on a
// session of its own (Run streams, closed-loop clients) and the probe on a
// new one; else each caller's calls on that many sessions (pipelined calls),
// the probe on one of its caller's.
struct EstimateTrial {
  absl::Duration estimated;
  absl::Duration waited;
  absl::Duration max_cost;  // of any caller's calls
  absl::Duration sum_cost;  // of one call of each caller
  int links = 1;            // the probe and the calls queued before it on its session
};

std::vector<EstimateTrial> RunEstimateTrials(int sessions_per_caller, uint32_t seed) {
  std::mt19937 random(seed);
  constexpr int kWorkers = 2;
  constexpr int kCallers = 5;
  std::vector<EstimateTrial> trials;
  for (int trial = 0; trial < 200; ++trial) {
    FairQueue queue(Roomy(kWorkers));
    EstimateTrial result;
    std::vector<absl::Duration> caller_cost;
    for (int c = 0; c < kCallers; ++c) {
      caller_cost.push_back(Ms(std::uniform_int_distribution<int>(1, 50)(random)));
      result.max_cost = std::max(result.max_cost, caller_cost.back());
      result.sum_cost += caller_cost.back();
    }
    int next_session = 0;
    auto session_of = [&](int caller) {
      if (sessions_per_caller == 0) return absl::StrCat("s", next_session++);
      return absl::StrCat("c", caller, "s",
                          std::uniform_int_distribution<int>(0, sessions_per_caller - 1)(random));
    };
    std::map<uint64_t, absl::Duration> cost;
    std::map<std::string, int> calls_on;
    const int backlog = std::uniform_int_distribution<int>(0, 60)(random);
    for (int i = 0; i < backlog; ++i) {
      const int c = std::uniform_int_distribution<int>(0, kCallers - 1)(random);
      const std::string session = session_of(c);
      ++calls_on[session];
      cost[AddOk(queue, absl::StrCat("c", c), session, caller_cost[c])] = caller_cost[c];
    }
    const int c = std::uniform_int_distribution<int>(0, kCallers - 1)(random);
    const std::string session = session_of(c);
    result.links += calls_on[session];
    absl::StatusOr<FairQueue::Admitted> probe =
        queue.Add(absl::StrCat("c", c), session, caller_cost[c], kNever, kStart, NoWork());
    EXPECT_TRUE(probe.ok());
    if (!probe.ok()) return trials;
    cost[probe->id] = caller_cost[c];
    result.estimated = probe->estimated_wait;
    result.waited = absl::InfiniteDuration();
    for (const Started& started : SimulateAtCost(queue, kWorkers, cost)) {
      if (started.id == probe->id) result.waited = started.at - kStart;
    }
    trials.push_back(result);
  }
  return trials;
}

// One call per session: the probe starts no later than the estimate plus one
// call (a worker taken, while the probe's session waited, by a call that
// fair order puts behind it: dispatch is not preemptive), and the estimate
// is no more than one call per caller above its start (the straddling calls
// it counts in full) plus one (the fluid spread).
TEST(FairQueueTest, TheEstimateBoundsTheStartInFairOrder) {
  for (const EstimateTrial& trial : RunEstimateTrials(/*sessions_per_caller=*/0, 20261222)) {
    SCOPED_TRACE(absl::StrCat("estimated ", absl::FormatDuration(trial.estimated), ", waited ",
                              absl::FormatDuration(trial.waited)));
    EXPECT_LE(trial.waited, trial.estimated + trial.max_cost);
    EXPECT_LE(trial.estimated, trial.waited + trial.sum_cost / 2 + trial.max_cost);
  }
}

// Pipelined calls (several queued on one session): the start is still no
// later than the estimate plus one call per call on the session up to the
// probe (each may find the workers taken, non-preemptively, when its turn
// comes); the estimate may be well above it
// (it takes all of the caller's queued work as ahead, though the other
// callers' turns come between its calls in ways it does not model), which
// errs towards refusing.
TEST(FairQueueTest, WithPipelinedCallsTheEstimateErrsTowardsRefusing) {
  for (const EstimateTrial& trial : RunEstimateTrials(/*sessions_per_caller=*/3, 20261223)) {
    SCOPED_TRACE(absl::StrCat("estimated ", absl::FormatDuration(trial.estimated), ", waited ",
                              absl::FormatDuration(trial.waited)));
    EXPECT_LE(trial.waited, trial.estimated + trial.links * trial.max_cost)
        << trial.links << " links";
  }
}

}  // namespace
}  // namespace rbplan::server
