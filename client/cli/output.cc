#include "client/cli/output.h"

#include <google/protobuf/struct.pb.h>
#include <google/protobuf/util/json_util.h>
#include <google/protobuf/util/time_util.h>

#include <algorithm>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/strip.h"
#include "client/conversions.h"

namespace rbplan::client::cli {
namespace {

// "(1, -0.785)": compact, and precise enough to copy back into a command.
template <typename Container>
std::string Vector(const Container& values) {
  return absl::StrCat("(",
                      absl::StrJoin(values, ", ",
                                    [](std::string* out, double value) {
                                      absl::StrAppend(out, absl::StrFormat("%.6g", value));
                                    }),
                      ")");
}

std::string EnumShortName(const std::string& full, absl::string_view prefix) {
  return std::string(absl::StripPrefix(full, prefix));
}

std::string DurationText(const google::protobuf::Duration& duration) {
  return absl::FormatDuration(FromProtoDuration(duration));
}

std::string SummaryText(const rbplan::v1::BeliefSummary& summary) {
  return absl::StrFormat("step %d, %d particles, ESS %.3f, mean %s", summary.step(),
                         summary.particles(), summary.normalized_ess(), Vector(summary.mean()));
}

// The mapped landmarks of a summary (search_rescue), one line each, in the
// label column of the lines around it; "" for a model without landmarks.
std::string LandmarksText(const rbplan::v1::BeliefSummary& summary) {
  std::string text;
  for (int i = 0; i < summary.landmarks_size(); ++i) {
    const rbplan::v1::LandmarkSummary& landmark = summary.landmarks(i);
    absl::StrAppend(&text, i == 0 ? "landmarks    " : "             ",
                    absl::StrFormat("%2d  mean %s  covariance %s  victim %.4f  visited %s\n", i,
                                    Vector(std::vector<double>{landmark.x(), landmark.y()}),
                                    Vector(landmark.covariance()), landmark.victim_probability(),
                                    landmark.visited() ? "yes" : "no"));
  }
  return text;
}

// The session's model: its SessionConfig.scenario field, or for a model
// served by name (a plug-in) its name and the parameters in force.
std::string ModelText(const rbplan::v1::SessionConfig& config) {
  switch (config.scenario_case()) {
    case rbplan::v1::SessionConfig::kNamed: {
      std::vector<std::string> parameters;
      for (const auto& [name, value] : config.named().parameters().fields()) {
        parameters.push_back(
            value.kind_case() == google::protobuf::Value::kNumberValue
                ? absl::StrFormat("%s=%g", name, value.number_value())
                : absl::StrCat(name, "=", value.ShortDebugString()));
      }
      std::sort(parameters.begin(), parameters.end());  // a Struct's map has no order
      return parameters.empty() ? config.named().model()
                                : absl::StrCat(config.named().model(), " (",
                                               absl::StrJoin(parameters, ", "), ")");
    }
    case rbplan::v1::SessionConfig::kSearchRescue:
      return "search_rescue";
    default:
      return "localization";
  }
}

}  // namespace

absl::StatusOr<OutputFormat> ParseOutputFormat(absl::string_view text) {
  const std::string lower = absl::AsciiStrToLower(text);
  if (lower == "text") return OutputFormat::kText;
  if (lower == "json") return OutputFormat::kJson;
  return absl::InvalidArgumentError(
      absl::StrCat("--output must be json or text, got \"", text, "\""));
}

absl::StatusOr<std::string> ToJson(const google::protobuf::Message& message) {
  google::protobuf::util::JsonPrintOptions options;
  options.add_whitespace = true;
  options.always_print_primitive_fields = true;
  std::string json;
  const auto status = google::protobuf::util::MessageToJsonString(message, &json, options);
  if (!status.ok()) {
    return absl::InternalError(absl::StrCat("JSON: ", status.message().as_string()));
  }
  return json;
}

std::string SessionText(const rbplan::v1::Session& session) {
  const rbplan::v1::SessionConfig& config = session.config();
  std::string text;
  absl::StrAppend(&text, "session      ", session.name(), "\n");
  absl::StrAppend(&text, "step         ", session.step(), "\n");
  absl::StrAppend(&text, "model        ", ModelText(config), "\n");
  absl::StrAppend(
      &text, "filter       ",
      EnumShortName(rbplan::v1::FilterKind_Name(config.filter().kind()), "FILTER_KIND_"), ", ",
      config.filter().particles(), " particles\n");
  absl::StrAppend(&text, "planner      ",
                  EnumShortName(rbplan::v1::PlannerAlgorithm_Name(config.planner().algorithm()),
                                "PLANNER_ALGORITHM_"),
                  ", ",
                  config.planner().max_iterations() > 0
                      ? absl::StrCat(config.planner().max_iterations(), " iterations")
                      : std::string("no iteration cap"),
                  ", default budget ", DurationText(config.planner().default_budget()), "\n");
  absl::StrAppend(&text, "seed         ", config.seed(), "\n");
  absl::StrAppend(&text, "observation  ", session.observation_dim(), " values\n");
  for (const rbplan::v1::Action& action : session.actions()) {
    absl::StrAppend(&text, action.index() == 0 ? "actions      " : "             ", action.index(),
                    " ", action.name(), " ", Vector(action.parameters()), "\n");
  }
  absl::StrAppend(&text, "belief       ", SummaryText(session.belief()), "\n");
  absl::StrAppend(&text, LandmarksText(session.belief()));
  if (session.has_create_time()) {
    absl::StrAppend(&text, "created      ",
                    google::protobuf::util::TimeUtil::ToString(session.create_time()), "\n");
  }
  return text;
}

std::string SessionListText(const rbplan::v1::ListSessionsResponse& list) {
  std::string text;
  for (const rbplan::v1::Session& session : list.sessions()) {
    absl::StrAppend(
        &text,
        absl::StrFormat("%s  step %d  %s/%d  ESS %.3f\n", session.name(), session.step(),
                        EnumShortName(rbplan::v1::FilterKind_Name(session.config().filter().kind()),
                                      "FILTER_KIND_"),
                        session.config().filter().particles(), session.belief().normalized_ess()));
  }
  absl::StrAppend(&text, list.sessions_size(), " session(s)");
  if (!list.next_page_token().empty()) {
    absl::StrAppend(&text, "; next page: --page_token=", list.next_page_token());
  }
  absl::StrAppend(&text, "\n");
  return text;
}

std::string ModelListText(const rbplan::v1::ListModelsResponse& list) {
  constexpr char kRow[] = "%-16s %-16s %5s %5s %5s  %-10s %-10s %s\n";
  std::string text =
      absl::StrFormat(kRow, "MODEL", "FIELD", "S_PI", "S_A", "OBS", "SOURCE", "VERSION", "ACTIONS");
  for (const rbplan::v1::ModelDescription& model : list.models()) {
    absl::StrAppend(&text,
                    absl::StrFormat(kRow, model.name(), model.scenario_field(),
                                    absl::StrCat(model.sampled_state_dim()),
                                    absl::StrCat(model.analytic_state_dim()),
                                    absl::StrCat(model.observation_dim()), model.source(),
                                    model.version(), absl::StrJoin(model.action_names(), ",")));
    absl::StrAppend(&text, "  ", model.description(), "\n");
    for (const rbplan::v1::ModelParameter& parameter : model.parameters()) {
      absl::StrAppend(
          &text,
          absl::StrFormat("  parameter %s: %s (default %g, in [%g, %g]%s)\n", parameter.name(),
                          parameter.description(), parameter.default_value(), parameter.minimum(),
                          parameter.maximum(), parameter.integer() ? ", integer" : ""));
    }
  }
  absl::StrAppend(&text, list.models_size(), " model(s)\n");
  return text;
}

std::string UpdateText(const rbplan::v1::UpdateBeliefResponse& update) {
  std::string text = absl::StrFormat(
      "step %d: ESS %.3f, resampled %s, recovered %s, log-likelihood %.6g%s\n", update.step(),
      update.normalized_ess(), update.resampled() ? "yes" : "no", update.recovered() ? "yes" : "no",
      update.log_marginal_likelihood(), update.replayed() ? " (replayed)" : "");
  absl::StrAppend(&text, "belief: ", SummaryText(update.belief()), "\n");
  absl::StrAppend(&text, LandmarksText(update.belief()));
  return text;
}

std::string PlanText(const rbplan::v1::PlanResponse& plan) {
  const rbplan::v1::PlanStatistics& statistics = plan.statistics();
  std::string text = absl::StrFormat(
      "action %d %s %s from step %d: Q %.6g, %d visits\n", plan.action(), plan.action_name(),
      Vector(plan.action_parameters()), plan.step(), statistics.q(), statistics.visits());
  absl::StrAppend(
      &text, absl::StrFormat(
                 "search: %d iterations in %s (budget %s, queued %s), %d nodes, depth %d, "
                 "stopped by %s\n",
                 statistics.iterations(), DurationText(statistics.elapsed()),
                 DurationText(statistics.effective_budget()), DurationText(statistics.queue_wait()),
                 statistics.tree_nodes(), statistics.max_depth_reached(),
                 EnumShortName(rbplan::v1::PlanStopReason_Name(statistics.stop_reason()),
                               "PLAN_STOP_REASON_")));
  for (const rbplan::v1::ActionStatistics& action : statistics.actions()) {
    absl::StrAppend(&text, absl::StrFormat("  %d %-14s visits %6d  Q %.6g\n", action.action(),
                                           action.name(), action.visits(), action.q()));
  }
  return text;
}

std::string BeliefText(const rbplan::v1::Belief& belief) {
  std::string text =
      absl::StrFormat("%s: %s, %s\n", belief.name(),
                      EnumShortName(rbplan::v1::FilterKind_Name(belief.filter()), "FILTER_KIND_"),
                      SummaryText(belief.summary()));
  absl::StrAppend(&text, "covariance   ", Vector(belief.summary().covariance()), "\n");
  absl::StrAppend(&text, LandmarksText(belief.summary()));
  // Columns: index, weight, the sampled part, and for RBPF particles the
  // Gaussian over the tractable part (mean, row-major covariance).
  absl::StrAppend(&text, "       #  weight      sampled  [mean  covariance]\n");
  for (int i = 0; i < belief.particles_size(); ++i) {
    const rbplan::v1::Particle& particle = belief.particles(i);
    absl::StrAppend(
        &text, absl::StrFormat("%8d  %.4e  %s", i, particle.weight(), Vector(particle.sampled())));
    if (particle.mean_size() > 0) {
      absl::StrAppend(&text, "  ", Vector(particle.mean()), "  ", Vector(particle.covariance()));
    }
    absl::StrAppend(&text, "\n");
  }
  return text;
}

}  // namespace rbplan::client::cli
