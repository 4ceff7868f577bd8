#include "client/load/load_options.h"

#include <google/protobuf/descriptor.h>

#include <cmath>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"

namespace rbplan::load {

absl::StatusOr<LoadMode> ParseLoadMode(absl::string_view text) {
  const std::string mode = absl::AsciiStrToLower(text);
  if (mode == "plan") return LoadMode::kPlan;
  if (mode == "step") return LoadMode::kStep;
  if (mode == "run") return LoadMode::kRun;
  return absl::InvalidArgumentError(
      absl::StrCat("mode: \"", text, "\" is not one of plan, step, run"));
}

std::string LoadModeName(LoadMode mode) {
  switch (mode) {
    case LoadMode::kPlan:
      return "plan";
    case LoadMode::kStep:
      return "step";
    case LoadMode::kRun:
      return "run";
  }
  return "unknown";
}

absl::StatusOr<ReportFormat> ParseReportFormat(absl::string_view text) {
  const std::string format = absl::AsciiStrToLower(text);
  if (format == "text") return ReportFormat::kText;
  if (format == "json") return ReportFormat::kJson;
  return absl::InvalidArgumentError(absl::StrCat("format: \"", text, "\" is not text or json"));
}

absl::StatusOr<Warmup> ParseWarmup(absl::string_view text) {
  Warmup warmup;
  text = absl::StripAsciiWhitespace(text);
  if (text.empty()) return warmup;
  // A bare integer counts calls; anything else must be an absl duration, so
  // "100" and "100ms" cannot be confused.
  if (int64_t calls = 0; absl::SimpleAtoi(text, &calls)) {
    if (calls < 0) return absl::InvalidArgumentError(absl::StrCat("warmup: ", calls, " < 0"));
    warmup.calls = calls;
    return warmup;
  }
  absl::Duration duration;
  if (!absl::ParseDuration(text, &duration) || duration < absl::ZeroDuration() ||
      duration == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError(absl::StrCat(
        "warmup: \"", text, "\" is neither a call count (100) nor a finite duration (2s)"));
  }
  warmup.duration = duration;
  return warmup;
}

std::string WarmupToString(const Warmup& warmup) {
  if (warmup.calls > 0) return absl::StrCat(warmup.calls, " calls");
  if (warmup.duration > absl::ZeroDuration()) return absl::FormatDuration(warmup.duration);
  return "none";
}

absl::Status LoadOptions::Validate() const {
  if (server.empty()) return absl::InvalidArgumentError("server: empty address");
  if (concurrency < 1) {
    return absl::InvalidArgumentError(absl::StrCat("concurrency: must be >= 1, got ", concurrency));
  }
  if (sessions < 0) {
    return absl::InvalidArgumentError(absl::StrCat("sessions: must be >= 0, got ", sessions));
  }
  if (sessions > 0 && sessions < concurrency) {
    // A thread without a session would have nothing to call.
    return absl::InvalidArgumentError(
        absl::StrCat("sessions: ", sessions, " is fewer than the concurrency ", concurrency));
  }
  if (connections < 1 || connections > concurrency) {
    return absl::InvalidArgumentError(absl::StrCat(
        "connections: must be in [1, concurrency = ", concurrency, "], got ", connections));
  }
  if (calls.has_value() == duration.has_value()) {
    return absl::InvalidArgumentError("give exactly one of calls and duration");
  }
  if (calls && *calls < 1) {
    return absl::InvalidArgumentError(absl::StrCat("calls: must be >= 1, got ", *calls));
  }
  if (duration && (*duration <= absl::ZeroDuration() || *duration == absl::InfiniteDuration())) {
    return absl::InvalidArgumentError("duration: must be finite and > 0");
  }
  if (!std::isfinite(rate) || rate < 0.0) {
    return absl::InvalidArgumentError("rate: must be a finite number >= 0 (0: closed loop)");
  }
  if (budget <= absl::ZeroDuration() || budget == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("budget: must be finite and > 0");
  }
  if (deadline_margin < absl::ZeroDuration() || deadline_margin == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("deadline_margin: must be finite and >= 0");
  }
  if (iterations && *iterations < 1) {
    return absl::InvalidArgumentError(absl::StrCat("iterations: must be >= 1, got ", *iterations));
  }
  if (absl::Status valid = session.Validate(); !valid.ok()) return valid;
  if (absl::Status valid = retry.Validate(); !valid.ok()) return valid;
  if (max_p99_ms && !(*max_p99_ms > 0.0 && std::isfinite(*max_p99_ms))) {
    return absl::InvalidArgumentError("max_p99: must be a finite number of ms > 0");
  }
  if (max_time <= absl::ZeroDuration() || max_time == absl::InfiniteDuration()) {
    return absl::InvalidArgumentError("max_time: must be finite and > 0");
  }
  if (connect_timeout <= absl::ZeroDuration()) {
    return absl::InvalidArgumentError("connect_timeout: must be > 0");
  }
  if (server_pid < 0) return absl::InvalidArgumentError("server_pid: must be >= 0");
  return absl::OkStatus();
}

absl::StatusOr<rbplan::v1::SessionConfig> LoadOptions::CreateConfig() const {
  rbplan::v1::SessionConfig out = config ? *config : client::DefaultSessionConfig();
  if (absl::Status applied = client::ApplySessionSettings(session, &out); !applied.ok()) {
    return applied;
  }
  return out;
}

std::string LoadOptions::ScenarioName() const {
  if (!config) return "localization";
  // By the oneof's field, so that a model added to the contract needs no
  // line here.
  const google::protobuf::OneofDescriptor* oneof =
      rbplan::v1::SessionConfig::descriptor()->FindOneofByName("scenario");
  const google::protobuf::FieldDescriptor* field =
      oneof != nullptr ? config->GetReflection()->GetOneofFieldDescriptor(*config, oneof) : nullptr;
  // Unset: the server's canonical scenario, localization's.
  if (field == nullptr) return "localization";
  if (field->number() == rbplan::v1::SessionConfig::kNamedFieldNumber) {
    return config->named().model();
  }
  return field->name();
}

}  // namespace rbplan::load
