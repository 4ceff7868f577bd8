#include "sim/remote_episode.h"

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/string_view.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/conversions.h"
#include "client/retry_policy.h"
#include "client/run_stream.h"
#include "client/viewer/viewer_proto.h"
#include "core/math/angles.h"
#include "wire/config_conversion.h"
#include "world/world.h"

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
// The pose (the first three state components, heading wrapped: the true
// world gives it so) that rbplan-sim's records and viewer show; NaN past
// the end of a plug-in's state of fewer components.
std::array<double, 3> StateArray(const std::vector<double>& state) {
  constexpr double kNone = std::numeric_limits<double>::quiet_NaN();
  std::array<double, 3> pose = {kNone, kNone, kNone};
  for (size_t i = 0; i < pose.size() && i < state.size(); ++i) pose[i] = state[i];
  return pose;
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
  // The built-in models' states start with the pose (x, y, θ)
  // (localization: all of it; search and rescue: then the map and the
  // victims): the records keep the first three components, their mean and
  // their 3 × 3 block of the covariance. A plug-in's state is whatever it
  // is (light-dark: x1, x2, ...); one of fewer than three components
  // leaves the rest NaN, as StateArray does for the true state. A summary
  // that is not a state and its covariance is a server that answers in
  // another form than the contract's.
  const int dim = belief.mean_size();
  if (dim < 1 || belief.covariance_size() != dim * dim) {
    return absl::InternalError(absl::StrCat("belief summary has ", belief.mean_size(), " mean and ",
                                            belief.covariance_size(),
                                            " covariance entries, expected a state of at least 1 "
                                            "and its square"));
  }
  const int shown = std::min(dim, 3);
  record->belief_mean.fill(std::numeric_limits<double>::quiet_NaN());
  record->belief_covariance.fill(std::numeric_limits<double>::quiet_NaN());
  for (int i = 0; i < shown; ++i) record->belief_mean[i] = belief.mean(i);
  for (int r = 0; r < shown; ++r) {
    for (int c = 0; c < shown; ++c) {
      record->belief_covariance[3 * r + c] = belief.covariance(r * dim + c);
    }
  }
  // Models that map landmarks: one summary per landmark of the world's.
  const size_t landmarks = record->true_landmarks.size();
  if (static_cast<size_t>(belief.landmarks_size()) != landmarks) {
    return absl::InternalError(absl::StrCat("belief summary has ", belief.landmarks_size(),
                                            " landmarks, the world ", landmarks));
  }
  record->belief_landmarks.clear();
  record->belief_landmarks.reserve(landmarks);
  for (const rbplan::v1::LandmarkSummary& landmark : belief.landmarks()) {
    if (landmark.covariance_size() != 4) {
      return absl::InternalError(absl::StrCat("belief summary: a landmark has ",
                                              landmark.covariance_size(),
                                              " covariance entries, expected 4"));
    }
    LandmarkBelief out;
    out.x = landmark.x();
    out.y = landmark.y();
    for (int i = 0; i < 4; ++i) out.covariance[i] = landmark.covariance(i);
    out.victim_probability = landmark.victim_probability();
    out.visited = landmark.visited();
    record->belief_landmarks.push_back(out);
  }
  record->ess = update.normalized_ess();
  record->resampled = update.resampled();
  record->update = update.replayed() ? StepUpdate::kReplayed : StepUpdate::kApplied;
  return absl::OkStatus();
}

// A step whose update never came back: its belief is unknown.
void MarkUnconfirmed(StepRecord* record) {
  constexpr double kUnknown = std::numeric_limits<double>::quiet_NaN();
  record->belief_mean.fill(kUnknown);
  record->belief_covariance.fill(kUnknown);
  record->ess = kUnknown;
  record->resampled = false;
  record->belief_landmarks.clear();
  record->update = StepUpdate::kUnconfirmed;
}

