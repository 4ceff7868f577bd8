#include "client/cli/commands.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <sstream>

#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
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
  // Two forms of one observation: the model's numbers, or (search_rescue)
  // readings and detections by landmark. Both are parsed before any call,
  // so that a typo fails here and never reaches the session.
  const bool structured = !options.readings.empty() || !options.detections.empty();
  if (structured && !options.observation.empty()) {
    return absl::InvalidArgumentError(
        "update: --observation and --readings/--detections are two forms of one observation; "
        "give one");
  }
  if (!structured && options.observation.empty()) {
    return absl::InvalidArgumentError(
        "update needs --observation=v1,v2,... (search_rescue: or "
        "--readings=LANDMARK:RANGE:BEARING,... and/or --detections=LANDMARK:0|1,...)");
  }
  std::vector<double> observation;
  rbplan::v1::LandmarkObservation landmark_observation;
  if (structured) {
    absl::StatusOr<rbplan::v1::LandmarkObservation> parsed =
        ParseLandmarkObservation(options.readings, options.detections);
    if (!parsed.ok()) return parsed.status();
    landmark_observation = *std::move(parsed);
  } else {
    absl::StatusOr<std::vector<double>> parsed = ParseObservation(options.observation);
    if (!parsed.ok()) return parsed.status();
    observation = *std::move(parsed);
  }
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
      structured
          ? client.UpdateBelief(*name, *options.action, landmark_observation, expected_step,
                                options.call)
          : client.UpdateBelief(*name, *options.action, observation, expected_step, options.call);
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

absl::Status Models(const Arguments& arguments, const CommandOptions& options,
                    PlanningClient& client, std::ostream& out) {
  if (absl::Status none = NoArguments("models", arguments); !none.ok()) return none;
  absl::StatusOr<rbplan::v1::ListModelsResponse> models = client.ListModels(options.call);
  if (!models.ok()) return models.status();
  return Print(*models, options.output, ModelListText, out);
}

