// Many sessions driven at once from many client threads: the schedule must
// keep every session's steps in order and never lose or repeat one. Run under
// ThreadSanitizer by scripts/tsan.sh (8 sessions planning in parallel).

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "core/math/rng.h"
#include "core/models/localization/localization_model.h"
#include "server/store/in_memory_session_store.h"
#include "server/session_manager.h"
#include "tests/server/fake_agent.h"
#include "tests/server/manager_test_util.h"

namespace rbplan::server {
namespace {

using testing::Await;
using testing::UpdateRequest;

constexpr int kSessions = 8;

// The evictor scans every TTL / 4 alongside the clients; a session idles
// only between two calls of its client, far below the TTL. Real agents take
// a 5 s TTL: each builds its model's cost-to-go field when it is made, and
// under ThreadSanitizer eight of them made one after another take longer
// than 1 s, so the first one idled past a 1 s TTL before its client began.
SessionLimits Limits(absl::Duration idle_ttl = absl::Seconds(1)) {
  SessionLimits limits;
  limits.workers = 4;
  limits.session_idle_ttl = idle_ttl;
  return limits;
}

std::string CreateSession(SessionManager& manager, const v1::SessionConfig& config) {
  v1::CreateSessionRequest request;
  *request.mutable_session_config() = config;
  absl::StatusOr<v1::Session> session = Await<v1::Session>(
      [&](Reply<v1::Session> reply) { manager.CreateSession(request, {}, reply); });
  EXPECT_TRUE(session.ok()) << session.status();
  return session.ok() ? session->name() : "";
}

// One client per session: update, plan, read, and a retry of each update.
void DriveSession(SessionManager& manager, const std::string& name, int steps,
                  const std::function<std::vector<double>(int)>& observation_at,
                  std::atomic<int>* failures) {
  for (int step = 0; step < steps; ++step) {
    const v1::UpdateBeliefRequest update =
        UpdateRequest(name, step % 2, observation_at(step), step);
    absl::StatusOr<v1::UpdateBeliefResponse> applied = Await<v1::UpdateBeliefResponse>(
        [&](Reply<v1::UpdateBeliefResponse> reply) { manager.UpdateBelief(update, {}, reply); });
    absl::StatusOr<v1::UpdateBeliefResponse> retried = Await<v1::UpdateBeliefResponse>(
        [&](Reply<v1::UpdateBeliefResponse> reply) { manager.UpdateBelief(update, {}, reply); });
    v1::PlanRequest plan;
    plan.set_name(name);
    plan.set_max_iterations(20);
    absl::StatusOr<v1::PlanResponse> planned = Await<v1::PlanResponse>(
        [&](Reply<v1::PlanResponse> reply) { manager.Plan(plan, {}, reply); });
    v1::GetSessionRequest get;
    get.set_name(name);
    absl::StatusOr<v1::Session> session = manager.GetSession(get);
    const bool ok = applied.ok() && applied->step() == step + 1 && retried.ok() &&
                    retried->replayed() && planned.ok() && planned->step() == step + 1 &&
                    session.ok() && session->step() == step + 1;
    if (!ok) {
      ++*failures;
      ADD_FAILURE() << name << " step " << step << ": " << applied.status() << " / "
                    << retried.status() << " / " << planned.status();
      return;
    }
  }
}

void DriveAll(SessionManager& manager, const std::vector<std::string>& names, int steps,
              const std::function<std::vector<double>(int)>& observation_at) {
  std::atomic<int> failures{0};
  std::vector<std::thread> clients;
  for (const std::string& name : names) {
    clients.emplace_back(
        [&, name] { DriveSession(manager, name, steps, observation_at, &failures); });
  }
  for (std::thread& client : clients) client.join();
  EXPECT_EQ(failures.load(), 0);
}

TEST(SessionConcurrencyTest, EightSessionsWithFakeAgents) {
  auto hooks = std::make_shared<testing::FakeAgentHooks>();
  SessionManager manager(Limits(), std::make_shared<InMemorySessionStore>(),
                         testing::FakeAgentFactory(hooks), nullptr);
  std::vector<std::string> names;
  for (int i = 0; i < kSessions; ++i) names.push_back(CreateSession(manager, {}));
  DriveAll(manager, names, 40, [](int step) { return std::vector<double>{1.0 * step, 0.5}; });
  EXPECT_LE(manager.session_count().value_or(kSessions + 1), kSessions);
}

TEST(SessionConcurrencyTest, EightSessionsWithRealAgents) {
  SessionManager manager(Limits(absl::Seconds(5)), std::make_shared<InMemorySessionStore>(),
                         SessionManager::DefaultAgentFactory(), nullptr);
  v1::SessionConfig config;
  config.mutable_filter()->set_particles(50);
  config.mutable_planner()->set_max_iterations(20);
  std::vector<std::string> names;
  for (int i = 0; i < kSessions; ++i) {
    config.set_seed(100 + i);
    names.push_back(CreateSession(manager, config));
  }
  // Observations of one true trajectory; every session sees the same ones.
  absl::StatusOr<LocalizationModel> model = LocalizationModel::Create(LocalizationOptions());
  ASSERT_TRUE(model.ok());
  Rng rng(7);
  constexpr int kSteps = 6;
  std::vector<std::vector<double>> observations;
  LocalizationModel::State state = model->SampleInitialState(rng);
  for (int step = 0; step < kSteps; ++step) {
    state = model->SampleTransition(state, step % 2, rng);
    const ObservationVector o = model->SampleObservation(state, rng);
    observations.emplace_back(o.data(), o.data() + o.size());
  }
  DriveAll(manager, names, kSteps, [&](int step) { return observations[step]; });
}

}  // namespace
}  // namespace rbplan::server
