#ifndef RBPLAN_WORLD_WORLD_H_
#define RBPLAN_WORLD_WORLD_H_

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/agent/scenario.h"
#include "core/math/rng.h"

namespace rbplan::sim {

// kTerminal: a terminal event of a model that names its own (a plug-in's:
// light-dark's "goal" and "miss"); TrueWorld::outcome_name() names it. The
// built-in models end in kGoal or kObstacle, which every report counts.
enum class EpisodeOutcome { kRunning, kGoal, kObstacle, kStepLimit, kTerminal };
std::string EpisodeOutcomeName(EpisodeOutcome outcome);  // "running", "goal", ...

// One landmark of a model that maps them (search and rescue), as the world
// knows it: its position, whether it holds a victim, and whether a scan has
// reported on it (the model's visited flag).
struct TrueLandmark {
  double x = 0.0;
  double y = 0.0;
  bool victim = false;
  bool visited = false;
};

// What the world returns for one action.
struct WorldStep {
  std::vector<double> observation;  // the model's documented order
  double reward = 0.0;
  EpisodeOutcome outcome = EpisodeOutcome::kRunning;
};

// The true world of a scenario: it holds the true state, steps it with the
// model's own noise and produces observations (docs/ARCHITECTURE.md, Layers:
// the world layer). Each model's module in world/models/<model>/ implements
// one; WorldFactories makes the world of a scenario for the simulator, the
// experiments and the load tester without their knowing the model.
class TrueWorld {
 public:
  virtual ~TrueWorld() = default;

  // INVALID_ARGUMENT for an unknown action, FAILED_PRECONDITION for an
  // episode that has ended.
  virtual absl::StatusOr<WorldStep> Step(int action) = 0;

  virtual int num_actions() const = 0;
  // The true state in the model's state order (Session.belief's order),
  // angles wrapped to (−π, π] as in beliefs.
  virtual std::vector<double> true_state() const = 0;
  // The step at which an episode ends at the latest.
  virtual int max_steps() const = 0;
  virtual int steps() const = 0;
  virtual EpisodeOutcome outcome() const = 0;
  bool done() const { return outcome() != EpisodeOutcome::kRunning; }
  // What reports and CSVs call the outcome: EpisodeOutcomeName(outcome()),
  // except that a world whose model names its terminal events gives the
  // event's name for kTerminal.
  virtual std::string outcome_name() const { return EpisodeOutcomeName(outcome()); }
  virtual double discounted_return() const = 0;
  virtual double undiscounted_return() const = 0;
  // The paper's theoretical upper bound from this episode's start state;
  // NaN for a model that has none (a plug-in's: the ABI bounds no reward).
  virtual double upper_bound() const = 0;
  // Models that map landmarks: each one's truth now, in the scenario's
  // order (BeliefSummary.landmarks' order). Empty for a model without (the
  // default): rbplan-sim writes landmark columns and files only when a
  // world has landmarks, so it need not know the model.
  virtual std::vector<TrueLandmark> true_landmarks() const { return {}; }
};

// Makes the true world of a model's scenario, its start state drawn from
// `seed`.
using WorldFactory = std::function<absl::StatusOr<std::unique_ptr<TrueWorld>>(
    const Scenario& scenario, uint64_t seed)>;

// The models whose worlds can be made, by Scenario::model_name. Immutable
// once built.
class WorldFactories {
 public:
  // The models of this repository: world/world_factories.cc lists them, one
  // line each.
  static const WorldFactories& BuiltIn();

  // ALREADY_EXISTS when `model_name` has a factory.
  absl::Status Add(const std::string& model_name, WorldFactory factory);
  // The world of `scenario`, or UNIMPLEMENTED naming its model when no
  // factory makes it.
  absl::StatusOr<std::unique_ptr<TrueWorld>> Create(const Scenario& scenario, uint64_t seed) const;

 private:
  std::map<std::string, WorldFactory> factories_;
};

}  // namespace rbplan::sim

#endif  // RBPLAN_WORLD_WORLD_H_
