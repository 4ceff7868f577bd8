#include "core/models/search_rescue/search_rescue_scenario.h"

#include <cmath>
#include <optional>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "absl/strings/str_cat.h"
#include "core/agent/model_agent.h"
#include "core/math/angles.h"
#include "core/math/circular_statistics.h"
#include "core/models/search_rescue/joint_sir_filter.h"
#include "core/models/search_rescue/search_rescue_planner.h"

namespace rbplan {
namespace {

using model_agent_internal::FilterSeed;
using model_agent_internal::PlanSeed;

// The full state's moments over weighted particles, each with its mean
// vector and its own (within) covariance added by `add_within`; the heading
// (component 2) with its circular mean and wrapped deviations.
template <typename MeanOf, typename AddWithin>
void FullStateMoments(int particles, int dim, const std::vector<double>& weights,
                      const MeanOf& mean_of, const AddWithin& add_within, BeliefSummary* summary) {
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(dim);
  std::vector<double> headings(particles);
  Eigen::VectorXd x(dim);
  for (int i = 0; i < particles; ++i) {
    mean_of(i, &x);
    mean += weights[i] * x;
    headings[i] = x(2);
  }
  const CircularMoments heading = WeightedCircularMoments(headings, weights);
  mean(2) = heading.mean;
  Eigen::MatrixXd covariance = Eigen::MatrixXd::Zero(dim, dim);
  for (int i = 0; i < particles; ++i) {
    mean_of(i, &x);
    x -= mean;
    x(2) = WrapAngle(x(2));
    covariance.selfadjointView<Eigen::Lower>().rankUpdate(x, weights[i]);
    add_within(i, weights[i], &covariance);
  }
  summary->mean = mean;
  summary->covariance = covariance.selfadjointView<Eigen::Lower>();
  summary->angle_components = {2};
  summary->angles = {heading};
}

class SearchRescueAgent final : public PlanningAgent {
 public:
  SearchRescueAgent(AgentConfig config, std::shared_ptr<const SearchRescueModel> model,
                    std::optional<FastSlamFilter> fastslam, std::optional<JointSirFilter> sir,
                    SearchRescuePlanner planner)
      : config_(std::move(config)),
        model_(std::move(model)),
        fastslam_(std::move(fastslam)),
        sir_(std::move(sir)),
        planner_(std::move(planner)) {}

  const AgentConfig& config() const override { return config_; }
  int num_actions() const override { return model_->num_actions(); }
  ActionInfo action(int index) const override {
    const Eigen::Vector2d control = model_->Control(index);
    return ActionInfo{SearchRescueModel::ActionName(index), {control(0), control(1)}};
  }
  int observation_dim() const override { return 3 * model_->num_landmarks(); }
  int state_dim() const override { return 3 + 3 * model_->num_landmarks(); }

  absl::Status CheckObservation(int action, absl::Span<const double> flat) const override {
    return Decode(action, flat).status();
  }

  absl::StatusOr<FilterStepReport> UpdateBelief(int action,
                                                absl::Span<const double> flat) override {
    absl::StatusOr<SearchRescueObservation> observation = Decode(action, flat);
    if (!observation.ok()) return observation.status();
    return fastslam_.has_value() ? fastslam_->Update(action, *observation)
                                 : sir_->Update(action, *observation);
  }

  absl::StatusOr<PlanResult> Plan(const PlannerBudget& budget, int tree_depth) const override {
    const uint64_t seed = PlanSeed(config_.seed, step());
    return fastslam_.has_value() ? planner_.PlanFromFastSlam(*fastslam_, budget, seed, tree_depth)
                                 : planner_.PlanFromJointSir(*sir_, budget, seed, tree_depth);
  }