// The world of the session the server made: its scenario as the server
// reports it (every field filled in), and the episode's own seed.
// The world layer's factory makes it for the scenario's model.
absl::StatusOr<std::unique_ptr<TrueWorld>> WorldForSession(const rbplan::v1::Session& session,
                                                           uint64_t world_seed,
                                                           const client::ModelCatalog& models) {
  absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
      server::ScenarioFromProto(session.config(), &models.codecs(), "config");
  if (!scenario.ok()) return Annotate(scenario.status(), "the session's scenario");
  return models.worlds().Create(**scenario, world_seed);
}

// A server that overrode the seed would break the replay rule of
// SessionSeedForWorld; say so rather than record an unreplayable episode.
absl::Status CheckSeed(const rbplan::v1::Session& session, uint64_t expected_session_seed) {
  if (session.config().seed() == expected_session_seed) return absl::OkStatus();
  return absl::FailedPreconditionError(absl::StrCat("the server gave the session seed ",
                                                    session.config().seed(), ", asked for ",
                                                    expected_session_seed));
}

void StartRecord(const std::string& session, const TrueWorld& world, EpisodeRecord* record) {
  record->session = session;
  record->full_start_state = world.true_state();
  record->start_state = StateArray(record->full_start_state);
  record->start_landmarks = world.true_landmarks();
  record->upper_bound = world.upper_bound();
  record->steps_log.reserve(static_cast<size_t>(world.max_steps()));
}

void FinishRecord(const TrueWorld* world, absl::Time start, EpisodeRecord* record) {
  if (world != nullptr) {
    record->outcome = world->outcome();
    record->outcome_name = world->outcome_name();
    record->steps = world->steps();
    record->discounted_return = world->discounted_return();
    record->undiscounted_return = world->undiscounted_return();
    record->final_landmarks = world->true_landmarks();
  }
  record->total_plan_ms = 0.0;
  for (const StepRecord& step : record->steps_log) record->total_plan_ms += step.plan_ms;
  record->wall_seconds = absl::ToDoubleSeconds(absl::Now() - start);
}

// 128 random bits, as a server-drawn id, behind a letter as the id rule asks.
std::string NewSessionId() {
  std::random_device device;
  std::string id = "sim-";
  for (int word = 0; word < 4; ++word) absl::StrAppendFormat(&id, "%08x", device());
  return id;
}

// Worth another attempt: the server may be back, or less busy, by then.
// ABORTED: replicas sharing a store kept writing the session under the
// server's retries (docs/API.md); the step resent is then applied once.
// UNKNOWN with gRPC's own "No status received" / "Stream removed": the stream
// was cut without an answer — a proxy in front of replicas ends a dead
// replica's streams so — which is a transport failure, not the server's
// verdict (rbplan-server never answers UNKNOWN itself). So is CANCELLED
// with gRPC's own "Received RST_STREAM": the far end reset the stream
// (HAProxy does, now and then, to the stream of a replica that is stopping);
// this client's own cancellations (its deadlines, the Run watchdog) never
// read so, and the server's CANCELLED is a status, not a reset.
bool IsTransient(const absl::Status& status) {
  if (absl::IsUnknown(status)) {
    return absl::StrContains(status.message(), "No status received") ||
           absl::StrContains(status.message(), "Stream removed");
  }
  if (absl::IsCancelled(status)) {
    return absl::StrContains(status.message(), "Received RST_STREAM");
  }
  return absl::IsUnavailable(status) || absl::IsDeadlineExceeded(status) ||
         absl::IsResourceExhausted(status) || absl::IsAborted(status);
}

// The step the world played and the server has not confirmed yet. Resent
// unchanged (the same expected_step, action and bit-identical observation)
// until it is answered, so that the server applies it exactly once.
struct PendingStep {
  int action = 0;
  std::vector<double> observation;
  int64_t expected_step = 0;
  // The last step of the episode: its answer's plan is never used.
  bool last = false;
  StepRecord record;
};

struct OpenedSession {
  rbplan::v1::Session session;
  // Run mode: planned from the session's current belief.
  std::optional<rbplan::v1::PlanResponse> plan;
  double call_ms = 0.0;
};

struct StepAnswer {
  rbplan::v1::UpdateBeliefResponse update;
  // Run mode: the next plan, from the updated belief.
  std::optional<rbplan::v1::PlanResponse> plan;
  double call_ms = 0.0;
};

