// SessionConfig (the wire) → SessionSettings (the core's AgentConfig plus the
// service's own fields). The conversion fills defaults, enforces the server's
// limits and delegates range checks to the core's Validate() methods, whose
// messages it rewrites from core field names to proto field paths. The way
// back is config_to_proto.cc.

#include "server/config_conversion.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "core/models/localization_model.h"
#include "server/proto_time.h"

namespace rbplan::server {
namespace {

// Builds "session_config.filter.particles"-style paths and errors under them.
class FieldPath {
 public:
  explicit FieldPath(std::string path) : path_(std::move(path)) {}
  FieldPath operator/(absl::string_view child) const {
    return FieldPath(absl::StrCat(path_, ".", child));
  }
  const std::string& str() const { return path_; }
  absl::Status Invalid(absl::string_view reason) const {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": ", reason));
  }

 private:
  std::string path_;
};

// The core names fields after its option structs; the proto names some of
// them differently. Longest prefixes first.
constexpr std::pair<absl::string_view, absl::string_view> kCoreToProtoField[] = {
    {"filter.num_particles", "filter.particles"},
    {"filter.resample_threshold", "filter.ess_threshold"},
    {"ukf", "filter.ukf"},
    {"scenario", "localization"},
    {"filter", "filter"},
    {"planner", "planner"},
};

// "filter.num_particles: reason" → "<root>.filter.particles: reason".
absl::Status RewriteCoreError(const absl::Status& status, const FieldPath& root) {
  if (status.ok()) return status;
  const absl::string_view message = status.message();
  for (const auto& [core, proto] : kCoreToProtoField) {
    if (!absl::StartsWith(message, core)) continue;
    const absl::string_view rest = message.substr(core.size());
    if (!rest.empty() && rest.front() != '.' && rest.front() != ':' && rest.front() != '[') {
      continue;
    }
    return absl::InvalidArgumentError(absl::StrCat(root.str(), ".", proto, rest));
  }
  return absl::InvalidArgumentError(absl::StrCat(root.str(), ": ", message));
}

absl::Status RequireFinite(double value, const FieldPath& path) {
  if (!std::isfinite(value)) return path.Invalid(absl::StrCat("must be finite, got ", value));
  return absl::OkStatus();
}

// ---- scenario -------------------------------------------------------------

absl::Status ReadPoint(const v1::Point& point, const FieldPath& path, Eigen::Vector2d* out) {
  if (absl::Status s = RequireFinite(point.x(), path / "x"); !s.ok()) return s;
  if (absl::Status s = RequireFinite(point.y(), path / "y"); !s.ok()) return s;
  *out = Eigen::Vector2d(point.x(), point.y());
  return absl::OkStatus();
}

// Unset fields keep *out's values.
absl::Status ReadDisc(const v1::Disc& disc, const FieldPath& path, Disc* out) {
  if (disc.has_center()) {
    if (absl::Status s = ReadPoint(disc.center(), path / "center", &out->center); !s.ok()) {
      return s;
    }
  }
  if (disc.has_radius()) {
    if (!(disc.radius() >= 0.0) || !std::isfinite(disc.radius())) {
      return (path / "radius")
          .Invalid(absl::StrCat("must be a finite number >= 0, got ", disc.radius()));
    }
    out->radius = disc.radius();
  }
  return absl::OkStatus();
}