  BeliefSummary Summary() const override {
    const int count = model_->num_landmarks();
    const int dim = state_dim();
    BeliefSummary summary;
    const SearchRescueBeliefSummary belief =
        fastslam_.has_value() ? fastslam_->Summarize() : sir_->Summarize();
    summary.step = belief.step;
    summary.num_particles = belief.num_particles;
    summary.normalized_ess = belief.normalized_ess;
    for (int n = 0; n < count; ++n) {
      summary.landmarks.push_back(LandmarkBelief{belief.landmarks[n].mean,
                                                 belief.landmarks[n].covariance,
                                                 belief.victim_probabilities[n],
                                                 belief.visited[n] != 0});
    }
    if (fastslam_.has_value()) {
      const FastSlamFilter& f = *fastslam_;
      FullStateMoments(
          f.num_particles(), dim, f.weights(),
          [&](int i, Eigen::VectorXd* x) {
            x->head<3>() = f.pose(i);
            for (int n = 0; n < count; ++n) {
              x->segment<2>(3 + 2 * n) = f.landmark(i, n).mean;
              (*x)(3 + 2 * count + n) = f.victim_probability(i, n);
            }
          },
          [&](int i, double w, Eigen::MatrixXd* covariance) {
            for (int n = 0; n < count; ++n) {
              covariance->block<2, 2>(3 + 2 * n, 3 + 2 * n) += w * f.landmark(i, n).covariance;
              const double p = f.victim_probability(i, n);
              (*covariance)(3 + 2 * count + n, 3 + 2 * count + n) += w * p * (1.0 - p);
            }
          },
          &summary);
    } else {
      const JointSirFilter& f = *sir_;
      FullStateMoments(
          f.num_particles(), dim, f.weights(),
          [&](int i, Eigen::VectorXd* x) {
            *x = Eigen::Map<const Eigen::VectorXd>(f.particle(i), dim);
          },
          [](int, double, Eigen::MatrixXd*) {}, &summary);
    }
    return summary;
  }

  std::vector<ParticleView> Particles() const override {
    std::vector<ParticleView> views;
    const int count = model_->num_landmarks();
    if (fastslam_.has_value()) {
      const FastSlamFilter& f = *fastslam_;
      for (int i = 0; i < f.num_particles(); ++i) {
        ParticleView view;
        view.sampled = {f.pose(i)(0), f.pose(i)(1), WrapAngle(f.pose(i)(2))};
        view.weight = f.weights()[i];
        for (int n = 0; n < count; ++n) {
          view.mean.push_back(f.landmark(i, n).mean(0));
          view.mean.push_back(f.landmark(i, n).mean(1));
          const Eigen::Matrix2d& c = f.landmark(i, n).covariance;
          view.covariance.insert(view.covariance.end(), {c(0, 0), c(0, 1), c(1, 0), c(1, 1)});
        }
        for (int n = 0; n < count; ++n) view.mean.push_back(f.victim_probability(i, n));
        views.push_back(std::move(view));
      }
      return views;
    }
    const JointSirFilter& f = *sir_;
    for (int i = 0; i < f.num_particles(); ++i) {
      ParticleView view;
      view.sampled.assign(f.particle(i), f.particle(i) + state_dim());
      view.sampled[2] = WrapAngle(view.sampled[2]);
      view.weight = f.weights()[i];
      views.push_back(std::move(view));
    }
    return views;
  }

  int64_t step() const override { return fastslam_.has_value() ? fastslam_->step() : sir_->step(); }
  std::unique_ptr<PlanningAgent> Clone() const override {
    return std::make_unique<SearchRescueAgent>(*this);
  }
  FilterSnapshot Snapshot() const override {
    return fastslam_.has_value() ? fastslam_->Snapshot() : sir_->Snapshot();
  }

 protected:
  absl::Status RestoreBelief(const FilterSnapshot& snapshot) override {
    return fastslam_.has_value() ? fastslam_->Restore(snapshot) : sir_->Restore(snapshot);
  }

 private:
  absl::StatusOr<SearchRescueObservation> Decode(int action, absl::Span<const double> flat) const {
    if (action < 0 || action >= num_actions()) {
      return absl::InvalidArgumentError(
          absl::StrCat("action: ", action, " is not in [0, ", num_actions(), ")"));
    }
    absl::StatusOr<SearchRescueObservation> observation =
        UnflattenObservation(flat, model_->num_landmarks());
    if (!observation.ok()) return observation.status();
    if (absl::Status status = model_->CheckObservation(action, *observation); !status.ok()) {
      return status;
    }
    return observation;
  }