// The wire side of one episode, Run stream or unary calls. Each method is
// one attempt; the driver's loop decides about retries.
class EpisodeChannel {
 public:
  EpisodeChannel(client::PlanningClient* client, const SimOptions& options,
                 rbplan::v1::SessionConfig config)
      : client_(client), options_(options), config_(std::move(config)), id_(NewSessionId()) {}
  virtual ~EpisodeChannel() = default;

  // Opens the session: creates it the first time, opens it again after a
  // failure. `plan_unused`: the plan that comes with it (Run mode) is not
  // needed, so it is made as cheap as the protocol allows.
  virtual absl::StatusOr<OpenedSession> Open(bool plan_unused) = 0;
  // Unary mode: the next action from the session's current belief, with
  // its search trees to `tree_depth` when set.
  virtual absl::StatusOr<rbplan::v1::PlanResponse> Plan(std::optional<int32_t> tree_depth) = 0;
  virtual absl::StatusOr<StepAnswer> Report(const PendingStep& step) = 0;
  // The session's particles, for the viewer. A unary call in either mode:
  // a Run stream does not carry them, and GetBelief may run beside it.
  absl::StatusOr<rbplan::v1::Belief> Belief() const {
    absl::StatusOr<rbplan::v1::Belief> belief = client_->GetBelief(name(), Call());
    if (!belief.ok()) return Annotate(belief.status(), "get belief");
    return belief;
  }
  // After a failure: lets go of what is open (a stream is cancelled).
  virtual void Drop() {}
  // The episode is over: closes what is open and deletes the session. Best
  // effort: a session left behind goes with the server's idle TTL.
  virtual void Close(bool failed) {
    Drop();
    if (!create_attempted_ || lost_ || options_.keep_sessions) return;
    client::CallOptions call = Call();
    // After a failure the server may well be gone: do not wait long for it.
    if (failed) call.deadline = std::min(options_.call_deadline, absl::Seconds(2));
    client_->DeleteSession(name(), call).IgnoreError();
  }

  // Whether a failure of the last attempt may pass with time.
  virtual bool Retryable(const absl::Status& status) const { return IsTransient(status); }
  // NOT_FOUND for a session that was there: the server lost it.
  bool IsLost(const absl::Status& status) const { return confirmed_ && absl::IsNotFound(status); }
  void MarkLost() { lost_ = true; }

  // Attempts after a failure wait for the channel to be ready (within their
  // deadline) instead of failing at once while the server is unreachable.
  void SetRetrying(bool retrying) { retrying_ = retrying; }
  std::string name() const { return client::SessionName(id_); }

 protected:
  client::CallOptions Call() const {
    client::CallOptions call;
    call.deadline = options_.call_deadline;
    call.wait_for_ready = retrying_;
    return call;
  }
  // Whether to create the session (true) or open the existing one. A create
  // refused with ALREADY_EXISTS after an earlier attempt of ours means that
  // attempt made it: the session is ours, open it.
  bool ShouldCreate() const { return !confirmed_; }
  // ALREADY_EXISTS for this episode's own id (128 random bits: no other
  // client has it) means an earlier create of ours was applied, its answer
  // lost. That may be the first attempt as far as this client knows: a
  // layer below it resent a create whose first try went unanswered
  // (HAProxy's retry-on empty-response in front of replicas, or gRPC's
  // transparent retry of a stream the proxy refused after forwarding it),
  // and the replica that got it again found the session the first one made.
  bool CreatedEarlier(const absl::Status& status) const {
    return absl::IsAlreadyExists(status) && create_attempts_ >= 1;
  }
  void NoteCreateAttempt() {
    create_attempted_ = true;
    ++create_attempts_;
  }
  void Confirm() { confirmed_ = true; }

  client::PlanningClient* const client_;
  const SimOptions& options_;
  const rbplan::v1::SessionConfig config_;
  const std::string id_;

 private:
  bool retrying_ = false;
  bool create_attempted_ = false;
  int create_attempts_ = 0;
  bool confirmed_ = false;  // the server has shown us the session
  bool lost_ = false;
};

