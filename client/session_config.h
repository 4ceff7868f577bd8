#ifndef RBPLAN_CLIENT_SESSION_CONFIG_H_
#define RBPLAN_CLIENT_SESSION_CONFIG_H_

// Building a SessionConfig without spelling out the proto. The server fills in
// every number left unset (proto/rbplan/v1/config.proto documents each
// default), so these helpers set only what the caller chose: the client never
// carries a second copy of the server's defaults that could drift from them.

#include <cstdint>
#include <map>
#include <optional>
#include <string>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "absl/time/time.h"
#include "rbplan/v1/config.pb.h"

namespace rbplan::client {

// The choices a user makes most often; everything else keeps the server's
// default. A field left empty is left unset in the config.
struct SessionSettings {
  std::optional<rbplan::v1::FilterKind> filter;
  std::optional<int32_t> particles;
  std::optional<rbplan::v1::PlannerAlgorithm> planner;
  // PlannerConfig.max_iterations: the iteration cap of a plan that asks for
  // none (0: no cap; unset: the server's default, none).
  std::optional<int32_t> iterations;
  // PlannerConfig.default_budget: the time budget of a plan that names
  // neither a budget nor a cap.
  std::optional<absl::Duration> default_budget;
  std::optional<int32_t> threads;
  std::optional<uint64_t> seed;
  // PlannerConfig.rollout_policy, .leaf_value, .condition_on_survival.
  std::optional<rbplan::v1::RolloutPolicy> rollout_policy;
  std::optional<rbplan::v1::LeafValue> leaf_value;
  std::optional<bool> condition_on_survival;
  // PlannerConfig.preset ("default", "paper"): the server knows the names and
  // refuses others; the fields above and the config's own override it.
  std::optional<std::string> planner_preset;

  // OK, or the first reason the server would refuse these settings for
  // (non-positive counts or budget, an UNSPECIFIED enum set explicitly).
  absl::Status Validate() const;
};

// The planner flags rbplan, rbplan-sim and rbplan-load share, as typed:
// --rollout-policy, --leaf-value, --condition-on-survival, --planner-preset.
// Empty (or unset) means "not given".
struct PlannerFlags {
  std::string rollout_policy;  // random, heuristic, guided
  std::string leaf_value;      // rollout, zero, heuristic
  std::optional<bool> condition_on_survival;
  std::string preset;  // default, paper
};

// Parses the flags that are given into `settings`; INVALID_ARGUMENT naming
// the flag (--leaf-value: unknown leaf value "x"; ...) otherwise. The preset's
// name is passed on as typed, for the server to check.
absl::Status ApplyPlannerFlags(const PlannerFlags& flags, SessionSettings* settings);

// The session flags as typed: empty (or unset) when not given.
struct SessionFlags {
  std::string filter;  // rbpf, sirpf
  std::optional<int32_t> particles;
  std::string planner;  // rb-pomcpow, pomcpow, pomcpow-rb-sampled, rb-pomcp, pomcp
  PlannerFlags planner_flags;
};

// Writes the session flags that are given over `settings`; the first
// name that does not parse is INVALID_ARGUMENT (unknown filter kind "x"; ...;
// --leaf-value: unknown leaf value "y"; ...). The preset's name is passed on
// as typed, for the server to check. The flags themselves are
// client/session_flags.h's; this is their parsing, which the CLI also runs
// on the values its create command was given.
absl::Status ApplySessionFlagValues(const SessionFlags& flags, SessionSettings* settings);

// The canonical problem: the localization scenario (an empty message, so every
// number is the canonical scenario's, docs/ARCHITECTURE.md, The canonical
// scenario) and nothing else set, which the server reads as an
// RBPF of 100 particles planned with RB-POMCPOW.
rbplan::v1::SessionConfig DefaultSessionConfig();

// A model served by name (ListModels' scenario_field "named", e.g. a model
// plug-in such as "light-dark", docs/MODELS.md): SessionConfig.named with
// `parameters` (the model's ModelParameter names and values) as
// NamedScenario.parameters, and nothing else set. Parameters left out take
// the model's defaults; the server checks them against the model's schema
// (INVALID_ARGUMENT naming session_config.named.parameters.NAME). Apply
// SessionSettings over it with ApplySessionSettings.
rbplan::v1::SessionConfig NamedModelConfig(absl::string_view model,
                                           const std::map<std::string, double>& parameters = {});

// Writes the settings that are present over `config`, leaving the rest as it
// is; so a config read from JSON can be adjusted by a few flags.
absl::Status ApplySessionSettings(const SessionSettings& settings,
                                  rbplan::v1::SessionConfig* config);

// DefaultSessionConfig() with `settings` applied.
absl::StatusOr<rbplan::v1::SessionConfig> MakeSessionConfig(const SessionSettings& settings);

// A SessionConfig from its proto3 JSON form (field names in lowerCamelCase or
// as in the .proto, enums by name). Unknown fields are an error, so that a
// typo does not silently fall back to a default.
absl::StatusOr<rbplan::v1::SessionConfig> SessionConfigFromJson(absl::string_view json);

// Lenient enum spellings for command lines: "rbpf", "RBPF" and
// "FILTER_KIND_RBPF" all name the same kind; '-' and '_' are interchangeable.
absl::StatusOr<rbplan::v1::FilterKind> ParseFilterKind(absl::string_view text);
absl::StatusOr<rbplan::v1::PlannerAlgorithm> ParsePlannerAlgorithm(absl::string_view text);
absl::StatusOr<rbplan::v1::RolloutPolicy> ParseRolloutPolicy(absl::string_view text);
absl::StatusOr<rbplan::v1::LeafValue> ParseLeafValue(absl::string_view text);

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_SESSION_CONFIG_H_