const std::map<std::string, Command, std::less<>>& Commands() {
  // Built once and never changed: a constant table, not mutable state.
  static const auto* const commands = new std::map<std::string, Command, std::less<>>{
      {"create", Create},          {"get", Get},       {"list", List},     {"delete", Delete},
      {"update", Update},          {"plan", Plan},     {"belief", Belief}, {"health", Health},
      {"server-info", ServerInfo}, {"models", Models},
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
    // NaN only as the word: a search_rescue value not read. An infinity is
    // no sensor's reading in any model.
    if (absl::EqualsIgnoreCase(piece, "nan")) {
      values.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    double value = 0.0;
    if (!absl::SimpleAtod(piece, &value) || !std::isfinite(value)) {
      return absl::InvalidArgumentError(
          absl::StrCat("--observation: \"", piece, "\" is neither a finite number nor nan"));
    }
    values.push_back(value);
  }
  return values;
}

namespace {

// The fields of piece `index` (from 0) of `flag`, split on ':' and stripped,
// or INVALID_ARGUMENT naming the flag and the piece when it does not have
// `form`'s `count` fields.
absl::StatusOr<std::vector<absl::string_view>> PieceFields(absl::string_view flag, size_t index,
                                                           absl::string_view piece,
                                                           absl::string_view form, size_t count) {
  std::vector<absl::string_view> fields = absl::StrSplit(piece, ':');
  if (piece.empty() || fields.size() != count) {
    return absl::InvalidArgumentError(absl::StrCat(
        flag, ": piece ", index + 1, " \"", piece, "\" is not ", form,
        piece.empty()
            ? " (an empty piece: a stray comma?)"
            : absl::StrCat(" (", fields.size(), " field(s) separated by ':', not ", count, ")")));
  }
  for (absl::string_view& field : fields) field = absl::StripAsciiWhitespace(field);
  return fields;
}

absl::Status BadField(absl::string_view flag, size_t index, absl::string_view piece,
                      absl::string_view form, absl::string_view why) {
  return absl::InvalidArgumentError(
      absl::StrCat(flag, ": piece ", index + 1, " \"", piece, "\" is not ", form, ": ", why));
}

// The comma-separated pieces of a flag's value, stripped; none for "none".
std::vector<absl::string_view> Pieces(absl::string_view text) {
  text = absl::StripAsciiWhitespace(text);
  if (text.empty() || absl::EqualsIgnoreCase(text, "none")) return {};
  std::vector<absl::string_view> pieces = absl::StrSplit(text, ',');
  for (absl::string_view& piece : pieces) piece = absl::StripAsciiWhitespace(piece);
  return pieces;
}

}  // namespace

absl::StatusOr<rbplan::v1::LandmarkObservation> ParseLandmarkObservation(
    absl::string_view readings, absl::string_view detections) {
  rbplan::v1::LandmarkObservation observation;
  constexpr absl::string_view kReadings = "--readings";
  constexpr absl::string_view kReadingForm = "LANDMARK:RANGE:BEARING";
  const std::vector<absl::string_view> reading_pieces = Pieces(readings);
  for (size_t i = 0; i < reading_pieces.size(); ++i) {
    const absl::string_view piece = reading_pieces[i];
    absl::StatusOr<std::vector<absl::string_view>> fields =
        PieceFields(kReadings, i, piece, kReadingForm, 3);
    if (!fields.ok()) return fields.status();
    int32_t landmark = 0;
    if (!absl::SimpleAtoi((*fields)[0], &landmark)) {
      return BadField(kReadings, i, piece, kReadingForm,
                      absl::StrCat("LANDMARK \"", (*fields)[0], "\" is not a landmark index"));
    }
    double range = 0.0;
    if (!absl::SimpleAtod((*fields)[1], &range) || !std::isfinite(range)) {
      return BadField(kReadings, i, piece, kReadingForm,
                      absl::StrCat("RANGE \"", (*fields)[1], "\" is not a finite number"));
    }
    double bearing = 0.0;
    if (!absl::SimpleAtod((*fields)[2], &bearing) || !std::isfinite(bearing)) {
      return BadField(kReadings, i, piece, kReadingForm,
                      absl::StrCat("BEARING \"", (*fields)[2], "\" is not a finite number"));
    }
    rbplan::v1::LandmarkObservation::Reading* reading = observation.add_readings();
    reading->set_landmark(landmark);
    reading->set_range(range);
    reading->set_bearing(bearing);
  }
  constexpr absl::string_view kDetections = "--detections";
  constexpr absl::string_view kDetectionForm = "LANDMARK:0 or LANDMARK:1";
  const std::vector<absl::string_view> detection_pieces = Pieces(detections);
  for (size_t j = 0; j < detection_pieces.size(); ++j) {
    const absl::string_view piece = detection_pieces[j];
    absl::StatusOr<std::vector<absl::string_view>> fields =
        PieceFields(kDetections, j, piece, kDetectionForm, 2);
    if (!fields.ok()) return fields.status();
    int32_t landmark = 0;
    if (!absl::SimpleAtoi((*fields)[0], &landmark)) {
      return BadField(kDetections, j, piece, kDetectionForm,
                      absl::StrCat("LANDMARK \"", (*fields)[0], "\" is not a landmark index"));
    }
    // The bit as the sensor gives it; "true" or "yes" would be a second
    // spelling to document for no gain.
    const absl::string_view bit = (*fields)[1];
    if (bit != "0" && bit != "1") {
      return BadField(kDetections, j, piece, kDetectionForm,
                      absl::StrCat("the detection \"", bit, "\" is neither 0 nor 1"));
    }
    rbplan::v1::LandmarkObservation::Detection* detection = observation.add_detections();
    detection->set_landmark(landmark);
    detection->set_detected(bit == "1");
  }
  return observation;
}

}  // namespace rbplan::client::cli
