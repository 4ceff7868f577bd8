// SessionSettings → SessionConfig with every field set: what Session.config
// shows, so that a caller sees the values in force and can replay a session.

#include "wire/config_conversion.h"
#include "wire/proto_time.h"
#include "wire/scenario_codec.h"

namespace rbplan::server {
namespace {

v1::ResamplingScheme ResamplingToProto(ResamplingScheme scheme) {
  switch (scheme) {
    case ResamplingScheme::kSystematic:
      return v1::RESAMPLING_SCHEME_SYSTEMATIC;
    case ResamplingScheme::kStratified:
      return v1::RESAMPLING_SCHEME_STRATIFIED;
    case ResamplingScheme::kMultinomial:
      return v1::RESAMPLING_SCHEME_MULTINOMIAL;
    case ResamplingScheme::kResidual:
      return v1::RESAMPLING_SCHEME_RESIDUAL;
  }
  return v1::RESAMPLING_SCHEME_UNSPECIFIED;
}

v1::FilterConfig FilterToProto(const AgentConfig& in) {
  v1::FilterConfig out;
  if (in.filter == FilterKind::kRbpf) {
    out.set_kind(v1::FILTER_KIND_RBPF);
    out.set_particles(in.rbpf.num_particles);
    out.set_ess_threshold(in.rbpf.resample_threshold);
    out.set_resampling(ResamplingToProto(in.rbpf.resampling));
    out.mutable_ukf()->set_alpha(in.rbpf.ukf.alpha);
    out.mutable_ukf()->set_beta(in.rbpf.ukf.beta);
    out.mutable_ukf()->set_kappa(in.rbpf.ukf.kappa);
    out.mutable_ukf()->set_min_eigenvalue(in.rbpf.ukf.min_eigenvalue);
    out.mutable_ukf()->set_max_relinearizations(in.rbpf.ukf.max_relinearizations);
    out.mutable_ukf()->set_relinearization_trigger(in.rbpf.ukf.relinearization_trigger);
    out.mutable_ukf()->set_relinearization_tolerance(in.rbpf.ukf.relinearization_tolerance);
    out.set_recovery_covariance_inflation(in.rbpf.recovery_covariance_inflation);
  } else {
    out.set_kind(v1::FILTER_KIND_SIRPF);
    out.set_particles(in.sirpf.num_particles);
    out.set_ess_threshold(in.sirpf.resample_threshold);
    out.set_resampling(ResamplingToProto(in.sirpf.resampling));
    out.set_regularization_bandwidth(in.sirpf.regularization_bandwidth);
    out.set_recovery_bandwidth(in.sirpf.recovery_bandwidth);
  }
  return out;
}

v1::PlannerAlgorithm AlgorithmToProto(PlannerAlgorithm algorithm) {
  switch (algorithm) {
    case PlannerAlgorithm::kRbPomcpow:
      return v1::PLANNER_ALGORITHM_RB_POMCPOW;
    case PlannerAlgorithm::kPomcpow:
      return v1::PLANNER_ALGORITHM_POMCPOW;
    case PlannerAlgorithm::kPomcpowRbSampled:
      return v1::PLANNER_ALGORITHM_POMCPOW_RB_SAMPLED;
    case PlannerAlgorithm::kRbPomcp:
      return v1::PLANNER_ALGORITHM_RB_POMCP;
    case PlannerAlgorithm::kPomcp:
      return v1::PLANNER_ALGORITHM_POMCP;
  }
  return v1::PLANNER_ALGORITHM_UNSPECIFIED;
}

v1::QuadratureRule QuadratureToProto(const QuadratureSpec& spec) {
  v1::QuadratureRule out;
  switch (spec.kind) {
    case QuadratureKind::kMean:
      out.set_kind(v1::QUADRATURE_KIND_MEAN);
      break;
    case QuadratureKind::kMonteCarlo:
      out.set_kind(v1::QUADRATURE_KIND_MONTE_CARLO);
      break;
    case QuadratureKind::kGaussHermite:
      out.set_kind(v1::QUADRATURE_KIND_GAUSS_HERMITE);
      break;
    case QuadratureKind::kSmolyak:
      out.set_kind(v1::QUADRATURE_KIND_SMOLYAK);
      break;
    case QuadratureKind::kCubature:
      out.set_kind(v1::QUADRATURE_KIND_CUBATURE);
      break;
    case QuadratureKind::kAuto:
      out.set_kind(v1::QUADRATURE_KIND_AUTO);
      break;
  }
  out.set_order(spec.order);
  return out;
}

v1::RolloutPolicy RolloutPolicyToProto(RolloutPolicyKind kind) {
  switch (kind) {
    case RolloutPolicyKind::kRandom:
      return v1::ROLLOUT_POLICY_RANDOM;
    case RolloutPolicyKind::kHeuristic:
      return v1::ROLLOUT_POLICY_HEURISTIC;
    case RolloutPolicyKind::kGuided:
      return v1::ROLLOUT_POLICY_GUIDED;
  }
  return v1::ROLLOUT_POLICY_UNSPECIFIED;
}

v1::LeafValue LeafValueToProto(LeafValueKind kind) {
  switch (kind) {
    case LeafValueKind::kRollout:
      return v1::LEAF_VALUE_ROLLOUT;
    case LeafValueKind::kZero:
      return v1::LEAF_VALUE_ZERO;
    case LeafValueKind::kHeuristic:
      return v1::LEAF_VALUE_HEURISTIC;
  }
  return v1::LEAF_VALUE_UNSPECIFIED;
}

// `preset` stays empty: the values a preset would have set are all spelled
// out, so the config reads back to the same settings without it.
v1::PlannerConfig PlannerToProto(const SessionSettings& settings) {
  const PlannerOptions& in = settings.agent.planner;
  v1::PlannerConfig out;
  out.set_algorithm(AlgorithmToProto(in.algorithm));
  out.set_max_iterations(static_cast<int32_t>(settings.iteration_cap));
  DurationToProto(settings.default_budget, out.mutable_default_budget());
  out.set_max_depth(in.max_depth);
  out.set_exploration_constant(in.exploration_constant);
  out.set_action_widening_k(in.action_widening_k);
  out.set_action_widening_alpha(in.action_widening_alpha);
  out.set_observation_widening_k(in.observation_widening_k);
  out.set_observation_widening_alpha(in.observation_widening_alpha);
  out.set_discount_epsilon(in.discount_epsilon);
  *out.mutable_simulate_quadrature() = QuadratureToProto(in.simulate_quadrature);
  *out.mutable_rollout_quadrature() = QuadratureToProto(in.rollout_quadrature);
  out.set_rollout_policy(RolloutPolicyToProto(in.rollout_policy));
  out.set_max_rollout_depth(in.max_rollout_depth);
  out.set_observation_key_resolution(in.observation_key_resolution);
  out.set_threads(in.threads);
  out.set_leaf_value(LeafValueToProto(in.leaf_value));
  out.set_condition_on_survival(in.condition_on_survival);
  return out;
}

}  // namespace

v1::SessionConfig SessionSettingsToProto(const SessionSettings& settings,
                                         const ScenarioCodecs* models) {
  v1::SessionConfig out;
  const ScenarioCodecs& codecs = models != nullptr ? *models : ScenarioCodecs::BuiltIn();
  // A session's model is always served: its codec made its scenario.
  if (const ScenarioCodec* codec = codecs.ForModel(settings.agent.scenario->model_name());
      codec != nullptr) {
    codec->ToProto(*settings.agent.scenario, &out);
  }
  *out.mutable_filter() = FilterToProto(settings.agent);
  *out.mutable_planner() = PlannerToProto(settings);
  out.set_seed(settings.agent.seed);
  return out;
}

}  // namespace rbplan::server
