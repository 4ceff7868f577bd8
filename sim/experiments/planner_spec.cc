#include "sim/experiments/planner_spec.h"

#include <vector>

#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"

namespace rbplan::sim::experiments {
namespace {

absl::Status Bad(absl::string_view spec, absl::string_view key, absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat("planner spec \"", spec, "\": ", key, ": ", why));
}

}  // namespace

absl::StatusOr<PlannerPoint> ParsePlannerPoint(const std::string& spec) {
  const size_t colon = spec.find(':');
  if (colon == std::string::npos || colon == 0) {
    return Bad(spec, "label", "expected LABEL:key=value;...");
  }
  PlannerPoint point;
  point.label = spec.substr(0, colon);
  const std::string body = spec.substr(colon + 1);
  std::vector<std::pair<std::string, std::string>> pairs;
  for (absl::string_view item : absl::StrSplit(body, ';', absl::SkipWhitespace())) {
    const size_t eq = item.find('=');
    if (eq == absl::string_view::npos) return Bad(spec, item, "expected key=value");
    pairs.emplace_back(std::string(absl::StripAsciiWhitespace(item.substr(0, eq))),
                       std::string(absl::StripAsciiWhitespace(item.substr(eq + 1))));
  }
  PlannerOptions& planner = point.agent.planner;
  // The preset first, whatever its position, so that other keys refine it.
  for (const auto& [key, value] : pairs) {
    if (key != "preset") continue;
    absl::StatusOr<PlannerOptions> preset = PlannerPreset(value);
    if (!preset.ok()) return Bad(spec, key, preset.status().message());
    planner = *preset;
  }
  bool filter_set = false;
  int particles = 0;
  for (const auto& [key, value] : pairs) {
    double number = 0.0;
    const bool numeric = absl::SimpleAtod(value, &number);
    const auto need_number = [&]() -> absl::Status {
      return numeric ? absl::OkStatus() : Bad(spec, key, "expected a number");
    };
    if (key == "preset") continue;
    if (key == "algo") {
      absl::StatusOr<PlannerAlgorithm> algorithm = ParsePlannerAlgorithm(value);
      if (!algorithm.ok()) return Bad(spec, key, algorithm.status().message());
      planner.algorithm = *algorithm;
    } else if (key == "filter") {
      absl::StatusOr<FilterKind> kind = ParseFilterKind(value);
      if (!kind.ok()) return Bad(spec, key, kind.status().message());
      point.agent.filter = *kind;
      filter_set = true;
    } else if (key == "sim" || key == "rollout_rule") {
      absl::StatusOr<QuadratureSpec> rule = ParseQuadratureSpec(value);
      if (!rule.ok()) return Bad(spec, key, rule.status().message());
      (key == "sim" ? planner.simulate_quadrature : planner.rollout_quadrature) = *rule;
    } else if (key == "policy") {
      absl::StatusOr<RolloutPolicyKind> policy = ParseRolloutPolicy(value);
      if (!policy.ok()) return Bad(spec, key, policy.status().message());
      planner.rollout_policy = *policy;
    } else if (key == "leaf") {
      absl::StatusOr<LeafValueKind> leaf = ParseLeafValue(value);
      if (!leaf.ok()) return Bad(spec, key, leaf.status().message());
      planner.leaf_value = *leaf;
    } else if (key == "survival") {
      if (value != "0" && value != "1") return Bad(spec, key, "expected 0 or 1");
      planner.condition_on_survival = value == "1";
    } else {
      if (absl::Status s = need_number(); !s.ok()) return s;
      if (key == "c") {
        planner.exploration_constant = number;
      } else if (key == "ka") {
        planner.action_widening_k = number;
      } else if (key == "aa") {
        planner.action_widening_alpha = number;
      } else if (key == "ko") {
        planner.observation_widening_k = number;
      } else if (key == "ao") {
        planner.observation_widening_alpha = number;
      } else if (key == "depth") {
        planner.max_depth = static_cast<int>(number);
      } else if (key == "rollout_depth") {
        planner.max_rollout_depth = static_cast<int>(number);
      } else if (key == "iterations") {
        planner.max_iterations = static_cast<int>(number);
      } else if (key == "threads") {
        planner.threads = static_cast<int>(number);
      } else if (key == "particles") {
        particles = static_cast<int>(number);
      } else {
        return Bad(spec, key, "unknown key");
      }
    }
  }
  if (!filter_set) {
    point.agent.filter = NeedsRbBelief(planner.algorithm) ? FilterKind::kRbpf : FilterKind::kSirpf;
  }
  if (point.agent.filter == FilterKind::kRbpf) {
    point.agent.rbpf.num_particles = particles > 0 ? particles : 100;
    point.filter_label = absl::StrCat("rbpf-", point.agent.rbpf.num_particles);
  } else {
    point.agent.sirpf.num_particles = particles > 0 ? particles : 1000;
    point.filter_label = absl::StrCat("sirpf-", point.agent.sirpf.num_particles);
  }
  if (absl::Status s = point.agent.Validate(); !s.ok()) return Bad(spec, "config", s.message());
  return point;
}

}  // namespace rbplan::sim::experiments
