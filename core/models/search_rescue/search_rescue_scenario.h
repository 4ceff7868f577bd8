#ifndef RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_SCENARIO_H_
#define RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_SCENARIO_H_

// The search-and-rescue model's side of the model seam (core/agent/scenario.h):
// its options as a Scenario and its agents (docs/SEARCH_AND_RESCUE.md).
// An agent's rbpf filter is FastSLAM (the config's RbpfOptions give its
// particle count, resampling threshold and scheme, and recovery inflation;
// the scenario's belief options its proposal and landmark update), its
// sirpf filter the joint SIR filter.
//
// The agent's flat observation is FlattenObservation's: (range, bearing,
// detection) per landmark, NaN where absent. Its state, as BeliefSummary
// and Particles show it: (x, y, θ, l_1x, l_1y, …, l_Nx, l_Ny, e_1, …, e_N),
// the victim flags' means being their probabilities; BeliefSummary's
// landmarks hold each landmark's merged Gaussian, victim probability and
// visited flag. A FastSLAM particle's ParticleView: sampled = (x, y, θ),
// mean = (μ_1, …, μ_N, p_1, …, p_N), covariance = Σ_1, …, Σ_N, each 2 × 2
// row-major.

#include <cstdint>
#include <memory>
#include <string>

#include "core/agent/planning_agent.h"
#include "core/agent/scenario.h"
#include "core/models/search_rescue/fastslam_filter.h"
#include "core/models/search_rescue/search_rescue_model.h"

namespace rbplan {

// How the RBPF factors this model's belief (FastSlamOptions' model-specific
// part).
struct SearchRescueBeliefOptions {
  PoseProposal proposal = PoseProposal::kMeasurement;
  LandmarkFilter landmark_filter = LandmarkFilter::kEkf;
};

class SearchRescueScenario final : public Scenario {
 public:
  static const std::string& kModelName();  // "search_rescue"

  explicit SearchRescueScenario(SearchRescueOptions options,
                                SearchRescueBeliefOptions belief = {})
      : options_(std::move(options)), belief_(belief) {}

  const SearchRescueOptions& options() const { return options_; }
  const SearchRescueBeliefOptions& belief() const { return belief_; }

  const std::string& model_name() const override { return kModelName(); }
  absl::Status Validate() const override { return options_.Validate(); }
  // The landmarks' 2N coordinates and N victim probabilities.
  int analytic_dim() const override { return 3 * static_cast<int>(options_.landmarks.size()); }
  int max_steps() const override { return options_.max_steps; }
  // The planners this model has (SearchRescuePlanner::CheckAlgorithm), and
  // pomcpow only over the SIR filter's full states.
  absl::Status ValidateAgentConfig(const AgentConfig& config) const override;
  int64_t BytesPerParticle(FilterKind kind) const override;
  absl::StatusOr<std::unique_ptr<PlanningAgent>> CreateAgent(
      const AgentConfig& config, const AgentCaches& caches) const override;

 private:
  SearchRescueOptions options_;
  SearchRescueBeliefOptions belief_;
};

std::shared_ptr<const Scenario> MakeSearchRescueScenario(SearchRescueOptions options = {},
                                                         SearchRescueBeliefOptions belief = {});

// The search-and-rescue scenario of `scenario`, or null when it is another
// model's.
const SearchRescueScenario* SearchRescueScenarioOf(const Scenario& scenario);

}  // namespace rbplan

#endif  // RBPLAN_CORE_MODELS_SEARCH_RESCUE_SEARCH_RESCUE_SCENARIO_H_
