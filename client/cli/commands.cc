#include "client/cli/commands.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "absl/strings/strip.h"
#include "absl/time/clock.h"
#include "absl/time/time.h"
#include "client/conversions.h"
#include "client/session_config.h"
#include "client/viewer/viewer_page.h"
#include "client/viewer/viewer_proto.h"

namespace rbplan::client::cli {
namespace {

using Arguments = std::vector<std::string>;
using Command = std::function<absl::Status(const Arguments&, const CommandOptions&, PlanningClient&,
                                           std::ostream&)>;

// Writes `message` as JSON or as `text(message)`.
template <typename Message, typename TextFn>
absl::Status Print(const Message& message, OutputFormat format, TextFn text, std::ostream& out) {
  if (format == OutputFormat::kText) {
    out << text(message);
    return absl::OkStatus();
  }
  absl::StatusOr<std::string> json = ToJson(message);
  if (!json.ok()) return json.status();
  out << *json << "\n";
  return absl::OkStatus();
}

// Every command that acts on one session takes its name (or bare id) as the
// only positional argument.
absl::StatusOr<std::string> OneSessionName(absl::string_view command, const Arguments& arguments) {
  if (arguments.size() != 1) {
    return absl::InvalidArgumentError(
        absl::StrCat(command, " takes one argument, the session's name (sessions/ID or ID); got ",
                     arguments.size()));
  }
  return SessionName(arguments[0]);
}

absl::Status NoArguments(absl::string_view command, const Arguments& arguments) {
  if (arguments.empty()) return absl::OkStatus();
  return absl::InvalidArgumentError(
      absl::StrCat(command, " takes no positional argument; got \"", arguments[0], "\""));
}

absl::StatusOr<std::string> ReadConfigJson(const std::string& value) {
  absl::string_view path = value;
  if (!absl::ConsumePrefix(&path, "@")) return value;
  std::ifstream file{std::string(path)};
  if (!file) return absl::NotFoundError(absl::StrCat("cannot read --config_json file ", path));
  std::ostringstream contents;
  contents << file.rdbuf();
  return contents.str();
}

absl::StatusOr<rbplan::v1::SessionConfig> BuildConfig(const CommandOptions& options) {
  rbplan::v1::SessionConfig config = DefaultSessionConfig();
  if (!options.config_json.empty()) {
    absl::StatusOr<std::string> json = ReadConfigJson(options.config_json);
    if (!json.ok()) return json.status();
    absl::StatusOr<rbplan::v1::SessionConfig> parsed = SessionConfigFromJson(*json);
    if (!parsed.ok()) return parsed.status();
    config = *std::move(parsed);
  }
  SessionSettings settings;
  // The session flags as the create command was given them, parsed as
  // rbplan-sim and rbplan-load parse theirs.
  if (absl::Status parsed = ApplySessionFlagValues(
          SessionFlags{options.filter, options.particles, options.planner, options.planner_flags},
          &settings);
      !parsed.ok()) {
    return parsed;
  }
  if (options.iterations) {
    if (*options.iterations > INT32_MAX) {
      return absl::InvalidArgumentError("--iterations: a session's cap must fit in 32 bits");
    }
    settings.iterations = static_cast<int32_t>(*options.iterations);
  }
  settings.default_budget = options.budget;
  settings.threads = options.threads;
  settings.seed = options.seed;
  if (absl::Status applied = ApplySessionSettings(settings, &config); !applied.ok()) {
    return applied;
  }
  return config;
}

absl::Status Create(const Arguments& arguments, const CommandOptions& options,
                    PlanningClient& client, std::ostream& out) {
  if (absl::Status none = NoArguments("create", arguments); !none.ok()) return none;
  absl::StatusOr<rbplan::v1::SessionConfig> config = BuildConfig(options);
  if (!config.ok()) return config.status();
  absl::StatusOr<rbplan::v1::Session> session =
      client.CreateSession(*config, options.session_id, options.call);
  if (!session.ok()) return session.status();
  return Print(*session, options.output, SessionText, out);
}

absl::Status Get(const Arguments& arguments, const CommandOptions& options, PlanningClient& client,
                 std::ostream& out) {
  absl::StatusOr<std::string> name = OneSessionName("get", arguments);
  if (!name.ok()) return name.status();
  absl::StatusOr<rbplan::v1::Session> session = client.GetSession(*name, options.call);
  if (!session.ok()) return session.status();
  return Print(*session, options.output, SessionText, out);
}

absl::Status List(const Arguments& arguments, const CommandOptions& options, PlanningClient& client,
                  std::ostream& out) {
  if (absl::Status none = NoArguments("list", arguments); !none.ok()) return none;
  rbplan::v1::ListSessionsResponse list;
  if (options.all_pages) {
    absl::StatusOr<std::vector<rbplan::v1::Session>> sessions =
        client.ListAllSessions(/*max_sessions=*/1'000'000, options.call);
    if (!sessions.ok()) return sessions.status();
    for (rbplan::v1::Session& session : *sessions) *list.add_sessions() = std::move(session);
  } else {
    absl::StatusOr<rbplan::v1::ListSessionsResponse> page =
        client.ListSessions(options.page_size, options.page_token, options.call);
    if (!page.ok()) return page.status();
    list = *std::move(page);
  }
  return Print(list, options.output, SessionListText, out);
}

absl::Status Delete(const Arguments& arguments, const CommandOptions& options,
                    PlanningClient& client, std::ostream& out) {
  absl::StatusOr<std::string> name = OneSessionName("delete", arguments);
  if (!name.ok()) return name.status();
  if (absl::Status deleted = client.DeleteSession(*name, options.call); !deleted.ok()) {
    return deleted;
  }
  if (options.output == OutputFormat::kJson) {
    out << "{}\n";  // google.protobuf.Empty, as the RPC returns
  } else {
    out << "deleted " << *name << "\n";
  }
  return absl::OkStatus();
}

absl::Status Update(const Arguments& arguments, const CommandOptions& options,
                    PlanningClient& client, std::ostream& out) {
  absl::StatusOr<std::string> name = OneSessionName("update", arguments);
  if (!name.ok()) return name.status();
  if (!options.action) return absl::InvalidArgumentError("update needs --action=INDEX");
  if (options.observation.empty()) {
    return absl::InvalidArgumentError("update needs --observation=v1,v2,...");
  }
  absl::StatusOr<std::vector<double>> observation = ParseObservation(options.observation);
  if (!observation.ok()) return observation.status();
  int64_t expected_step = 0;
  if (options.expected_step) {
    expected_step = *options.expected_step;
  } else {
    // Convenient by hand, but no longer retry-safe: two racing updates may
    // both read the same step. Scripts should pass --expected_step.
    absl::StatusOr<rbplan::v1::Session> session = client.GetSession(*name, options.call);
    if (!session.ok()) return session.status();
    expected_step = session->step();
  }
  absl::StatusOr<rbplan::v1::UpdateBeliefResponse> update =
      client.UpdateBelief(*name, *options.action, *observation, expected_step, options.call);
  if (!update.ok()) return update.status();
  return Print(*update, options.output, UpdateText, out);
}

absl::Status Plan(const Arguments& arguments, const CommandOptions& options, PlanningClient& client,
                  std::ostream& out) {
  absl::StatusOr<std::string> name = OneSessionName("plan", arguments);
  if (!name.ok()) return name.status();
  PlanOptions plan;
  plan.budget = options.budget;
  plan.max_iterations = options.iterations;
  plan.tree_depth = options.tree_depth;
  if (options.html.empty()) {
    absl::StatusOr<rbplan::v1::PlanResponse> response = client.Plan(*name, plan, options.call);
    if (!response.ok()) return response.status();
    return Print(*response, options.output, PlanText, out);
  }
  // The page shows the plan over the map with the belief it was made from.
  // A plan does not change the belief, so reading it first is reading the
  // one planned from (unless another client updates the session between the
  // two calls, which the page's step would then show).
  absl::StatusOr<rbplan::v1::Session> session = client.GetSession(*name, options.call);
  if (!session.ok()) return session.status();
  absl::StatusOr<rbplan::v1::Belief> belief = client.GetBelief(*name, options.call);
  if (!belief.ok()) return belief.status();
  const absl::Time sent = absl::Now();
  absl::StatusOr<rbplan::v1::PlanResponse> response = client.Plan(*name, plan, options.call);
  if (!response.ok()) return response.status();
  const double call_ms = absl::ToDoubleMilliseconds(absl::Now() - sent);
  viewer::ViewerEpisode episode;
  episode.session = session->name();
  episode.session_seed = session->config().seed();
  episode.filter = viewer::FilterName(session->config());
  episode.planner = viewer::PlannerName(session->config());
  episode.scenario = viewer::ScenarioFromSession(*session);
  episode.outcome = "running";
  episode.label = absl::StrCat(session->name(), ", plan at step ", response->step());
  viewer::ViewerFrame frame;
  frame.step = static_cast<int>(response->step());
  frame.belief = viewer::BeliefFromProto(*belief, viewer::kDefaultParticleCap);
  frame.plan = viewer::PlanFromProto(*response, call_ms, options.tree_depth.value_or(-1));
  episode.frames.push_back(std::move(frame));
  viewer::ViewerDocument page;
  page.generator = "rbplan plan";
  page.title = absl::StrCat("rbplan plan ", session->name());
  page.episodes.push_back(std::move(episode));
  if (absl::Status s = viewer::WriteViewerHtml(page, options.html); !s.ok()) return s;
  return Print(*response, options.output, PlanText, out);
}

absl::Status Belief(const Arguments& arguments, const CommandOptions& options,
                    PlanningClient& client, std::ostream& out) {
  absl::StatusOr<std::string> name = OneSessionName("belief", arguments);
  if (!name.ok()) return name.status();
  absl::StatusOr<rbplan::v1::Belief> belief = client.GetBelief(*name, options.call);
  if (!belief.ok()) return belief.status();
  return Print(*belief, options.output, BeliefText, out);
}

absl::Status Health(const Arguments& arguments, const CommandOptions& options,
                    PlanningClient& client, std::ostream& out) {
  if (arguments.size() > 1) {
    return absl::InvalidArgumentError("health takes at most one argument, the service name");
  }
  const std::string service = arguments.empty() ? "" : arguments[0];
  auto status = client.CheckHealth(service, options.call);
  if (!status.ok()) return status.status();
  grpc::health::v1::HealthCheckResponse response;
  response.set_status(*status);
  return Print(
      response, options.output,
      [](const grpc::health::v1::HealthCheckResponse& r) {
        return absl::StrCat(grpc::health::v1::HealthCheckResponse::ServingStatus_Name(r.status()),
                            "\n");
      },
      out);
}

absl::Status ServerInfo(const Arguments& arguments, const CommandOptions& options,
                        PlanningClient& client, std::ostream& out) {
  if (!arguments.empty()) return absl::InvalidArgumentError("server-info takes no arguments");
  absl::StatusOr<rbplan::v1::ServerInfo> info = client.GetServerInfo(options.call);
  if (!info.ok()) return info.status();
  return Print(
      *info, options.output,
      [](const rbplan::v1::ServerInfo& i) {
        return absl::StrCat("rbplan-server ", i.version(), " (", i.api_package(), ")\n");
      },
      out);
}

const std::map<std::string, Command, std::less<>>& Commands() {
  // Built once and never changed: a constant table, not mutable state.
  static const auto* const commands = new std::map<std::string, Command, std::less<>>{
      {"create", Create}, {"get", Get},   {"list", List},     {"delete", Delete},
      {"update", Update}, {"plan", Plan}, {"belief", Belief}, {"health", Health},
      {"server-info", ServerInfo},
  };
  return *commands;
}

}  // namespace

std::vector<std::string> CommandNames() {
  std::vector<std::string> names;
  for (const auto& [name, command] : Commands()) names.push_back(name);
  return names;
}

absl::Status RunCommand(absl::string_view command, const std::vector<std::string>& arguments,
                        const CommandOptions& options, PlanningClient& client, std::ostream& out) {
  const auto found = Commands().find(command);
  if (found == Commands().end()) {
    return absl::InvalidArgumentError(absl::StrCat("unknown command \"", command, "\""));
  }
  return found->second(arguments, options, client, out);
}

absl::StatusOr<std::vector<double>> ParseObservation(absl::string_view text) {
  std::vector<double> values;
  for (absl::string_view piece : absl::StrSplit(text, ',')) {
    piece = absl::StripAsciiWhitespace(piece);
    double value = 0.0;
    if (!absl::SimpleAtod(piece, &value) || !std::isfinite(value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--observation: \"", piece, "\" is not a finite number"));
    }
    values.push_back(value);
  }
  return values;
}

}  // namespace rbplan::client::cli
