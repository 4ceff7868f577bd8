#include "client/load/world_workloads.h"

#include <algorithm>
#include <memory>
#include <optional>
#include <utility>
#include <vector>

#include "absl/strings/str_cat.h"
#include "client/load/observation_encoding.h"
#include "wire/config_conversion.h"
#include "world/world.h"

namespace rbplan::load {
namespace {

// The true world of one episode and the step the server has not applied yet.
// A step whose update failed stays pending and is sent again, unchanged, with
// the same expected_step: if the first attempt had in fact been applied (an
// answer lost to a deadline), the server replays its stored answer instead of
// applying the step twice, so the belief and the world never drift apart.
class Episode {
 public:
  struct Step {
    int action = 0;
    // In the form the scenario's model takes on the wire
    // (observation_encoding.h).
    EncodedObservation observation;
  };

  // The true world of the sessions' scenario (the world layer's factory for
  // its model: the load tester knows no model itself, but for the wire form
  // of its observations). `scenario` must outlive the episode.
  absl::Status Start(const Scenario& scenario, uint64_t seed, const sim::WorldFactories& worlds) {
    absl::StatusOr<std::unique_ptr<sim::TrueWorld>> world = worlds.Create(scenario, seed);
    if (!world.ok()) return world.status();
    world_ = *std::move(world);
    scenario_ = &scenario;
    pending_.reset();
    session_step_ = 0;
    // The start state faces the goal, so driving forward is a sensible first
    // action when no plan has been made yet.
    next_action_ = 0;
    return absl::OkStatus();
  }
  bool started() const { return world_ != nullptr; }
  // The world has ended and every step of it reached the server.
  bool over() const { return world_->done() && !pending_.has_value(); }

  // The step to report: the pending one, or a new one with the last planned
  // action.
  absl::StatusOr<const Step*> Next() {
    if (!pending_) {
      absl::StatusOr<sim::WorldStep> step = world_->Step(next_action_);
      if (!step.ok()) return step.status();
      absl::StatusOr<EncodedObservation> observation =
          EncodeObservation(*scenario_, step->observation);
      if (!observation.ok()) return observation.status();
      pending_ = Step{next_action_, *std::move(observation)};
    }
    return &*pending_;
  }
  void Applied(int64_t new_session_step) {
    pending_.reset();
    session_step_ = new_session_step;
  }
  void Planned(int action) { next_action_ = action; }
  int64_t session_step() const { return session_step_; }
  bool has_pending() const { return pending_.has_value(); }

 private:
  std::unique_ptr<sim::TrueWorld> world_;
  const Scenario* scenario_ = nullptr;
  std::optional<Step> pending_;
  int64_t session_step_ = 0;
  int next_action_ = 0;
};

// What the step and run modes share: each session plays one episode of the
// true world at a time, a step per call; a session the server lost is
// created again, and an ended episode is followed by the next one on a fresh
// session (a new episode needs a fresh belief).
class EpisodeWorkload : public SessionWorkload {
 public:
  absl::Status Prepare(CallRecorder* maintenance) final {
    if (lost_) {
      LeaveSession(/*lost=*/true);
      if (absl::Status created = CreateRemoteSession(maintenance); !created.ok()) return created;
      episode_started_ = false;
    }
    if (episode_started_ && episode_.over()) {
      LeaveSession(/*lost=*/false);
      DeleteRemoteSession(maintenance).IgnoreError();
      ++episode_number_;
      ++episodes_restarted_;
      if (absl::Status created = CreateRemoteSession(maintenance); !created.ok()) return created;
      episode_started_ = false;
    }
    if (!episode_started_) {
      if (scenario_ == nullptr) {
        absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
            server::ScenarioFromProto(context_.config, &context_.options->models->codecs());
        if (!scenario.ok()) return scenario.status();
        scenario_ = *std::move(scenario);
      }
      if (absl::Status started =
              episode_.Start(*scenario_, EpisodeSeed(context_.options->world_seed),
                             context_.options->models->worlds());
          !started.ok()) {
        return started;
      }
      episode_started_ = true;
    }
    if (absl::Status ready = ReadyToStep(maintenance); !ready.ok()) return ready;
    absl::StatusOr<const Episode::Step*> next = episode_.Next();
    if (!next.ok()) return next.status();
    next_ = *next;
    return absl::OkStatus();
  }

 protected:
  using SessionWorkload::SessionWorkload;

  // Before the session is replaced: `lost` when the server no longer has it.
  virtual void LeaveSession(bool lost) { static_cast<void>(lost); }
  // Once the session and its episode are ready, before the step is taken.
  virtual absl::Status ReadyToStep(CallRecorder* maintenance) {
    static_cast<void>(maintenance);
    return absl::OkStatus();
  }

  Episode episode_;
  // The step the next Call sends.
  const Episode::Step* next_ = nullptr;

 private:
  bool episode_started_ = false;
  // The scenario of context_.config, read once.
  std::shared_ptr<const Scenario> scenario_;
};

// Step mode: UpdateBelief, then Plan from the new belief, as a robot driven
// by unary calls does each control period.
class StepWorkload final : public EpisodeWorkload {
 public:
  StepWorkload(const WorkloadContext& context, int index) : EpisodeWorkload(context, index) {}