// Run mode: the session's control loop on a stream. The session is not
// delete_on_close: a stream cut by the watchdog or a dropped connection must
// leave it for the next stream to attach.
class StreamChannel final : public EpisodeChannel {
 public:
  using EpisodeChannel::EpisodeChannel;

  absl::StatusOr<OpenedSession> Open(bool plan_unused) override {
    attaching_ = !ShouldCreate();
    rbplan::v1::RunStart start;
    if (attaching_) {
      start.set_name(name());
    } else {
      NoteCreateAttempt();
      *start.mutable_create()->mutable_session_config() = config_;
      start.mutable_create()->set_session_id(id_);
    }
    if (plan_unused) {
      start.set_max_iterations(1);
    } else {
      if (options_.budget.has_value()) {
        *start.mutable_budget() = client::ToProtoDuration(*options_.budget);
      }
      if (options_.iterations.has_value()) start.set_max_iterations(*options_.iterations);
    }
    client::CallOptions call = Call();
    call.step_deadline = options_.call_deadline;
    // The step limit bounds the stream's length, so it bounds its deadline
    // too; each message has the step deadline besides.
    absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
        server::ScenarioFromProto(config_, &options_.models->codecs(), "config");
    const int max_steps = (scenario.ok() ? *scenario : CanonicalScenario())->max_steps();
    call.deadline = options_.call_deadline * (max_steps + 1);
    const absl::Time sent = absl::Now();
    absl::StatusOr<std::unique_ptr<client::RunStream>> stream = client_->StartRun(start, call);
    if (!attaching_ && CreatedEarlier(stream.status())) {
      Confirm();
      return Open(plan_unused);
    }
    if (!stream.ok()) return Annotate(stream.status(), attaching_ ? "run attach" : "run start");
    Confirm();
    stream_ = *std::move(stream);
    OpenedSession opened;
    opened.session = stream_->session();
    opened.plan = stream_->first_plan();
    opened.call_ms = Milliseconds(absl::Now() - sent);
    return opened;
  }

  absl::StatusOr<rbplan::v1::PlanResponse> Plan(std::optional<int32_t> /*tree_depth*/) override {
    // The plan comes with every answer on a stream.
    return absl::InternalError("Run mode: no plan to ask for outside the stream");
  }

  absl::StatusOr<StepAnswer> Report(const PendingStep& pending) override {
    attaching_ = false;
    if (stream_ == nullptr) return absl::InternalError("Run mode: no stream open");
    rbplan::v1::RunStep step;
    step.set_action(pending.action);
    step.mutable_observation()->Add(pending.observation.begin(), pending.observation.end());
    // The driver's count, not the stream's: a step resent on a new stream
    // must carry the step it was first sent with, to be replayed rather than
    // applied again.
    step.set_expected_step(pending.expected_step);
    if (options_.budget.has_value())
      *step.mutable_budget() = client::ToProtoDuration(*options_.budget);
    if (options_.iterations.has_value()) step.set_max_iterations(*options_.iterations);
    // The answer to the last step carries a plan nobody will use: make it
    // the cheapest one the protocol allows (it still brings the final belief).
    if (pending.last) {
      step.clear_budget();
      step.set_max_iterations(1);
    }
    const absl::Time sent = absl::Now();
    absl::StatusOr<rbplan::v1::RunResponse> response = stream_->Step(step);
    if (!response.ok()) {
      stream_.reset();  // the stream is over; a retry attaches a new one
      return Annotate(response.status(), absl::StrCat("run step ", pending.record.step));
    }
    StepAnswer answer;
    answer.update = response->update();
    answer.plan = response->plan();
    answer.call_ms = Milliseconds(absl::Now() - sent);
    return answer;
  }

  void Drop() override { stream_.reset(); }  // ~RunStream cancels an unfinished stream

  void Close(bool failed) override {
    // A half-close and the server's OK; then the session is deleted.
    if (stream_ != nullptr && !failed) stream_->Finish().IgnoreError();
    EpisodeChannel::Close(failed);
  }

  bool Retryable(const absl::Status& status) const override {
    // The stream the watchdog cut may still hold the session on the server
    // for a moment (until the server sees the cancellation): the attachment
    // is released when that stream ends, so a later attach succeeds.
    if (attaching_ && absl::IsFailedPrecondition(status)) return true;
    return EpisodeChannel::Retryable(status);
  }

