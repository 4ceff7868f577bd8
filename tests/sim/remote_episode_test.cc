// rbplan-sim's driver against a live rbplan-server on loopback: an episode
// over the wire is the very episode the in-process agent loop plays with the
// same config and seeds, in both modes; forced outcomes end the episode as
// the scenario says; sessions are gone afterwards; concurrency does not
// change the results.
#include "sim/remote_episode.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "absl/strings/str_split.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/planning_client.h"
#include "client/session_config.h"
#include "core/agent/planning_agent.h"
#include "core/models/localization/localization_scenario.h"
#include "core/models/search_rescue/search_rescue_scenario.h"
#include "sim/sim_csv.h"
#include "sim/sim_options.h"
#include "sim/sim_runner.h"
#include "tests/support/server_process.h"
#include "wire/config_conversion.h"
#include "world/models/localization/localization_world.h"
#include "world/models/search_rescue/search_rescue_world.h"

namespace rbplan::sim {
namespace {

class RemoteEpisodeTest : public ::testing::TestWithParam<SimMode> {
 protected:
  static void SetUpTestSuite() {
    server_.Start({"--metrics-port=-1"});
    ASSERT_NE(server_.get(), nullptr);
    client::ClientOptions options;
    options.target = server_->address();
    absl::StatusOr<std::unique_ptr<client::PlanningClient>> client =
        client::PlanningClient::Connect(options);
    ASSERT_TRUE(client.ok()) << client.status();
    client_ = client->release();
    ASSERT_TRUE(client_->WaitForReady(absl::Seconds(30)).ok());
  }
  static void TearDownTestSuite() {
    delete client_;
    client_ = nullptr;
    server_.Stop();
  }

  void SetUp() override {
    ASSERT_NE(server_.get(), nullptr);
    ASSERT_NE(client_, nullptr);
  }

  // A short, deterministic setting: an iteration cap (the time budget, the
  // server's 10 s default, never binds) and a small belief.
  static SimOptions Options(SimMode mode, uint64_t seed) {
    SimOptions options;
    options.server = server_->address();
    options.mode = mode;
    options.seed = seed;
    options.iterations = 20;
    options.progress = false;
    client::SessionSettings settings;
    settings.particles = 50;
    absl::StatusOr<rbplan::v1::SessionConfig> config = client::MakeSessionConfig(settings);
    EXPECT_TRUE(config.ok());
    options.session_config = *config;
    return options;
  }

  // RunEpisodes, the episodes handed on kept in `seen` (in order).
  static absl::StatusOr<SimRunResult> RunCollecting(const RemoteEpisodeDriver& driver,
                                                    std::vector<EpisodeRecord>* seen) {
    return RunEpisodes(
        driver,
        [seen](const EpisodeRecord& e) {
          seen->push_back(e);
          return absl::OkStatus();
        },
        nullptr);
  }

  static void ExpectNoSessionsLeft() {
    absl::StatusOr<std::vector<rbplan::v1::Session>> sessions = client_->ListAllSessions();
    ASSERT_TRUE(sessions.ok()) << sessions.status();
    EXPECT_TRUE(sessions->empty())
        << sessions->size() << " sessions left, first " << (*sessions)[0].name();
  }