  AgentConfig config_;
  std::shared_ptr<const SearchRescueModel> model_;
  std::optional<FastSlamFilter> fastslam_;
  std::optional<JointSirFilter> sir_;
  SearchRescuePlanner planner_;
};

}  // namespace

const std::string& SearchRescueScenario::kModelName() {
  static const std::string* const name = new std::string("search_rescue");
  return *name;
}

int64_t SearchRescueScenario::BytesPerParticle(FilterKind kind) const {
  const int count = static_cast<int>(options_.landmarks.size());
  return kind == FilterKind::kRbpf ? FastSlamFilter::BytesPerParticle(count)
                                   : JointSirFilter::BytesPerParticle(count);
}

absl::Status SearchRescueScenario::ValidateAgentConfig(const AgentConfig& config) const {
  if (absl::Status status = SearchRescuePlanner::CheckAlgorithm(config.planner.algorithm);
      !status.ok()) {
    return status;
  }
  if (config.filter == FilterKind::kRbpf &&
      (config.planner.algorithm == PlannerAlgorithm::kPomcpow ||
       config.planner.algorithm == PlannerAlgorithm::kPomcp)) {
    return absl::InvalidArgumentError(absl::StrCat(
        "planner.algorithm: ", PlannerAlgorithmName(config.planner.algorithm),
        " plans over full states; with filter rbpf use pomcpow-rb-sampled (or filter sirpf)"));
  }
  return absl::OkStatus();
}

absl::StatusOr<std::unique_ptr<PlanningAgent>> SearchRescueScenario::CreateAgent(
    const AgentConfig& config, const AgentCaches& caches) const {
  absl::StatusOr<SearchRescueModel> created = SearchRescueModel::Create(options_);
  if (!created.ok()) return created.status();
  auto model = std::make_shared<const SearchRescueModel>(*std::move(created));
  absl::StatusOr<SearchRescuePlanner> planner =
      SearchRescuePlanner::Create(model, config.planner, caches.rules);
  if (!planner.ok()) return planner.status();
  if (absl::Status status = ValidateAgentConfig(config); !status.ok()) return status;
  const uint64_t filter_seed = FilterSeed(config.seed);
  if (config.filter == FilterKind::kRbpf) {
    FastSlamOptions options;
    options.num_particles = config.rbpf.num_particles;
    options.resample_threshold = config.rbpf.resample_threshold;
    options.resampling = config.rbpf.resampling;
    options.recovery_covariance_inflation = config.rbpf.recovery_covariance_inflation;
    options.proposal = belief_.proposal;
    options.landmark_filter = belief_.landmark_filter;
    absl::StatusOr<FastSlamFilter> filter = FastSlamFilter::Create(model, options, filter_seed);
    if (!filter.ok()) return filter.status();
    return std::unique_ptr<PlanningAgent>(std::make_unique<SearchRescueAgent>(
        config, model, *std::move(filter), std::nullopt, *std::move(planner)));
  }
  absl::StatusOr<JointSirFilter> filter = JointSirFilter::Create(model, config.sirpf, filter_seed);
  if (!filter.ok()) return filter.status();
  return std::unique_ptr<PlanningAgent>(std::make_unique<SearchRescueAgent>(
      config, model, std::nullopt, *std::move(filter), *std::move(planner)));
}

std::shared_ptr<const Scenario> MakeSearchRescueScenario(SearchRescueOptions options,
                                                         SearchRescueBeliefOptions belief) {
  return std::make_shared<const SearchRescueScenario>(std::move(options), belief);
}

const SearchRescueScenario* SearchRescueScenarioOf(const Scenario& scenario) {
  return dynamic_cast<const SearchRescueScenario*>(&scenario);
}

}  // namespace rbplan