// `obstacles`, the deprecated single `obstacle` and `no_obstacles` → the
// obstacle list (scenario.proto says which combinations mean what). Each
// disc's unset fields take the canonical obstacle's values.
absl::Status ReadObstacles(const v1::LocalizationScenario& in, const FieldPath& path,
                           LocalizationOptions* out) {
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wdeprecated-declarations"
  const bool has_deprecated = in.has_obstacle();
  const v1::Disc& deprecated = in.obstacle();
#pragma GCC diagnostic pop
  const int count = in.obstacles_size();
  if (has_deprecated && count > 0) {
    return (path / "obstacle")
        .Invalid("deprecated, and obstacles is set too: set only obstacles");
  }
  if (in.no_obstacles() && (count > 0 || has_deprecated)) {
    return (path / "no_obstacles")
        .Invalid(count > 0 ? absl::StrCat("is true, but obstacles lists ", count, " discs")
                           : std::string("is true, but the deprecated obstacle is set"));
  }
  if (count > LocalizationOptions::kMaxObstacles) {
    return (path / "obstacles")
        .Invalid(absl::StrCat("at most ", LocalizationOptions::kMaxObstacles,
                              " obstacles are supported, got ", count));
  }
  const Disc canonical = LocalizationOptions::DefaultObstacles().front();
  if (in.no_obstacles()) {
    out->obstacles.clear();
  } else if (has_deprecated) {
    Disc disc = canonical;
    if (absl::Status s = ReadDisc(deprecated, path / "obstacle", &disc); !s.ok()) return s;
    out->obstacles = {disc};
  } else if (count > 0) {
    out->obstacles.clear();
    for (int i = 0; i < count; ++i) {
      Disc disc = canonical;
      if (absl::Status s =
              ReadDisc(in.obstacles(i), path / absl::StrCat("obstacles[", i, "]"), &disc);
          !s.ok()) {
        return s;
      }
      out->obstacles.push_back(disc);
    }
  }
  return absl::OkStatus();
}

absl::Status ReadLocalization(const v1::LocalizationScenario& in, const FieldPath& path,
                              LocalizationOptions* out) {
  if (in.has_dt()) out->dt = in.dt();
  if (in.actions_size() > 0) {
    out->actions.clear();
    for (int i = 0; i < in.actions_size(); ++i) {
      const v1::LocalizationAction& action = in.actions(i);
      out->actions.push_back({action.name(), action.speed(), action.turn_rate()});
    }
  }
  if (in.landmarks_size() > 0) {
    out->landmarks.clear();
    for (int i = 0; i < in.landmarks_size(); ++i) {
      Eigen::Vector2d landmark;
      if (absl::Status s =
              ReadPoint(in.landmarks(i), path / absl::StrCat("landmarks[", i, "]"), &landmark);
          !s.ok()) {
        return s;
      }
      out->landmarks.push_back(landmark);
    }
  }
  if (in.has_range_noise_variance()) out->range_noise_variance = in.range_noise_variance();
  if (in.has_bearing_noise_variance()) out->bearing_noise_variance = in.bearing_noise_variance();
  // The core checks the noise mean as one vector; check each half here so that
  // the message names the proto field.
  if (in.has_control_noise_speed_mean()) {
    if (absl::Status s =
            RequireFinite(in.control_noise_speed_mean(), path / "control_noise_speed_mean");
        !s.ok()) {
      return s;
    }
    out->control_noise_mean(0) = in.control_noise_speed_mean();
  }
  if (in.has_control_noise_turn_rate_mean()) {
    if (absl::Status s =
            RequireFinite(in.control_noise_turn_rate_mean(), path / "control_noise_turn_rate_mean");
        !s.ok()) {
      return s;
    }
    out->control_noise_mean(1) = in.control_noise_turn_rate_mean();
  }
  if (in.has_control_noise_variance()) out->control_noise_variance = in.control_noise_variance();
  if (in.has_process_noise_floor()) out->process_noise_floor = in.process_noise_floor();
  if (in.has_goal()) {
    if (absl::Status s = ReadDisc(in.goal(), path / "goal", &out->goal); !s.ok()) return s;
  }
  if (in.has_goal_reward()) out->goal_reward = in.goal_reward();
  if (absl::Status s = ReadObstacles(in, path, out); !s.ok()) return s;
  if (in.has_obstacle_reward()) out->obstacle_reward = in.obstacle_reward();
  if (in.has_guidance_clearance()) out->guidance_clearance = in.guidance_clearance();
  if (in.has_state_cost()) {
    const v1::StateCost& cost = in.state_cost();
    if (cost.has_xi()) out->state_cost(0) = cost.xi();
    if (cost.has_eta()) out->state_cost(1) = cost.eta();
    if (cost.has_theta()) out->state_cost(2) = cost.theta();
  }
  if (in.has_action_cost()) {
    const v1::ActionCost& cost = in.action_cost();
    if (cost.has_speed()) out->action_cost(0) = cost.speed();
    if (cost.has_turn_rate()) out->action_cost(1) = cost.turn_rate();
  }
  if (in.has_discount()) out->discount = in.discount();
  if (in.has_initial_heading_mean()) out->initial_heading_mean = in.initial_heading_mean();
  if (in.has_initial_heading_stddev()) out->initial_heading_stddev = in.initial_heading_stddev();
  if (in.has_initial_position_mean()) {
    if (absl::Status s = ReadPoint(in.initial_position_mean(), path / "initial_position_mean",
                                   &out->initial_position_mean);
        !s.ok()) {
      return s;
    }
  }
  if (in.has_initial_position_covariance()) {
    const v1::SymmetricMatrix2& c = in.initial_position_covariance();
    out->initial_position_covariance << c.xx(), c.xy(), c.xy(), c.yy();
  }
  if (in.has_max_steps()) out->max_steps = in.max_steps();
  return absl::OkStatus();
}