 private:
  std::unique_ptr<client::RunStream> stream_;
  bool attaching_ = false;
};

// Unary mode: CreateSession, then Plan and UpdateBelief per step.
class UnaryChannel final : public EpisodeChannel {
 public:
  using EpisodeChannel::EpisodeChannel;

  absl::StatusOr<OpenedSession> Open(bool /*plan_unused*/) override {
    OpenedSession opened;
    if (ShouldCreate()) {
      NoteCreateAttempt();
      absl::StatusOr<rbplan::v1::Session> session = client_->CreateSession(config_, id_, Call());
      if (session.ok()) {
        Confirm();
        opened.session = *std::move(session);
        return opened;
      }
      if (!CreatedEarlier(session.status())) return Annotate(session.status(), "create session");
      Confirm();
    }
    // After a failure: is the session still there, and at which step?
    absl::StatusOr<rbplan::v1::Session> session = client_->GetSession(name(), Call());
    if (!session.ok()) return Annotate(session.status(), "get session");
    opened.session = *std::move(session);
    return opened;
  }

  absl::StatusOr<rbplan::v1::PlanResponse> Plan(std::optional<int32_t> tree_depth) override {
    client::PlanOptions plan;
    plan.budget = options_.budget;
    plan.max_iterations = options_.iterations;
    plan.tree_depth = tree_depth;
    return client_->Plan(name(), plan, Call());
  }

  absl::StatusOr<StepAnswer> Report(const PendingStep& pending) override {
    const absl::Time sent = absl::Now();
    absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update = client_->UpdateBelief(
        name(), pending.action, pending.observation, pending.expected_step, Call());
    if (!update.ok()) {
      return Annotate(update.status(), absl::StrCat("update at step ", pending.expected_step));
    }
    StepAnswer answer;
    answer.update = *std::move(update);
    answer.call_ms = Milliseconds(absl::Now() - sent);
    return answer;
  }
};

// One episode: the world, the step in flight, and the loop that retries.
class EpisodePlayer {
 public:
  EpisodePlayer(client::PlanningClient* client, const SimOptions& options, int episode,
                const EpisodeEventLog& log)
      : options_(options),
        log_(log),
        world_seed_(WorldSeedForEpisode(options.seed, episode)),
        config_(EpisodeSessionConfig(options, episode)),
        backoff_(options.retry) {
    record_.episode = episode;
    record_.world_seed = world_seed_;
    record_.session_seed = config_.seed();
    if (options.mode == SimMode::kRun) {
      channel_ = std::make_unique<StreamChannel>(client, options_, config_);
    } else {
      channel_ = std::make_unique<UnaryChannel>(client, options_, config_);
    }
    record_.session = channel_->name();
  }

  EpisodeRecord Play() {
    const absl::Time start = absl::Now();
    absl::Status failure = Loop();
    if (!failure.ok()) {
      // The step the world played and the server never confirmed is part of
      // the episode all the same (its reward counts in the world's returns).
      if (pending_.has_value()) {
        MarkUnconfirmed(&pending_->record);
        record_.steps_log.push_back(std::move(pending_->record));
        pending_.reset();
      }
      if (channel_->IsLost(failure)) {
        record_.session_lost = true;
        channel_->MarkLost();
        failure = absl::NotFoundError(absl::StrCat(
            "the session ", channel_->name(), " is gone from the server (", failure.message(),
            "): the server lost it (restarted, with its sessions in memory?); the episode ends "
            "failed after ",
            world_ ? world_->steps() : 0, " steps"));
      }
      record_.status = Annotate(failure, absl::StrCat("episode ", record_.episode));
    }
    channel_->Close(/*failed=*/!failure.ok());
    FinishRecord(world_.get(), start, &record_);
    return std::move(record_);
  }