  static rbplan::testing::SuiteServer server_;
  static client::PlanningClient* client_;
};

rbplan::testing::SuiteServer RemoteEpisodeTest::server_;
client::PlanningClient* RemoteEpisodeTest::client_ = nullptr;

// The reference: core's PlanningAgent and the world in one process, stepped
// as rbplan-episode does (plan, world step, update), from the config and
// seeds the simulator derives for the episode. The agent's config comes from
// the server's own conversion of that SessionConfig, so both sides resolve
// the defaults the same way.
struct InProcessStep {
  int action = 0;
  double reward = 0.0;
  LocalizationModel::State state;
  Eigen::VectorXd mean;
  double ess = 0.0;
  int64_t iterations = 0;
  double q = 0.0;
  int64_t visits = 0;
};

struct InProcessEpisode {
  std::vector<InProcessStep> steps;
  EpisodeOutcome outcome = EpisodeOutcome::kRunning;
  double discounted_return = 0.0;
  double undiscounted_return = 0.0;
  double upper_bound = 0.0;
};

InProcessEpisode PlayInProcess(const SimOptions& options, int episode) {
  InProcessEpisode out;
  const rbplan::v1::SessionConfig config = EpisodeSessionConfig(options, episode);
  server::ConfigLimits limits;
  absl::StatusOr<server::SessionSettings> settings =
      server::SessionSettingsFromProto(config, limits, /*seed_if_unset=*/0);
  EXPECT_TRUE(settings.ok()) << settings.status();
  if (!settings.ok()) return out;
  EXPECT_EQ(settings->agent.seed, SessionSeedForWorld(WorldSeedForEpisode(options.seed, episode)));
  absl::StatusOr<std::unique_ptr<PlanningAgent>> agent =
      PlanningAgent::Create(settings->agent, std::make_shared<QuadratureRuleCache>());
  EXPECT_TRUE(agent.ok()) << agent.status();
  absl::StatusOr<LocalizationWorld> world = LocalizationWorld::Create(
      *LocalizationOptionsOf(settings->agent), WorldSeedForEpisode(options.seed, episode));
  EXPECT_TRUE(world.ok()) << world.status();
  if (!agent.ok() || !world.ok()) return out;
  out.upper_bound = world->upper_bound();
  PlannerBudget budget;
  budget.max_iterations = *options.iterations;
  budget.time_budget_nanos = 0;  // iterations only: what the wire run's cap amounts to
  while (!world->done()) {
    absl::StatusOr<PlanResult> plan = (*agent)->Plan(budget);
    EXPECT_TRUE(plan.ok()) << plan.status();
    if (!plan.ok()) return out;
    absl::StatusOr<WorldStep> step = world->Step(plan->best_action);
    EXPECT_TRUE(step.ok());
    absl::StatusOr<FilterStepReport> report =
        (*agent)->UpdateBelief(plan->best_action, step->observation);
    EXPECT_TRUE(report.ok());
    InProcessStep record;
    record.action = plan->best_action;
    record.reward = step->reward;
    record.state = world->state();
    record.mean = (*agent)->Summary().mean;
    record.ess = report->normalized_ess;
    record.iterations = plan->iterations;
    record.q = plan->best_q;
    record.visits = plan->best_visits;
    out.steps.push_back(record);
  }
  out.outcome = world->outcome();
  out.discounted_return = world->discounted_return();
  out.undiscounted_return = world->undiscounted_return();
  return out;
}

TEST_P(RemoteEpisodeTest, OverTheWireEqualsInProcess) {
  const SimOptions options = Options(GetParam(), /*seed=*/7);
  const RemoteEpisodeDriver driver(client_, options);
  for (int episode = 0; episode < 2; ++episode) {
    const EpisodeRecord wire = driver.RunEpisode(episode);
    ASSERT_TRUE(wire.status.ok()) << wire.status;
    EXPECT_EQ(wire.retries, 0);
    const InProcessEpisode local = PlayInProcess(options, episode);
    ASSERT_EQ(wire.steps_log.size(), local.steps.size()) << "episode " << episode;
    EXPECT_EQ(wire.world_seed, WorldSeedForEpisode(7, episode));
    EXPECT_EQ(wire.session_seed, SessionSeedForWorld(wire.world_seed));
    for (size_t k = 0; k < local.steps.size(); ++k) {
      const StepRecord& w = wire.steps_log[k];
      const InProcessStep& l = local.steps[k];
      SCOPED_TRACE(::testing::Message() << "episode " << episode << " step " << k + 1);
      EXPECT_EQ(w.step, static_cast<int>(k) + 1);
      ASSERT_EQ(w.action, l.action);
      EXPECT_EQ(w.reward, l.reward);
      EXPECT_EQ(w.true_state[0], l.state(0));
      EXPECT_EQ(w.true_state[1], l.state(1));
      EXPECT_EQ(w.true_state[2], WrapAngle(l.state(2)));  // reported wrapped
      // Doubles travel bit for bit in protobuf: the belief must match exactly.
      EXPECT_EQ(w.belief_mean[0], l.mean(0));
      EXPECT_EQ(w.belief_mean[1], l.mean(1));
      EXPECT_EQ(w.belief_mean[2], l.mean(2));
      EXPECT_EQ(w.ess, l.ess);
      EXPECT_EQ(w.plan_iterations, l.iterations);
      EXPECT_EQ(w.plan_q, l.q);
      EXPECT_EQ(w.plan_visits, l.visits);
      EXPECT_EQ(w.update, StepUpdate::kApplied);
    }
    EXPECT_EQ(wire.outcome, local.outcome);
    EXPECT_EQ(wire.steps, static_cast<int>(local.steps.size()));
    EXPECT_EQ(wire.discounted_return, local.discounted_return);
    EXPECT_EQ(wire.undiscounted_return, local.undiscounted_return);
    EXPECT_EQ(wire.upper_bound, local.upper_bound);
  }
  ExpectNoSessionsLeft();
}

// A scenario whose start is pinned to (−10, −10) so that one step's outcome
// is known whatever the action (every action moves at most ~2 m).
rbplan::v1::SessionConfig ForcedConfig(const SimOptions& base, double goal_radius,
                                       double obstacle_radius, int max_steps) {
  rbplan::v1::SessionConfig config = base.session_config;
  rbplan::v1::LocalizationScenario& s = *config.mutable_localization();
  s.mutable_initial_position_mean()->set_x(-10.0);
  s.mutable_initial_position_mean()->set_y(-10.0);
  s.mutable_initial_position_covariance()->set_xx(1e-8);
  s.mutable_initial_position_covariance()->set_yy(1e-8);
  s.set_initial_heading_stddev(1e-6);
  auto place = [](rbplan::v1::Disc* disc, double radius) {
    if (radius > 0) {
      disc->mutable_center()->set_x(-10.0);
      disc->mutable_center()->set_y(-10.0);
      disc->set_radius(radius);
    } else {  // far away
      disc->mutable_center()->set_x(radius == 0 ? 100.0 : -100.0);
      disc->mutable_center()->set_y(100.0);
      disc->set_radius(1.0);
    }
  };
  place(s.mutable_goal(), goal_radius);
  s.clear_obstacles();
  place(s.add_obstacles(), obstacle_radius);
  s.set_max_steps(max_steps);
  return config;
}

TEST_P(RemoteEpisodeTest, EndsOnGoalObstacleAndStepLimitAsTheScenarioSays) {
  struct Case {
    const char* name;
    double goal_radius, obstacle_radius;
    int max_steps;
    EpisodeOutcome outcome;
    int steps;
  };
  const Case cases[] = {{"goal", 3.0, 0.0, 50, EpisodeOutcome::kGoal, 1},
                        {"obstacle", 0.0, 3.0, 50, EpisodeOutcome::kObstacle, 1},
                        {"step limit", 0.0, -1.0, 3, EpisodeOutcome::kStepLimit, 3}};
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    SimOptions options = Options(GetParam(), 11);
    options.session_config = ForcedConfig(options, c.goal_radius, c.obstacle_radius, c.max_steps);
    const RemoteEpisodeDriver driver(client_, options);
    for (int episode = 0; episode < 3; ++episode) {
      const EpisodeRecord record = driver.RunEpisode(episode);
      ASSERT_TRUE(record.status.ok()) << record.status;
      EXPECT_EQ(record.outcome, c.outcome) << EpisodeOutcomeName(record.outcome);
      EXPECT_EQ(record.steps, c.steps);
      EXPECT_EQ(record.steps_log.size(), static_cast<size_t>(c.steps));
      // The ±100 comes on top of the step's running cost (about −2 here).
      if (c.outcome == EpisodeOutcome::kGoal) {
        EXPECT_GT(record.undiscounted_return, 95.0);
        EXPECT_LT(record.undiscounted_return, 100.0);
      }
      if (c.outcome == EpisodeOutcome::kObstacle) {
        EXPECT_GT(record.undiscounted_return, -105.0);
        EXPECT_LT(record.undiscounted_return, -100.0);
      }
    }
  }
  ExpectNoSessionsLeft();
}

TEST_P(RemoteEpisodeTest, ConcurrencyDoesNotChangeTheEpisodes) {
  SimOptions options = Options(GetParam(), 21);
  options.episodes = 4;
  options.session_config.mutable_localization()->set_max_steps(6);
  auto run = [&](int concurrency) {
    options.concurrency = concurrency;
    const RemoteEpisodeDriver driver(client_, options);
    std::vector<EpisodeRecord> seen;
    absl::StatusOr<SimRunResult> result = RunCollecting(driver, &seen);
    EXPECT_TRUE(result.ok()) << result.status();
    if (result.ok()) {
      EXPECT_TRUE(result->error.ok()) << result->error;
    }
    return seen;
  };
  const std::vector<EpisodeRecord> serial = run(1);
  const std::vector<EpisodeRecord> parallel = run(3);
  ASSERT_EQ(serial.size(), 4u);
  ASSERT_EQ(parallel.size(), 4u);
  for (size_t i = 0; i < serial.size(); ++i) {
    EXPECT_EQ(parallel[i].episode, static_cast<int>(i));  // emitted in episode order
    EXPECT_EQ(parallel[i].outcome, serial[i].outcome);
    EXPECT_EQ(parallel[i].discounted_return, serial[i].discounted_return);
    ASSERT_EQ(parallel[i].steps_log.size(), serial[i].steps_log.size());
    for (size_t k = 0; k < serial[i].steps_log.size(); ++k) {
      EXPECT_EQ(parallel[i].steps_log[k].action, serial[i].steps_log[k].action);
      EXPECT_EQ(parallel[i].steps_log[k].belief_mean, serial[i].steps_log[k].belief_mean);
    }
  }
  ExpectNoSessionsLeft();
}

TEST_P(RemoteEpisodeTest, AFailedEpisodeReportsTheServersErrorAndLeavesNoSession) {
  SimOptions options = Options(GetParam(), 1);
  options.session_config.mutable_filter()->set_particles(-5);
  const RemoteEpisodeDriver driver(client_, options);
  const EpisodeRecord record = driver.RunEpisode(0);
  ASSERT_FALSE(record.status.ok());
  EXPECT_TRUE(absl::IsInvalidArgument(record.status)) << record.status;
  EXPECT_NE(record.status.message().find("episode 0"), std::string::npos) << record.status;
  EXPECT_FALSE(record.session_lost);
  EXPECT_EQ(record.retries, 0);  // a bad config is not worth a retry
  EXPECT_TRUE(record.steps_log.empty());
  ExpectNoSessionsLeft();
}

// The runner hands a failed episode on (with its status) and stops starting
// new ones; the run's error is that episode's.
TEST_P(RemoteEpisodeTest, AFailedEpisodeIsHandedOnAndStopsTheRun) {
  SimOptions options = Options(GetParam(), 1);
  options.episodes = 3;
  options.session_config.mutable_filter()->set_particles(-5);
  const RemoteEpisodeDriver driver(client_, options);
  std::vector<EpisodeRecord> seen;
  absl::StatusOr<SimRunResult> result = RunCollecting(driver, &seen);
  ASSERT_TRUE(result.ok()) << result.status();
  ASSERT_EQ(seen.size(), 1u);
  EXPECT_TRUE(seen[0].failed());
  EXPECT_EQ(result->failed, 1);
  EXPECT_TRUE(absl::IsInvalidArgument(result->error)) << result->error;
  EXPECT_EQ(result->error, seen[0].status);
  ExpectNoSessionsLeft();
}

// An unreachable server: every attempt fails with UNAVAILABLE (or times out
// waiting for the connection), the driver retries as many times as it may,
// then fails the episode saying so.
TEST(RemoteEpisodeNoServerTest, RetriesAnUnreachableServerThenGivesUp) {
  client::ClientOptions client_options;
  client_options.target = "127.0.0.1:1";  // nobody listens on port 1
  absl::StatusOr<std::unique_ptr<client::PlanningClient>> client =
      client::PlanningClient::Connect(client_options);
  ASSERT_TRUE(client.ok()) << client.status();
  for (SimMode mode : {SimMode::kRun, SimMode::kUnary}) {
    SCOPED_TRACE(SimModeName(mode));
    SimOptions options;
    options.mode = mode;
    options.call_deadline = absl::Milliseconds(300);
    options.retry.max_retries = 2;
    options.retry.initial_backoff = absl::Milliseconds(10);
    options.retry.max_backoff = absl::Milliseconds(20);
    std::vector<std::string> log;
    const RemoteEpisodeDriver driver(client->get(), options,
                                     [&log](const std::string& line) { log.push_back(line); });
    const absl::Time start = absl::Now();
    const EpisodeRecord record = driver.RunEpisode(0);
    EXPECT_LT(absl::Now() - start, absl::Seconds(10));
    ASSERT_FALSE(record.status.ok());
    EXPECT_TRUE(absl::IsUnavailable(record.status) || absl::IsDeadlineExceeded(record.status))
        << record.status;
    EXPECT_NE(record.status.message().find("gave up after 2 retries"), std::string::npos)
        << record.status;
    EXPECT_EQ(record.retries, 2);
    ASSERT_EQ(log.size(), 2u);
    EXPECT_EQ(log[0].rfind("episode 0: retry 1 of 2 in ", 0), 0u) << log[0];
    EXPECT_TRUE(record.steps_log.empty());
  }
}

// A search-and-rescue episode: the landmarks the records (and so the
// landmark CSV and the episodes CSV's victims) carry are the true world's,
// step by step. The reference is the model's world made here from the
// session's scenario and the episode's world seed, replayed with the
// recorded actions (the world draws nothing from the belief, so the same
// actions give the same world); its state is read directly, not through
// TrueWorld::true_landmarks.
TEST_P(RemoteEpisodeTest, SearchRescueLandmarksAreTheWorlds) {
  SimOptions options = Options(GetParam(), /*seed=*/11);
  options.session_config.clear_localization();
  options.session_config.mutable_search_rescue()->set_max_steps(25);
  options.session_config.mutable_filter()->set_particles(30);
  absl::StatusOr<bool> maps = RunMapsLandmarks(options.session_config, *options.models);
  ASSERT_TRUE(maps.ok()) << maps.status();
  EXPECT_TRUE(*maps);
  const RemoteEpisodeDriver driver(client_, options);
  for (int episode = 0; episode < 2; ++episode) {
    SCOPED_TRACE(episode);
    const EpisodeRecord record = driver.RunEpisode(episode);
    ASSERT_TRUE(record.status.ok()) << record.status;
    ASSERT_FALSE(record.steps_log.empty());

    absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
        server::ScenarioFromProto(EpisodeSessionConfig(options, episode));
    ASSERT_TRUE(scenario.ok()) << scenario.status();
    const rbplan::SearchRescueScenario* sar = SearchRescueScenarioOf(**scenario);
    ASSERT_NE(sar, nullptr);
    absl::StatusOr<SearchRescueWorld> world =
        SearchRescueWorld::Create(sar->options(), WorldSeedForEpisode(options.seed, episode));
    ASSERT_TRUE(world.ok()) << world.status();
    const size_t n = sar->options().landmarks.size();
    ASSERT_EQ(record.start_landmarks.size(), n);
    for (size_t i = 0; i < n; ++i) {
      EXPECT_EQ(record.start_landmarks[i].x, world->state().landmarks[i](0));
      EXPECT_EQ(record.start_landmarks[i].y, world->state().landmarks[i](1));
      EXPECT_EQ(record.start_landmarks[i].victim, world->state().victims[i] != 0);
      EXPECT_FALSE(record.start_landmarks[i].visited);
    }
    int scans = 0;
    for (const StepRecord& step : record.steps_log) {
      SCOPED_TRACE(step.step);
      scans += step.action == SearchRescueModel::kScan;
      ASSERT_TRUE(world->Step(step.action).ok());
      EXPECT_EQ(step.true_state[0], world->state().pose(0));
      ASSERT_EQ(step.true_landmarks.size(), n);
      ASSERT_EQ(step.belief_landmarks.size(), n);
      for (size_t i = 0; i < n; ++i) {
        EXPECT_EQ(step.true_landmarks[i].x, world->state().landmarks[i](0));
        EXPECT_EQ(step.true_landmarks[i].y, world->state().landmarks[i](1));
        EXPECT_EQ(step.true_landmarks[i].victim, world->state().victims[i] != 0);
        EXPECT_EQ(step.true_landmarks[i].visited, world->state().visited[i] != 0);
        // The belief knows which landmarks a scan reported on.
        EXPECT_EQ(step.belief_landmarks[i].visited, step.true_landmarks[i].visited);
        EXPECT_GE(step.belief_landmarks[i].victim_probability, 0.0);
        EXPECT_LE(step.belief_landmarks[i].victim_probability, 1.0);
        EXPECT_GT(step.belief_landmarks[i].covariance[0], 0.0);
        EXPECT_EQ(step.belief_landmarks[i].covariance[1], step.belief_landmarks[i].covariance[2]);
      }
      // One CSV row per landmark, in order, each naming its step.
      const std::vector<std::string> rows = LandmarkCsvRows(step);
      ASSERT_EQ(rows.size(), n);
      for (size_t i = 0; i < n; ++i) {
        const std::vector<std::string> fields = absl::StrSplit(rows[i], ',');
        ASSERT_EQ(fields.size(), LandmarkCsvColumns().size());
        EXPECT_EQ(fields[0], std::to_string(episode));
        EXPECT_EQ(fields[1], std::to_string(step.step));
        EXPECT_EQ(fields[2], std::to_string(i));
      }
    }
    EXPECT_TRUE(world->done());
    EXPECT_EQ(VictimsTotal(record), world->victims());
    EXPECT_EQ(VictimsFound(record), world->victims_found());
    EXPECT_EQ(Scans(record), scans);
    // The episodes CSV row carries them last.
    const std::vector<std::string> fields = absl::StrSplit(EpisodeCsvRow(record, true), ',');
    ASSERT_EQ(fields.size(), EpisodeCsvColumns(true).size());
    EXPECT_EQ(fields[fields.size() - 3], std::to_string(world->victims()));
    EXPECT_EQ(fields[fields.size() - 2], std::to_string(world->victims_found()));
    EXPECT_EQ(fields[fields.size() - 1], std::to_string(scans));
  }
  ExpectNoSessionsLeft();
}

// A localization run's files are as they were: no victims columns, no
// landmarks in the records, and --landmark_csv refused with its reason.
TEST_P(RemoteEpisodeTest, LocalizationHasNoLandmarkColumns) {
  SimOptions options = Options(GetParam(), /*seed=*/3);
  absl::StatusOr<bool> maps = RunMapsLandmarks(options.session_config, *options.models);
  ASSERT_TRUE(maps.ok()) << maps.status();
  EXPECT_FALSE(*maps);
  EXPECT_EQ(EpisodeCsvColumns(), EpisodeCsvColumns(false));
  EXPECT_EQ(EpisodeCsvColumns(true).size(), EpisodeCsvColumns().size() + 3);
  EXPECT_TRUE(ValidateForModel(options, false).ok());
  options.landmark_csv = "landmarks.csv";
  const absl::Status refused = ValidateForModel(options, false);
  EXPECT_TRUE(absl::IsInvalidArgument(refused)) << refused;
  EXPECT_EQ(refused.message().rfind("landmark_csv: ", 0), 0u) << refused;
  options.landmark_csv.clear();
  options.session_config.mutable_localization()->set_max_steps(3);
  const EpisodeRecord record = RemoteEpisodeDriver(client_, options).RunEpisode(0);
  ASSERT_TRUE(record.status.ok()) << record.status;
  EXPECT_TRUE(record.start_landmarks.empty());
  EXPECT_TRUE(record.final_landmarks.empty());
  for (const StepRecord& step : record.steps_log) {
    EXPECT_TRUE(step.true_landmarks.empty());
    EXPECT_TRUE(step.belief_landmarks.empty());
    EXPECT_TRUE(LandmarkCsvRows(step).empty());
  }
}

INSTANTIATE_TEST_SUITE_P(Modes, RemoteEpisodeTest,
                         ::testing::Values(SimMode::kRun, SimMode::kUnary),
                         [](const ::testing::TestParamInfo<SimMode>& mode) {
                           return SimModeName(mode.param);
                         });

}  // namespace
}  // namespace rbplan::sim