// ---- filter ---------------------------------------------------------------

absl::StatusOr<ResamplingScheme> ReadResampling(v1::ResamplingScheme scheme,
                                                const FieldPath& path) {
  switch (scheme) {
    case v1::RESAMPLING_SCHEME_UNSPECIFIED:
    case v1::RESAMPLING_SCHEME_SYSTEMATIC:
      return ResamplingScheme::kSystematic;
    case v1::RESAMPLING_SCHEME_STRATIFIED:
      return ResamplingScheme::kStratified;
    case v1::RESAMPLING_SCHEME_MULTINOMIAL:
      return ResamplingScheme::kMultinomial;
    case v1::RESAMPLING_SCHEME_RESIDUAL:
      return ResamplingScheme::kResidual;
    default:
      return path.Invalid(
          absl::StrCat("unknown ResamplingScheme value ", static_cast<int>(scheme)));
  }
}

absl::StatusOr<FilterKind> ReadFilterKind(v1::FilterKind kind, const FieldPath& path) {
  switch (kind) {
    case v1::FILTER_KIND_UNSPECIFIED:
    case v1::FILTER_KIND_RBPF:
      return FilterKind::kRbpf;
    case v1::FILTER_KIND_SIRPF:
      return FilterKind::kSirpf;
    default:
      return path.Invalid(absl::StrCat("unknown FilterKind value ", static_cast<int>(kind)));
  }
}

absl::Status CheckParticleCap(int particles, const SessionLimits& limits, const FieldPath& path) {
  // The range the caller can use is this server's, not the core's wider one.
  if (particles < 1) {
    return path.Invalid(absl::StrCat("must be in [1, ", limits.max_particles,
                                     "] (server --max-particles), got ", particles));
  }
  if (particles > limits.max_particles) {
    return path.Invalid(absl::StrCat("must be <= ", limits.max_particles,
                                     " (server --max-particles), got ", particles));
  }
  return absl::OkStatus();
}