 private:
  // Until the world is done and every step of it confirmed, or a failure
  // that retrying cannot mend (returned).
  absl::Status Loop() {
    // Bounded: each pass either moves the episode on (at most max_steps
    // world steps, each confirmed once) or counts a retry, and retries are
    // capped in a row.
    while (true) {
      absl::Status status;
      if (!open_) {
        status = OpenSession();
      } else if (pending_.has_value()) {
        status = ReportPending();
      } else if (belief_due_) {
        status = FetchBelief();
      } else if (world_->done()) {
        return absl::OkStatus();
      } else if (!plan_.has_value()) {
        status = PlanNext();
      } else {
        // The world itself never fails for a reason time could mend.
        if (absl::Status played = PlayStep(); !played.ok()) return played;
        continue;
      }
      if (status.ok()) {
        if (backoff_.retries() > 0) {
          Log(absl::StrCat(done_, " after ", Retries()));
        }
        backoff_.Reset();
        channel_->SetRetrying(false);
        continue;
      }
      if (!channel_->Retryable(status) || channel_->IsLost(status)) return status;
      if (!backoff_.CanRetry()) {
        return absl::Status(status.code(),
                            absl::StrCat(status.message(), " (gave up after ", Retries(), ")"));
      }
      // Open the session again before the next attempt: a new stream in Run
      // mode; in unary mode a look at whether it is still there.
      channel_->Drop();
      open_ = false;
      ++record_.retries;
      const absl::Duration wait = backoff_.Next();
      Log(absl::StrCat("retry ", backoff_.retries(), " of ", options_.retry.max_retries, " in ",
                       absl::FormatDuration(wait), " after ", status.ToString()));
      absl::SleepFor(wait);
      channel_->SetRetrying(true);
    }
  }

  absl::Status OpenSession() {
    absl::StatusOr<OpenedSession> opened = channel_->Open(/*plan_unused=*/pending_.has_value());
    if (!opened.ok()) return opened.status();
    if (absl::Status s = CheckSeed(opened->session, config_.seed()); !s.ok()) return s;
    if (world_ == nullptr) {
      absl::StatusOr<std::unique_ptr<TrueWorld>> world =
          WorldForSession(opened->session, world_seed_, *options_.models);
      if (!world.ok()) return world.status();
      world_ = *std::move(world);
      StartRecord(opened->session.name(), *world_, &record_);
      session_step_ = opened->session.step();
      if (options_.log_steps) Log(absl::StrCat("session opened at step ", session_step_));
      if (capture()) {
        record_.scenario = viewer::ScenarioFromSession(opened->session);
        record_.filter = viewer::FilterName(opened->session.config());
        record_.planner = viewer::PlannerName(opened->session.config());
        belief_due_ = true;  // the initial belief
      }
    }
    open_ = true;
    done_ =
        absl::StrCat("session ", opened->session.name(), " open at step ", opened->session.step());
    // A plan from the belief the next world step must be chosen from: the
    // session's step is ours when no step is in flight.
    if (opened->plan.has_value() && !pending_.has_value()) {
      plan_ = *std::move(opened->plan);
      plan_call_ms_ = opened->call_ms;
    }
    return absl::OkStatus();
  }

  absl::Status PlanNext() {
    const absl::Time sent = absl::Now();
    // The plan made now chooses step session_step_ + 1.
    plan_tree_depth_ = WantsTree(options_, session_step_ + 1)
                           ? std::optional<int32_t>(options_.tree_depth)
                           : std::nullopt;
    absl::StatusOr<rbplan::v1::PlanResponse> plan = channel_->Plan(plan_tree_depth_);
    if (!plan.ok()) return Annotate(plan.status(), absl::StrCat("plan at step ", session_step_));
    plan_ = *std::move(plan);
    plan_call_ms_ = Milliseconds(absl::Now() - sent);
    done_ = absl::StrCat("planned at step ", session_step_);
    return absl::OkStatus();
  }

