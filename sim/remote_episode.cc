#include "sim/remote_episode.h"

#include <cstdint>
#include <optional>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "core/math/angles.h"
#include "client/conversions.h"
#include "client/run_stream.h"
#include "sim/sim_scenario.h"
#include "sim/world.h"

namespace rbplan::sim {
namespace {

// The same code, with what the driver was doing in front of the message, so
// that "NOT_FOUND: unary step 3: update: ..." says where an episode broke.
absl::Status Annotate(const absl::Status& status, absl::string_view what) {
  return absl::Status(status.code(), absl::StrCat(what, ": ", status.message()));
}

double Milliseconds(absl::Duration duration) { return absl::ToDoubleMilliseconds(duration); }

// The heading wrapped to (−π, π], as the server reports the belief's: the
// world carries it unwrapped, like the filters.
std::array<double, 3> StateArray(const LocalizationModel::State& state) {
  return {state(0), state(1), WrapAngle(state(2))};
}

void FillPlan(const rbplan::v1::PlanResponse& plan, double call_ms, StepRecord* record) {
  record->action = plan.action();
  record->action_name = plan.action_name();
  record->plan_q = plan.statistics().q();
  record->plan_visits = plan.statistics().visits();
  record->plan_iterations = plan.statistics().iterations();
  record->plan_ms = Milliseconds(client::FromProtoDuration(plan.statistics().elapsed()));
  record->call_ms = call_ms;
}

absl::Status FillUpdate(const rbplan::v1::UpdateBeliefResponse& update, StepRecord* record) {
  const rbplan::v1::BeliefSummary& belief = update.belief();
  // The localization state is (ξ, η, θ); anything else is a server that
  // plans in another model than the world we hold.
  if (belief.mean_size() != 3 || belief.covariance_size() != 9) {
    return absl::InternalError(absl::StrCat("belief summary has ", belief.mean_size(), " mean and ",
                                            belief.covariance_size(),
                                            " covariance entries, expected 3 and 9"));
  }
  for (int i = 0; i < 3; ++i) record->belief_mean[i] = belief.mean(i);
  for (int i = 0; i < 9; ++i) record->belief_covariance[i] = belief.covariance(i);
  record->ess = update.normalized_ess();
  record->resampled = update.resampled();
  return absl::OkStatus();
}

// The world of the session the server made: its scenario as the server
// reports it (every field filled in), and the episode's own seed.
absl::StatusOr<LocalizationWorld> WorldForSession(const rbplan::v1::Session& session,
                                                  uint64_t world_seed,
                                                  uint64_t expected_session_seed) {
  // A server that overrode the seed would break the replay rule of
  // SessionSeedForWorld; say so rather than record an unreplayable episode.
  if (session.config().seed() != expected_session_seed) {
    return absl::FailedPreconditionError(absl::StrCat("the server gave the session seed ",
                                                      session.config().seed(), ", asked for ",
                                                      expected_session_seed));
  }
  absl::StatusOr<LocalizationOptions> scenario = ScenarioFromSessionConfig(session.config());
  if (!scenario.ok()) return Annotate(scenario.status(), "the session's scenario");
  return LocalizationWorld::Create(*scenario, world_seed);
}

EpisodeRecord StartRecord(int episode, uint64_t world_seed, uint64_t session_seed,
                          const std::string& session, const LocalizationWorld& world) {
  EpisodeRecord record;
  record.episode = episode;
  record.world_seed = world_seed;
  record.session_seed = session_seed;
  record.session = session;
  record.start_state = StateArray(world.state());
  record.upper_bound = world.upper_bound();
  record.steps_log.reserve(static_cast<size_t>(world.model().max_steps()));
  return record;
}

void FinishRecord(const LocalizationWorld& world, absl::Time start, EpisodeRecord* record) {
  record->outcome = world.outcome();
  record->steps = world.steps();
  record->discounted_return = world.discounted_return();
  record->undiscounted_return = world.undiscounted_return();
  record->total_plan_ms = 0.0;
  for (const StepRecord& step : record->steps_log) record->total_plan_ms += step.plan_ms;
  record->wall_seconds = absl::ToDoubleSeconds(absl::Now() - start);
}

// Steps the world with the planned action and starts the step's record.
absl::StatusOr<WorldStep> StepWorld(LocalizationWorld& world, int episode,
                                    const rbplan::v1::PlanResponse& plan, double call_ms,
                                    StepRecord* record) {
  absl::StatusOr<WorldStep> step = world.Step(plan.action());
  if (!step.ok()) return Annotate(step.status(), "world");
  record->episode = episode;
  record->step = world.steps();
  record->true_state = StateArray(world.state());
  record->reward = step->reward;
  FillPlan(plan, call_ms, record);
  return step;
}

}  // namespace

RemoteEpisodeDriver::RemoteEpisodeDriver(client::PlanningClient* client, SimOptions options)
    : client_(client), options_(std::move(options)) {}

absl::StatusOr<EpisodeRecord> RemoteEpisodeDriver::RunEpisode(int episode) const {
  absl::StatusOr<EpisodeRecord> record =
      options_.mode == SimMode::kRun ? RunOverStream(episode) : RunOverUnary(episode);
  if (!record.ok()) return Annotate(record.status(), absl::StrCat("episode ", episode));
  return record;
}

absl::StatusOr<EpisodeRecord> RemoteEpisodeDriver::RunOverStream(int episode) const {
  const absl::Time start_time = absl::Now();
  const uint64_t world_seed = WorldSeedForEpisode(options_.seed, episode);
  const rbplan::v1::SessionConfig config = EpisodeSessionConfig(options_, episode);
  // The step limit bounds the stream's length, so it bounds its deadline too.
  absl::StatusOr<LocalizationOptions> requested = ScenarioFromSessionConfig(config);
  if (!requested.ok()) return requested.status();

  rbplan::v1::RunStart start;
  *start.mutable_create()->mutable_session_config() = config;
  if (options_.budget.has_value()) {
    *start.mutable_budget() = client::ToProtoDuration(*options_.budget);
  }
  if (options_.iterations.has_value()) start.set_max_iterations(*options_.iterations);
  // However the stream ends (an error here, a crash of this process), the
  // server drops the session with it.
  start.set_delete_on_close(true);
  client::CallOptions call;
  call.deadline = options_.call_deadline * (requested->max_steps + 1);

  absl::Time sent = absl::Now();
  absl::StatusOr<std::unique_ptr<client::RunStream>> stream = client_->StartRun(start, call);
  if (!stream.ok()) return Annotate(stream.status(), "run start");
  double call_ms = Milliseconds(absl::Now() - sent);
  client::RunStream& run = **stream;

  absl::StatusOr<LocalizationWorld> world =
      WorldForSession(run.session(), world_seed, config.seed());
  if (!world.ok()) return world.status();
  EpisodeRecord record =
      StartRecord(episode, world_seed, config.seed(), run.session().name(), *world);

  rbplan::v1::PlanResponse plan = run.first_plan();
  // Bounded by the world: every iteration steps it, and it ends at max_steps.
  while (!world->done()) {
    StepRecord step_record;
    absl::StatusOr<WorldStep> step = StepWorld(*world, episode, plan, call_ms, &step_record);
    if (!step.ok()) return step.status();
    client::RunStepOptions next;
    if (options_.budget.has_value()) next.budget = options_.budget;
    next.max_iterations = options_.iterations;
    // The answer to the last step carries a plan nobody will use: make it
    // the cheapest one the protocol allows (it still brings the final belief).
    if (world->done()) next.max_iterations = 1;
    sent = absl::Now();
    absl::StatusOr<rbplan::v1::RunResponse> response =
        run.Step(step_record.action, step->observation, next);
    if (!response.ok()) {
      return Annotate(response.status(), absl::StrCat("run step ", step_record.step));
    }
    call_ms = Milliseconds(absl::Now() - sent);
    if (absl::Status s = FillUpdate(response->update(), &step_record); !s.ok()) return s;
    plan = response->plan();
    record.steps_log.push_back(std::move(step_record));
  }
  if (absl::Status s = run.Finish(); !s.ok()) return Annotate(s, "run finish");
  FinishRecord(*world, start_time, &record);
  return record;
}

absl::StatusOr<EpisodeRecord> RemoteEpisodeDriver::RunOverUnary(int episode) const {
  const absl::Time start_time = absl::Now();
  const uint64_t world_seed = WorldSeedForEpisode(options_.seed, episode);
  const rbplan::v1::SessionConfig config = EpisodeSessionConfig(options_, episode);
  client::CallOptions call;
  call.deadline = options_.call_deadline;

  absl::StatusOr<rbplan::v1::Session> session = client_->CreateSession(config, "", call);
  if (!session.ok()) return Annotate(session.status(), "create session");
  // Deletes the session on every way out of this function.
  struct SessionDeleter {
    client::PlanningClient* client;
    std::string name;
    client::CallOptions call;
    ~SessionDeleter() { client->DeleteSession(name, call).IgnoreError(); }
  } deleter{client_, session->name(), call};

  absl::StatusOr<LocalizationWorld> world = WorldForSession(*session, world_seed, config.seed());
  if (!world.ok()) return world.status();
  EpisodeRecord record = StartRecord(episode, world_seed, config.seed(), session->name(), *world);

  client::PlanOptions plan_options;
  plan_options.budget = options_.budget;
  plan_options.max_iterations = options_.iterations;
  int64_t expected_step = session->step();
  while (!world->done()) {
    const absl::Time sent = absl::Now();
    absl::StatusOr<rbplan::v1::PlanResponse> plan =
        client_->Plan(session->name(), plan_options, call);
    if (!plan.ok()) return Annotate(plan.status(), absl::StrCat("plan at step ", expected_step));
    StepRecord step_record;
    absl::StatusOr<WorldStep> step =
        StepWorld(*world, episode, *plan, Milliseconds(absl::Now() - sent), &step_record);
    if (!step.ok()) return step.status();
    // expected_step makes a retry safe: a repeat of an applied update gets
    // the stored answer, never a second filter step. So a dropped connection
    // is retried a bounded number of times.
    absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update;
    constexpr int kAttempts = 3;
    for (int attempt = 0; attempt < kAttempts; ++attempt) {
      update = client_->UpdateBelief(session->name(), step_record.action, step->observation,
                                     expected_step, call);
      if (!absl::IsUnavailable(update.status())) break;
    }
    if (!update.ok()) {
      return Annotate(update.status(), absl::StrCat("update at step ", expected_step));
    }
    expected_step = update->step();
    if (absl::Status s = FillUpdate(*update, &step_record); !s.ok()) return s;
    record.steps_log.push_back(std::move(step_record));
  }
  FinishRecord(*world, start_time, &record);
  return record;
}

}  // namespace rbplan::sim