absl::Status ReadFilter(const v1::FilterConfig& in, const SessionLimits& limits,
                        const FieldPath& path, AgentConfig* out) {
  absl::StatusOr<FilterKind> kind = ReadFilterKind(in.kind(), path / "kind");
  if (!kind.ok()) return kind.status();
  out->filter = *kind;
  absl::StatusOr<ResamplingScheme> scheme = ReadResampling(in.resampling(), path / "resampling");
  if (!scheme.ok()) return scheme.status();

  if (*kind == FilterKind::kRbpf) {
    // A field of the other filter is refused rather than ignored: a caller
    // who sets it believes it does something.
    if (in.has_regularization_bandwidth()) {
      return (path / "regularization_bandwidth").Invalid("only used by FILTER_KIND_SIRPF");
    }
    if (in.has_recovery_bandwidth()) {
      return (path / "recovery_bandwidth").Invalid("only used by FILTER_KIND_SIRPF");
    }
    RbpfOptions& rbpf = out->rbpf;
    if (in.has_particles()) rbpf.num_particles = in.particles();
    if (in.has_ess_threshold()) rbpf.resample_threshold = in.ess_threshold();
    rbpf.resampling = *scheme;
    if (in.has_ukf()) {
      const v1::UkfConfig& ukf = in.ukf();
      if (ukf.has_alpha()) rbpf.ukf.alpha = ukf.alpha();
      if (ukf.has_beta()) rbpf.ukf.beta = ukf.beta();
      if (ukf.has_kappa()) rbpf.ukf.kappa = ukf.kappa();
      if (ukf.has_min_eigenvalue()) rbpf.ukf.min_eigenvalue = ukf.min_eigenvalue();
      if (ukf.has_max_relinearizations()) {
        rbpf.ukf.max_relinearizations = ukf.max_relinearizations();
      }
      if (ukf.has_relinearization_trigger()) {
        rbpf.ukf.relinearization_trigger = ukf.relinearization_trigger();
      }
      if (ukf.has_relinearization_tolerance()) {
        rbpf.ukf.relinearization_tolerance = ukf.relinearization_tolerance();
      }
    }
    if (in.has_recovery_covariance_inflation()) {
      rbpf.recovery_covariance_inflation = in.recovery_covariance_inflation();
    }
    return CheckParticleCap(rbpf.num_particles, limits, path / "particles");
  }

  if (in.has_ukf()) return (path / "ukf").Invalid("only used by FILTER_KIND_RBPF");
  if (in.has_recovery_covariance_inflation()) {
    return (path / "recovery_covariance_inflation").Invalid("only used by FILTER_KIND_RBPF");
  }
  SirpfOptions& sirpf = out->sirpf;
  if (in.has_particles()) sirpf.num_particles = in.particles();
  if (in.has_ess_threshold()) sirpf.resample_threshold = in.ess_threshold();
  sirpf.resampling = *scheme;
  if (in.has_regularization_bandwidth()) {
    sirpf.regularization_bandwidth = in.regularization_bandwidth();
  }
  if (in.has_recovery_bandwidth()) sirpf.recovery_bandwidth = in.recovery_bandwidth();
  return CheckParticleCap(sirpf.num_particles, limits, path / "particles");
}

// ---- planner --------------------------------------------------------------

absl::StatusOr<PlannerAlgorithm> ReadAlgorithm(v1::PlannerAlgorithm algorithm, FilterKind filter,
                                               const FieldPath& path) {
  switch (algorithm) {
    case v1::PLANNER_ALGORITHM_UNSPECIFIED:
      // The paper's pairing: RB-POMCPOW on the RBPF, POMCPOW on the SIRPF.
      return filter == FilterKind::kRbpf ? PlannerAlgorithm::kRbPomcpow
                                         : PlannerAlgorithm::kPomcpow;
    case v1::PLANNER_ALGORITHM_RB_POMCPOW:
      return PlannerAlgorithm::kRbPomcpow;
    case v1::PLANNER_ALGORITHM_POMCPOW:
      return PlannerAlgorithm::kPomcpow;
    case v1::PLANNER_ALGORITHM_POMCPOW_RB_SAMPLED:
      return PlannerAlgorithm::kPomcpowRbSampled;
    case v1::PLANNER_ALGORITHM_RB_POMCP:
      return PlannerAlgorithm::kRbPomcp;
    case v1::PLANNER_ALGORITHM_POMCP:
      return PlannerAlgorithm::kPomcp;
    default:
      return path.Invalid(
          absl::StrCat("unknown PlannerAlgorithm value ", static_cast<int>(algorithm)));
  }
}

// UNSPECIFIED keeps *out: the preset's (or the default) policy.
absl::Status ReadRolloutPolicy(v1::RolloutPolicy policy, const FieldPath& path,
                               RolloutPolicyKind* out) {
  switch (policy) {
    case v1::ROLLOUT_POLICY_UNSPECIFIED:
      return absl::OkStatus();
    case v1::ROLLOUT_POLICY_RANDOM:
      *out = RolloutPolicyKind::kRandom;
      return absl::OkStatus();
    case v1::ROLLOUT_POLICY_HEURISTIC:
      *out = RolloutPolicyKind::kHeuristic;
      return absl::OkStatus();
    case v1::ROLLOUT_POLICY_GUIDED:
      *out = RolloutPolicyKind::kGuided;
      return absl::OkStatus();
    default:
      return path.Invalid(absl::StrCat("unknown RolloutPolicy value ", static_cast<int>(policy)));
  }
}