  absl::Status PlayStep() {
    PendingStep pending;
    absl::StatusOr<WorldStep> step = world_->Step(plan_->action());
    if (!step.ok()) return Annotate(step.status(), "world");
    StepRecord& record = pending.record;
    record.episode = record_.episode;
    record.step = world_->steps();
    record.full_true_state = world_->true_state();
    record.true_state = StateArray(record.full_true_state);
    record.true_landmarks = world_->true_landmarks();
    record.reward = step->reward;
    FillPlan(*plan_, plan_call_ms_, &record);
    if (capture()) {
      record.viewer_plan =
          viewer::PlanFromProto(*plan_, plan_call_ms_, plan_tree_depth_.value_or(-1));
    }
    plan_tree_depth_.reset();
    pending.action = plan_->action();
    pending.observation = std::move(step->observation);
    pending.expected_step = session_step_;
    pending.last = world_->done();
    pending_ = std::move(pending);
    plan_.reset();
    return absl::OkStatus();
  }

  absl::Status ReportPending() {
    absl::StatusOr<StepAnswer> answer = channel_->Report(*pending_);
    if (!answer.ok()) return answer.status();
    StepRecord record = std::move(pending_->record);
    pending_.reset();
    // A malformed answer is no reason to retry.
    if (absl::Status s = FillUpdate(answer->update, &record); !s.ok()) return s;
    session_step_ = answer->update.step();
    done_ = absl::StrCat("step ", record.step, " confirmed (", StepUpdateName(record.update), ")");
    if (options_.log_steps) Log(done_);
    record_.steps_log.push_back(std::move(record));
    belief_due_ = capture();
    if (answer->plan.has_value()) {
      plan_ = *std::move(answer->plan);
      plan_call_ms_ = answer->call_ms;
    }
    return absl::OkStatus();
  }

  // The belief after the last confirmed step (or the initial one) for the
  // viewer. A failure is retried like any call's: the loop comes back here.
  absl::Status FetchBelief() {
    absl::StatusOr<rbplan::v1::Belief> belief = channel_->Belief();
    if (!belief.ok()) return belief.status();
    // The viewer pairs each frame with the step its belief is of.
    if (belief->step() != session_step_) {
      return absl::InternalError(absl::StrCat("get belief: the belief is at step ", belief->step(),
                                              ", the session at step ", session_step_));
    }
    viewer::ViewerBelief view = viewer::BeliefFromProto(*belief, options_.html_particles);
    if (record_.steps_log.empty()) {
      record_.initial_belief = std::move(view);
    } else {
      record_.steps_log.back().viewer_belief = std::move(view);
    }
    belief_due_ = false;
    done_ = absl::StrCat("belief at step ", session_step_, " fetched");
    return absl::OkStatus();
  }

  bool capture() const { return !options_.html.empty(); }

  // "1 retry", "3 retries": the retries in a row so far.
  std::string Retries() const {
    return absl::StrCat(backoff_.retries(), backoff_.retries() == 1 ? " retry" : " retries");
  }
  // Tells `log_` (when set) what happened.
  void Log(const std::string& what) const {
    if (log_) log_(absl::StrCat("episode ", record_.episode, ": ", what));
  }

  const SimOptions& options_;
  const EpisodeEventLog& log_;
  const uint64_t world_seed_;
  const rbplan::v1::SessionConfig config_;
  std::unique_ptr<EpisodeChannel> channel_;
  client::Backoff backoff_;
  EpisodeRecord record_;
  std::unique_ptr<TrueWorld> world_;
  bool open_ = false;
  // The session's step as the last confirmed answer left it.
  int64_t session_step_ = 0;
  std::optional<rbplan::v1::PlanResponse> plan_;
  double plan_call_ms_ = 0.0;
  std::optional<PendingStep> pending_;
  // Viewer: the belief of the session's current step is still to be fetched.
  bool belief_due_ = false;
  // The tree depth plan_ was asked for (unary mode, --tree_depth).
  std::optional<int32_t> plan_tree_depth_;
  // What the last successful operation did, for the log.
  std::string done_;
};

}  // namespace

RemoteEpisodeDriver::RemoteEpisodeDriver(client::PlanningClient* client, SimOptions options,
                                         EpisodeEventLog log)
    : client_(client), options_(std::move(options)), log_(std::move(log)) {}

EpisodeRecord RemoteEpisodeDriver::RunEpisode(int episode) const {
  return EpisodePlayer(client_, options_, episode, log_).Play();
}

}  // namespace rbplan::sim
