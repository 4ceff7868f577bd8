// SessionConfig (the wire) → SessionSettings (the core's AgentConfig plus the
// service's own fields). The conversion fills defaults, enforces the server's
// limits and delegates range checks to the core's Validate() methods, whose
// messages it rewrites from core field names to proto field paths. The way
// back is config_to_proto.cc.

#include "wire/config_conversion.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "absl/types/span.h"
#include "wire/proto_time.h"
#include "wire/scenario_codec.h"

namespace rbplan::server {
namespace {

// The core names fields after its option structs; the proto names some of
// them differently. Longest prefixes first.
constexpr std::pair<absl::string_view, absl::string_view> kCoreToProtoField[] = {
    {"filter.num_particles", "filter.particles"},
    {"filter.resample_threshold", "filter.ess_threshold"},
    {"ukf", "filter.ukf"},
    {"filter", "filter"},
    {"planner", "planner"},
};

// "filter.num_particles: reason" → "<root>.filter.particles: reason", and
// "scenario.x: reason" → "<root>.<scenario_field>.x: reason".
absl::Status RewriteCoreError(const absl::Status& status, const FieldPath& root,
                              absl::string_view scenario_field) {
  if (status.ok()) return status;
  const absl::string_view message = status.message();
  const std::pair<absl::string_view, absl::string_view> scenario_prefix[] = {
      {"scenario", scenario_field}};
  for (const auto prefixes :
       {absl::MakeConstSpan(scenario_prefix), absl::MakeConstSpan(kCoreToProtoField)}) {
    for (const auto& [core, proto] : prefixes) {
      if (!absl::StartsWith(message, core)) continue;
      const absl::string_view rest = message.substr(core.size());
      if (!rest.empty() && rest.front() != '.' && rest.front() != ':' && rest.front() != '[') {
        continue;
      }
      return absl::InvalidArgumentError(absl::StrCat(root.str(), ".", proto, rest));
    }
  }
  return absl::InvalidArgumentError(absl::StrCat(root.str(), ": ", message));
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

absl::Status CheckParticleCap(int particles, const ConfigLimits& limits, const FieldPath& path) {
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

absl::Status ReadFilter(const v1::FilterConfig& in, const ConfigLimits& limits,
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
    case v1::QUADRATURE_KIND_CUBATURE:
      *out = {QuadratureKind::kCubature, 1};
      break;
    case v1::QUADRATURE_KIND_AUTO:
      *out = {QuadratureKind::kAuto, 3};
      break;
    default:
      return (path / "kind")
          .Invalid(absl::StrCat("unknown QuadratureKind value ", static_cast<int>(in.kind())));
  }
  if (in.has_order()) out->order = in.order();
  if (absl::Status s = out->Validate(); !s.ok()) return path.Invalid(s.message());
  return absl::OkStatus();
}

absl::Status ReadPlanner(const v1::PlannerConfig& in, const ConfigLimits& limits,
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

// The scenario `config` carries, read by its model's codec in `models`
// (null: the built-in ones); *out untouched when none is set.
// *scenario_field: the SessionConfig field it came from ("localization",
// "named.parameters"), under which the core's "scenario.*" messages go.
absl::Status ReadScenario(const v1::SessionConfig& config, const FieldPath& root,
                          const ScenarioCodecs* models, std::string* scenario_field,
                          std::shared_ptr<const Scenario>* out) {
  if (config.scenario_case() == v1::SessionConfig::SCENARIO_NOT_SET) return absl::OkStatus();
  *scenario_field =
      v1::SessionConfig::descriptor()->FindFieldByNumber(config.scenario_case())->name();
  if (config.scenario_case() == v1::SessionConfig::kNamed) *scenario_field += ".parameters";
  const ScenarioCodecs& codecs = models != nullptr ? *models : ScenarioCodecs::BuiltIn();
  const ScenarioCodec* codec = codecs.ForConfig(config);
  if (codec == nullptr) {
    return (root / "named" / "model")
        .Invalid(absl::StrCat("model \"", config.named().model(), "\" is not served here (served: ",
                              absl::StrJoin(codecs.ModelNames(), ", "), ")"));
  }
  absl::StatusOr<std::shared_ptr<const Scenario>> scenario =
      codec->FromProto(config, root / *scenario_field);
  if (!scenario.ok()) return scenario.status();
  *out = *std::move(scenario);
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<SessionSettings> SessionSettingsFromProto(const v1::SessionConfig& config,
                                                         const ConfigLimits& limits,
                                                         uint64_t seed_if_unset,
                                                         absl::string_view field_path) {
  const FieldPath root{std::string(field_path)};
  SessionSettings settings;
  AgentConfig& agent = settings.agent;
  // The scenario, by its model's codec (wire/scenario_codec.h); unset: the
  // canonical one, which AgentConfig holds already.
  std::string scenario_field = "localization";
  if (absl::Status s = ReadScenario(config, root, limits.models, &scenario_field, &agent.scenario);
      !s.ok()) {
    return s;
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
  const auto rewrite = [&](const absl::Status& s) {
    return RewriteCoreError(s, root, scenario_field);
  };
  if (absl::Status s = agent.scenario->Validate(); !s.ok()) return rewrite(s);
  const absl::Status filter_status = agent.filter == FilterKind::kRbpf
                                         ? agent.rbpf.Validate(agent.scenario->analytic_dim())
                                         : agent.sirpf.Validate();
  if (!filter_status.ok()) return rewrite(filter_status);
  if (absl::Status s = agent.planner.Validate(); !s.ok()) return rewrite(s);
  if (absl::Status s = agent.Validate(); !s.ok()) return rewrite(s);
  return settings;
}

absl::StatusOr<std::shared_ptr<const Scenario>> ScenarioFromProto(const v1::SessionConfig& config,
                                                                  const ScenarioCodecs* models,
                                                                  absl::string_view field_path) {
  const FieldPath root{std::string(field_path)};
  std::shared_ptr<const Scenario> scenario = CanonicalScenario();
  std::string scenario_field = "localization";
  if (absl::Status s = ReadScenario(config, root, models, &scenario_field, &scenario); !s.ok()) {
    return s;
  }
  if (absl::Status s = scenario->Validate(); !s.ok()) {
    return RewriteCoreError(s, root, scenario_field);
  }
  return scenario;
}

}  // namespace rbplan::server