// UNSPECIFIED keeps *out: the preset's (or the default) leaf value.
absl::Status ReadLeafValue(v1::LeafValue value, const FieldPath& path, LeafValueKind* out) {
  switch (value) {
    case v1::LEAF_VALUE_UNSPECIFIED:
      return absl::OkStatus();
    case v1::LEAF_VALUE_ROLLOUT:
      *out = LeafValueKind::kRollout;
      return absl::OkStatus();
    case v1::LEAF_VALUE_ZERO:
      *out = LeafValueKind::kZero;
      return absl::OkStatus();
    case v1::LEAF_VALUE_HEURISTIC:
      *out = LeafValueKind::kHeuristic;
      return absl::OkStatus();
    default:
      return path.Invalid(absl::StrCat("unknown LeafValue value ", static_cast<int>(value)));
  }
}

// "" keeps *out (PlannerOptions(), the tuned defaults); a name replaces it
// with that preset, on which the other fields are then written.
absl::Status ReadPreset(const std::string& name, const FieldPath& path, PlannerOptions* out) {
  if (name.empty()) return absl::OkStatus();
  absl::StatusOr<PlannerOptions> preset = PlannerPreset(name);
  if (!preset.ok()) {
    // The core says "planner.preset: <reason>"; the path is ours to give.
    absl::string_view reason = preset.status().message();
    absl::ConsumePrefix(&reason, "planner.preset: ");
    return path.Invalid(reason);
  }
  *out = *std::move(preset);
  return absl::OkStatus();
}

// Unset kind keeps the field's rule (the preset's, or the default), whose
// order an unset order keeps too; a kind that is set has order 3 unless
// `order` says otherwise.
absl::Status ReadQuadrature(const v1::QuadratureRule& in, const FieldPath& path,
                            QuadratureSpec* out) {
  switch (in.kind()) {
    case v1::QUADRATURE_KIND_UNSPECIFIED:
      break;
    case v1::QUADRATURE_KIND_MEAN:
      *out = {QuadratureKind::kMean, 1};
      break;
    case v1::QUADRATURE_KIND_MONTE_CARLO:
      *out = {QuadratureKind::kMonteCarlo, 3};
      break;
    case v1::QUADRATURE_KIND_GAUSS_HERMITE:
      *out = {QuadratureKind::kGaussHermite, 3};
      break;
    case v1::QUADRATURE_KIND_SMOLYAK:
      *out = {QuadratureKind::kSmolyak, 3};
      break;
    default:
      return (path / "kind")
          .Invalid(absl::StrCat("unknown QuadratureKind value ", static_cast<int>(in.kind())));
  }
  if (in.has_order()) out->order = in.order();
  if (absl::Status s = out->Validate(); !s.ok()) return path.Invalid(s.message());
  return absl::OkStatus();
}