  absl::Status Call(CallRecorder* recorder) override {
    // A retried update carries the same expected_step: if a refused-looking
    // attempt was in fact applied, the server replays it.
    absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update;
    const absl::Status status = WithRetries(kUpdateBeliefOp, recorder, [&] {
      rbplan::v1::UpdateBeliefRequest request;
      request.set_name(name_);
      request.set_action(next_->action);
      next_->observation.WriteTo(&request);
      request.set_expected_step(episode_.session_step());
      const int64_t start = MonotonicNanos();
      update = context_.client->UpdateBelief(request, PerCallOptions());
      recorder->Record(kUpdateBeliefOp, update.status(), MonotonicNanos() - start);
      NoteStatus(update.status());
      return update.status();
    });
    if (!status.ok()) return status;
    episode_.Applied(update->step());

    absl::StatusOr<rbplan::v1::PlanResponse> response = PlanWithRetries(recorder);
    if (!response.ok()) return response.status();
    episode_.Planned(response->action());
    return absl::OkStatus();
  }
};

// Run mode: the control loop on one stream per session. Streams have one
// deadline for their whole life (here the end of --max-time), so the server's admission
// control never refuses a stream step for load: it queues it.
class RunWorkload final : public EpisodeWorkload {
 public:
  RunWorkload(const WorkloadContext& context, int index) : EpisodeWorkload(context, index) {}

  absl::Status Call(CallRecorder* recorder) override {
    rbplan::v1::RunStep step;
    step.set_action(next_->action);
    next_->observation.WriteTo(&step);
    // Our own count, not the stream's: after a stream broke between applying
    // a step and planning, the resent step must carry the step it was first
    // sent with, to be replayed rather than applied again.
    step.set_expected_step(episode_.session_step());
    *step.mutable_budget() = client::ToProtoDuration(context_.options->budget);
    if (context_.options->iterations) step.set_max_iterations(*context_.options->iterations);
    absl::StatusOr<rbplan::v1::RunResponse> response;
    int64_t latency = 0;
    const absl::Status status = WithRetries(kRunStepOp, recorder, [&]() -> absl::Status {
      // A failed step ended its stream: a retry attaches a new one first.
      if (stream_ == nullptr) {
        if (absl::Status opened = OpenStream(recorder); !opened.ok()) return opened;
      }
      const int64_t start = MonotonicNanos();
      response = stream_->Step(step);
      latency = MonotonicNanos() - start;
      recorder->Record(kRunStepOp, response.status(), latency);
      NoteStatus(response.status());
      if (!response.ok()) stream_.reset();  // ended with this status; reopened by Prepare
      return response.status();
    });
    if (!status.ok()) return status;
    episode_.Applied(response->update().step());
    episode_.Planned(response->plan().action());
    // The latency also covers the filter step here, so "overhead" does too.
    RecordPlanStatistics(response->plan().statistics(), latency, recorder);
    return absl::OkStatus();
  }

  absl::Status Close(CallRecorder* teardown) override {
    CloseStream();
    return SessionWorkload::Close(teardown);
  }

 private:
  // A lost session took its stream with it; an ended episode's stream is
  // closed properly.
  void LeaveSession(bool lost) override {
    if (lost) {
      stream_.reset();
    } else {
      CloseStream();
    }
  }

  absl::Status ReadyToStep(CallRecorder* maintenance) override {
    return stream_ == nullptr ? OpenStream(maintenance) : absl::OkStatus();
  }

  absl::Status OpenStream(CallRecorder* maintenance) {
    rbplan::v1::RunStart start;
    start.set_name(name_);
    *start.mutable_budget() = client::ToProtoDuration(context_.options->budget);
    if (context_.options->iterations) start.set_max_iterations(*context_.options->iterations);
    client::CallOptions call;
    // Never past the end of the run, so that a stuck stream cannot hold the
    // load beyond --max-time.
    call.deadline = std::max(context_.run_deadline - absl::Now(), absl::Seconds(1));
    const int64_t begin = MonotonicNanos();
    absl::StatusOr<std::unique_ptr<client::RunStream>> stream =
        context_.client->StartRun(start, call);
    maintenance->Record(kRunStartOp, stream.status(), MonotonicNanos() - begin);
    NoteStatus(stream.status());
    if (!stream.ok()) return stream.status();
    stream_ = *std::move(stream);
    // A fresh episode takes its first action from the stream's first plan.
    if (!episode_.has_pending() && episode_.session_step() == 0) {
      episode_.Planned(stream_->first_plan().action());
    }
    return absl::OkStatus();
  }

  void CloseStream() {
    if (stream_ == nullptr) return;
    stream_->Finish().IgnoreError();
    stream_.reset();
  }

  std::unique_ptr<client::RunStream> stream_;
};

}  // namespace

std::unique_ptr<SessionWorkload> MakeStepWorkload(const WorkloadContext& context, int index) {
  return std::make_unique<StepWorkload>(context, index);
}

std::unique_ptr<SessionWorkload> MakeRunWorkload(const WorkloadContext& context, int index) {
  return std::make_unique<RunWorkload>(context, index);
}

}  // namespace rbplan::load