absl::Status ReadPlanner(const v1::PlannerConfig& in, const SessionLimits& limits,
                         const FieldPath& path, SessionSettings* out) {
  PlannerOptions& planner = out->agent.planner;
  // The preset first: every field set below overrides its value. The
  // algorithm is not part of it (unset, it follows the filter).
  if (absl::Status s = ReadPreset(in.preset(), path / "preset", &planner); !s.ok()) return s;
  absl::StatusOr<PlannerAlgorithm> algorithm =
      ReadAlgorithm(in.algorithm(), out->agent.filter, path / "algorithm");
  if (!algorithm.ok()) return algorithm.status();
  planner.algorithm = *algorithm;
  if (NeedsRbBelief(planner.algorithm) && out->agent.filter != FilterKind::kRbpf) {
    return (path / "algorithm")
        .Invalid(absl::StrCat(PlannerAlgorithmName(planner.algorithm),
                              " needs an RBPF belief (filter.kind FILTER_KIND_RBPF)"));
  }
  // The budget rule (docs/API.md): no cap unless one is asked for, here or
  // by a preset that defines one; a plan then searches until its budget.
  out->iteration_cap = PresetFixesIterationCap(in.preset()) ? planner.max_iterations : 0;
  if (in.has_max_iterations()) {
    if (in.max_iterations() < 0) {
      return (path / "max_iterations")
          .Invalid(absl::StrCat("must be >= 0 (0: no cap), got ", in.max_iterations()));
    }
    out->iteration_cap = in.max_iterations();
  }
  // The core's own fallback cap follows, so that the agent alone agrees
  // (it is checked against PlannerOptions::kMaxIterations below).
  if (out->iteration_cap > 0) planner.max_iterations = static_cast<int>(out->iteration_cap);
  out->default_budget = std::min(limits.default_budget, limits.max_budget);
  if (in.has_default_budget()) {
    absl::StatusOr<absl::Duration> budget =
        PositiveDurationFromProto(in.default_budget(), (path / "default_budget").str());
    if (!budget.ok()) return budget.status();
    out->default_budget = *budget;
  }
  if (in.has_max_depth()) planner.max_depth = in.max_depth();
  if (in.has_exploration_constant()) planner.exploration_constant = in.exploration_constant();
  if (in.has_action_widening_k()) planner.action_widening_k = in.action_widening_k();
  if (in.has_action_widening_alpha()) planner.action_widening_alpha = in.action_widening_alpha();
  if (in.has_observation_widening_k()) {
    planner.observation_widening_k = in.observation_widening_k();
  }
  if (in.has_observation_widening_alpha()) {
    planner.observation_widening_alpha = in.observation_widening_alpha();
  }
  if (in.has_discount_epsilon()) planner.discount_epsilon = in.discount_epsilon();
  if (in.has_simulate_quadrature()) {
    if (absl::Status s = ReadQuadrature(in.simulate_quadrature(), path / "simulate_quadrature",
                                        &planner.simulate_quadrature);
        !s.ok()) {
      return s;
    }
  }
  if (in.has_rollout_quadrature()) {
    if (absl::Status s = ReadQuadrature(in.rollout_quadrature(), path / "rollout_quadrature",
                                        &planner.rollout_quadrature);
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s =
          ReadRolloutPolicy(in.rollout_policy(), path / "rollout_policy", &planner.rollout_policy);
      !s.ok()) {
    return s;
  }
  if (absl::Status s = ReadLeafValue(in.leaf_value(), path / "leaf_value", &planner.leaf_value);
      !s.ok()) {
    return s;
  }
  if (in.has_condition_on_survival()) {
    planner.condition_on_survival = in.condition_on_survival();
  }
  if (in.has_max_rollout_depth()) planner.max_rollout_depth = in.max_rollout_depth();
  if (in.has_observation_key_resolution()) {
    planner.observation_key_resolution = in.observation_key_resolution();
  }
  if (in.has_threads()) planner.threads = in.threads();
  if (planner.threads > limits.workers) {
    return (path / "threads")
        .Invalid(absl::StrCat("must be <= ", limits.workers, " (server --workers), got ",
                              planner.threads));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<SessionSettings> SessionSettingsFromProto(const v1::SessionConfig& config,
                                                         const SessionLimits& limits,
                                                         uint64_t seed_if_unset,
                                                         absl::string_view field_path) {
  const FieldPath root{std::string(field_path)};
  SessionSettings settings;
  AgentConfig& agent = settings.agent;
  if (config.has_localization()) {
    if (absl::Status s =
            ReadLocalization(config.localization(), root / "localization", &agent.scenario);
        !s.ok()) {
      return s;
    }
  }
  if (absl::Status s = ReadFilter(config.filter(), limits, root / "filter", &agent); !s.ok()) {
    return s;
  }
  if (absl::Status s = ReadPlanner(config.planner(), limits, root / "planner", &settings);
      !s.ok()) {
    return s;
  }
  agent.seed = config.has_seed() ? config.seed() : seed_if_unset;

  // Range checks of the core, part by part so that each message can be
  // mapped to its proto path, then the whole (cross-part rules).
  if (absl::Status s = agent.scenario.Validate(); !s.ok()) return RewriteCoreError(s, root);
  const absl::Status filter_status = agent.filter == FilterKind::kRbpf
                                         ? agent.rbpf.Validate(LocalizationModel::kAlphaDim)
                                         : agent.sirpf.Validate();
  if (!filter_status.ok()) return RewriteCoreError(filter_status, root);
  if (absl::Status s = agent.planner.Validate(); !s.ok()) return RewriteCoreError(s, root);
  if (absl::Status s = agent.Validate(); !s.ok()) return RewriteCoreError(s, root);
  return settings;
}

}  // namespace rbplan::server
