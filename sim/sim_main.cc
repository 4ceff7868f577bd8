// rbplan-sim: episodes of the true world against rbplan-server. The world
// (world/world.h) holds the true state and makes the observations; the server
// holds the belief and plans. See docs/SIMULATOR.md.
//
//   rbplan-sim --server=127.0.0.1:50051 --episodes=20 --concurrency=2
//              --iterations=100 --steps_csv=steps.csv --episodes_csv=episodes.csv
//   rbplan-sim --config_json='{"searchRescue": {}}' --landmark_csv=landmarks.csv ...
#include <algorithm>
#include <cstdio>
#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/match.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"
#include "absl/strings/strip.h"
#include "absl/time/time.h"
#include "client/planning_client.h"
#include "client/tls_flags.h"
#include "client/viewer/viewer_page.h"
#include "client/session_config.h"
#include "client/session_flags.h"
#include "core/util/command_line.h"
#include "sim/remote_episode.h"
#include "sim/sim_csv.h"
#include "sim/sim_options.h"
#include "sim/sim_report.h"
#include "sim/sim_runner.h"
#include "sim/sim_viewer.h"

ABSL_FLAG(std::string, server, "127.0.0.1:50051", "Server address (a gRPC target).");
ABSL_FLAG(std::string, mode, "run",
          "run: one Run stream per episode; unary: Plan, world step, UpdateBelief per step.");
ABSL_FLAG(int, episodes, 1, "Episodes to play.");
ABSL_FLAG(uint64_t, seed, 1,
          "Episode i's world uses seed + i, its session seed + i + 1000 (as rbplan-episode).");
ABSL_FLAG(int, concurrency, 1, "Episodes played at once, each on its own session and thread.");
ABSL_FLAG(double, budget_ms, 0.0, "Time budget per plan in ms (0: the session's default).");
ABSL_FLAG(std::optional<int64_t>, iterations, std::nullopt,
          "Iteration cap per plan; 0: none (default: the session's, none: each plan uses its "
          "budget).");
ABSL_FLAG(std::string, config_json, "",
          "A SessionConfig as proto3 JSON (as the rbplan CLI's): a file path, @FILE, or the JSON "
          "itself. Its scenario is also the true world's; its seed is replaced per episode.");
ABSL_FLAG(std::string, model_plugin_dir, "",
          "Load the model plug-ins of this directory (as rbplan-server --model-plugin-dir): "
          "their scenarios can then be played, each against its plug-in's generative model "
          "(docs/SIMULATOR.md, \"Plug-in models\"). Use the server's plug-ins.");
ABSL_FLAG(std::optional<int32_t>, threads, std::nullopt, "Planning threads per plan.");
ABSL_FLAG(absl::Duration, deadline, absl::Seconds(30),
          "Deadline of each unary call and of each Run-stream message (a step not answered in "
          "time cancels its stream, and is retried): how soon a frozen server is noticed.");
ABSL_FLAG(int, max_retries, 5,
          "Retries in a row of a call or stream step that failed with UNAVAILABLE, "
          "DEADLINE_EXCEEDED, RESOURCE_EXHAUSTED or ABORTED; the episode resumes on the same "
          "session. 0: none.");
ABSL_FLAG(absl::Duration, retry_initial_backoff, absl::Milliseconds(200),
          "Ceiling of the first retry's wait; retry r waits a uniform draw from [0, "
          "min(--retry_max_backoff, this x 2^(r-1))] (full jitter).");
ABSL_FLAG(absl::Duration, retry_max_backoff, absl::Seconds(10),
          "Cap on the retry wait's ceiling (>= --retry_initial_backoff).");
ABSL_FLAG(std::string, steps_csv, "", "Write one row per step to this CSV file.");
ABSL_FLAG(std::string, episodes_csv, "", "Write one row per episode to this CSV file.");
ABSL_FLAG(std::string, landmark_csv, "",
          "Models that map landmarks (search_rescue): write one row per step per landmark to "
          "this CSV file (truth and belief; docs/SIMULATOR.md).");
ABSL_FLAG(bool, print_steps, false, "Print a line per step.");
ABSL_FLAG(bool, progress, true, "Print a progress line to stderr (at most once a second).");
ABSL_FLAG(bool, keep_sessions, false,
          "Leave each episode's session on the server when the episode ends (default: delete "
          "it), so that its final step can be read back and checked against the steps played.");
ABSL_FLAG(bool, log_steps, false,
          "Print a line to stderr when an episode's session is opened and when each step is "
          "confirmed (a reader timing the lines has each step's latency, retries included).");
ABSL_FLAG(std::string, html, "",
          "Write the episode viewer to this HTML file (self-contained: open it in a browser). "
          "Fetches the belief's particles after every step. See docs/VIEWER.md.");
ABSL_FLAG(int, html_episodes, 20, "The viewer holds at most this many episodes (the first).");
ABSL_FLAG(int, html_particles, 300,
          "Particles drawn per step in the viewer, at most (the heaviest; 0: none).");
ABSL_FLAG(std::optional<int32_t>, tree_depth, std::nullopt,
          "With --html and --mode=unary: plans return their search trees to this depth, shown "
          "in the viewer's tree view.");
ABSL_FLAG(std::vector<std::string>, tree_steps, {},
          "With --tree_depth: only the plans of these steps (comma-separated, 1-based) return "
          "trees (default: every step).");

namespace rbplan::sim {
namespace {

// The shared session flags (client/session_flags.h) make every episode's
// session.
client::SessionFlagHelp EpisodeSessionFlagHelp() {
  client::SessionFlagHelp help;
  help.filter = "Filter kind: rbpf or sirpf (default: the server's, rbpf).";
  help.particles = "Particles of the belief.";
  help.planner = "Planner: rb-pomcpow, pomcpow, pomcpow-rb-sampled, rb-pomcp or pomcp.";
  help.rollout_policy =
      "Rollout policy: random, heuristic (goal-seeking) or guided (steers around the "
      "obstacles). Default: the server's.";
  help.leaf_value =
      "How a new tree leaf is valued: rollout, zero or heuristic (the model's cost-to-go "
      "estimate). Default: the server's.";
  help.condition_on_survival =
      "true or false: continue a step that may end the episode with the surviving mass. "
      "Default: the server's.";
  help.planner_preset =
      "Planner preset to start from: default (the tuned defaults) or paper (the paper's "
      "configuration); the other planner flags and --config_json's fields override it.";
  return help;
}

absl::StatusOr<std::string> ReadJsonFlag(const std::string& value) {
  absl::string_view text = absl::StripAsciiWhitespace(value);
  if (absl::StartsWith(text, "{")) return std::string(text);
  absl::string_view path = text;
  absl::ConsumePrefix(&path, "@");
  std::ifstream file{std::string(path)};
  if (!file) return absl::NotFoundError(absl::StrCat("config_json: cannot read ", path));
  std::ostringstream contents;
  contents << file.rdbuf();
  return contents.str();
}

absl::StatusOr<SimOptions> OptionsFromFlags() {
  SimOptions options;
  options.server = absl::GetFlag(FLAGS_server);
  absl::StatusOr<SimMode> mode = ParseSimMode(absl::GetFlag(FLAGS_mode));
  if (!mode.ok()) return mode.status();
  options.mode = *mode;
  options.episodes = absl::GetFlag(FLAGS_episodes);
  options.seed = absl::GetFlag(FLAGS_seed);
  options.concurrency = absl::GetFlag(FLAGS_concurrency);
  if (absl::GetFlag(FLAGS_budget_ms) != 0.0) {
    options.budget = absl::Microseconds(static_cast<int64_t>(absl::GetFlag(FLAGS_budget_ms) * 1e3));
    if (*options.budget <= absl::ZeroDuration()) {
      return absl::InvalidArgumentError("budget_ms: must be >= 0.001 (or 0 for the default)");
    }
  }
  options.iterations = absl::GetFlag(FLAGS_iterations);
  options.call_deadline = absl::GetFlag(FLAGS_deadline);
  options.retry.max_retries = absl::GetFlag(FLAGS_max_retries);
  options.retry.initial_backoff = absl::GetFlag(FLAGS_retry_initial_backoff);
  options.retry.max_backoff = absl::GetFlag(FLAGS_retry_max_backoff);
  options.steps_csv = absl::GetFlag(FLAGS_steps_csv);
  options.episodes_csv = absl::GetFlag(FLAGS_episodes_csv);
  options.landmark_csv = absl::GetFlag(FLAGS_landmark_csv);
  options.print_steps = absl::GetFlag(FLAGS_print_steps);
  options.progress = absl::GetFlag(FLAGS_progress);
  options.keep_sessions = absl::GetFlag(FLAGS_keep_sessions);
  options.log_steps = absl::GetFlag(FLAGS_log_steps);
  options.html = absl::GetFlag(FLAGS_html);
  options.html_episodes = absl::GetFlag(FLAGS_html_episodes);
  options.html_particles = absl::GetFlag(FLAGS_html_particles);
  options.tree_depth = absl::GetFlag(FLAGS_tree_depth);
  for (const std::string& text : absl::GetFlag(FLAGS_tree_steps)) {
    int step = 0;
    if (!absl::SimpleAtoi(text, &step)) {
      return absl::InvalidArgumentError(absl::StrCat("tree_steps: \"", text, "\" is not a step"));
    }
    options.tree_steps.push_back(step);
  }

  absl::StatusOr<std::shared_ptr<const client::ModelCatalog>> models =
      client::ModelCatalog::WithPluginDirectory(absl::GetFlag(FLAGS_model_plugin_dir));
  if (!models.ok()) return models.status();
  options.models = *std::move(models);
  options.session_config = client::DefaultSessionConfig();
  if (!absl::GetFlag(FLAGS_config_json).empty()) {
    absl::StatusOr<std::string> json = ReadJsonFlag(absl::GetFlag(FLAGS_config_json));
    if (!json.ok()) return json.status();
    absl::StatusOr<rbplan::v1::SessionConfig> config = client::SessionConfigFromJson(*json);
    if (!config.ok()) {
      return absl::InvalidArgumentError(absl::StrCat("config_json: ", config.status().message()));
    }
    options.session_config = *std::move(config);
  }
  client::SessionSettings settings;
  if (absl::Status s = client::ApplySessionFlags(&settings); !s.ok()) return s;
  settings.threads = absl::GetFlag(FLAGS_threads);
  if (absl::Status s = client::ApplySessionSettings(settings, &options.session_config); !s.ok()) {
    return s;
  }
  if (absl::Status s = options.Validate(); !s.ok()) return s;
  if (absl::Status s = CheckModelKnown(options.session_config, *options.models); !s.ok()) return s;
  return options;
}

// Whether the run's model maps landmarks (the episodes CSV's victims
// columns, --landmark_csv). A scenario this client cannot read is the
// server's to refuse, as it always was, unless --landmark_csv needs the
// answer now.
absl::StatusOr<bool> MapsLandmarks(const SimOptions& options) {
  absl::StatusOr<bool> maps = RunMapsLandmarks(options.session_config, *options.models);
  if (!maps.ok()) {
    if (options.landmark_csv.empty()) return false;
    return absl::InvalidArgumentError(
        absl::StrCat("landmark_csv: cannot tell whether the session's model maps landmarks: ",
                     maps.status().message()));
  }
  if (absl::Status s = ValidateForModel(options, *maps); !s.ok()) return s;
  return *maps;
}

int Fail(const absl::Status& status) {
  std::fprintf(stderr, "rbplan-sim: %s\n", status.ToString().c_str());
  return 1;
}

int Run() {
  absl::StatusOr<SimOptions> options = OptionsFromFlags();
  if (!options.ok()) {
    std::fprintf(stderr, "rbplan-sim: %s\n", std::string(options.status().message()).c_str());
    return 2;
  }
  absl::StatusOr<bool> maps_landmarks = MapsLandmarks(*options);
  if (!maps_landmarks.ok()) {
    std::fprintf(stderr, "rbplan-sim: %s\n",
                 std::string(maps_landmarks.status().message()).c_str());
    return 2;
  }
  const bool landmarks = *maps_landmarks;
  client::ClientOptions client_options;
  client_options.target = options->server;
  client_options.default_deadline = options->call_deadline;
  client_options.default_step_deadline = options->call_deadline;
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      client::ChannelCredentialsFromFlags();
  if (!credentials.ok()) {
    std::fprintf(stderr, "rbplan-sim: %s\n", std::string(credentials.status().message()).c_str());
    return 2;
  }
  client_options.credentials = *std::move(credentials);
  client_options.bearer_token = client::BearerTokenFromFlags();
  absl::StatusOr<std::unique_ptr<client::PlanningClient>> client =
      client::PlanningClient::Connect(client_options);
  if (!client.ok()) return Fail(client.status());

  std::unique_ptr<CsvFile> steps_csv, episodes_csv, landmark_csv;
  if (!options->steps_csv.empty()) {
    absl::StatusOr<std::unique_ptr<CsvFile>> file =
        CsvFile::Create(options->steps_csv, StepCsvColumns());
    if (!file.ok()) return Fail(file.status());
    steps_csv = *std::move(file);
  }
  if (!options->episodes_csv.empty()) {
    absl::StatusOr<std::unique_ptr<CsvFile>> file =
        CsvFile::Create(options->episodes_csv, EpisodeCsvColumns(landmarks));
    if (!file.ok()) return Fail(file.status());
    episodes_csv = *std::move(file);
  }
  if (!options->landmark_csv.empty()) {
    absl::StatusOr<std::unique_ptr<CsvFile>> file =
        CsvFile::Create(options->landmark_csv, LandmarkCsvColumns());
    if (!file.ok()) return Fail(file.status());
    landmark_csv = *std::move(file);
  }

  std::printf("rbplan-sim: %d episode%s against %s (%s mode), seed %llu, concurrency %d\n",
              options->episodes, options->episodes == 1 ? "" : "s", options->server.c_str(),
              SimModeName(options->mode).c_str(), static_cast<unsigned long long>(options->seed),
              options->concurrency);
  if (options->print_steps) std::printf("%s\n", StepHeader().c_str());
  std::fflush(stdout);

  const bool print_steps = options->print_steps;
  viewer::ViewerDocument page;
  page.generator = "rbplan-sim";
  page.title = absl::StrCat("rbplan-sim: ", options->episodes,
                            options->episodes == 1 ? " episode" : " episodes", " against ",
                            options->server);
  page.particle_cap = options->html_particles;
  auto on_episode = [&](const EpisodeRecord& episode) -> absl::Status {
    if (!options->html.empty() &&
        page.episodes.size() < static_cast<size_t>(options->html_episodes)) {
      page.episodes.push_back(ViewerEpisodeFromRecord(episode));
    }
    for (const StepRecord& step : episode.steps_log) {
      if (print_steps) std::printf("%s\n", FormatStep(step).c_str());
      if (steps_csv != nullptr) {
        if (absl::Status s = steps_csv->WriteRow(StepCsvRow(step)); !s.ok()) return s;
      }
      if (landmark_csv != nullptr) {
        for (const std::string& row : LandmarkCsvRows(step)) {
          if (absl::Status s = landmark_csv->WriteRow(row); !s.ok()) return s;
        }
      }
    }
    std::printf("%s\n", FormatEpisode(episode).c_str());
    std::fflush(stdout);
    if (episodes_csv != nullptr) {
      return episodes_csv->WriteRow(EpisodeCsvRow(episode, landmarks));
    }
    return absl::OkStatus();
  };
  // One fprintf per line: lines from several episode threads never mix.
  const RemoteEpisodeDriver driver(client->get(), *options, [](const std::string& line) {
    std::fprintf(stderr, "rbplan-sim: %s\n", line.c_str());
  });
  absl::StatusOr<SimRunResult> result =
      RunEpisodes(driver, on_episode, options->progress ? stderr : nullptr);
  if (!result.ok()) return Fail(result.status());
  // Whatever was written stays readable, also after a failed episode (every
  // row is flushed as it is written; this reports a write error it hid).
  for (CsvFile* file : {steps_csv.get(), episodes_csv.get(), landmark_csv.get()}) {
    if (file == nullptr) continue;
    if (absl::Status s = file->Close(); !s.ok() && result->error.ok()) result->error = s;
  }
  // Like the CSVs, the page also shows a run that stopped early.
  if (!options->html.empty()) {
    if (absl::Status s = viewer::WriteViewerHtml(page, options->html); !s.ok()) {
      if (result->error.ok()) result->error = s;
    } else {
      std::fprintf(stderr, "rbplan-sim: viewer written to %s (%zu episode%s)\n",
                   options->html.c_str(), page.episodes.size(),
                   page.episodes.size() == 1 ? "" : "s");
    }
  }
  if (!result->episodes.empty()) {
    std::printf("%s", FormatSummary(Summarize(result->episodes, result->wall_seconds)).c_str());
    std::fflush(stdout);
  }
  for (const EpisodeRecord& episode : result->episodes) {
    if (!episode.failed()) continue;
    std::fprintf(stderr, "rbplan-sim: %s\n", episode.status.ToString().c_str());
  }
  if (!result->error.ok()) {
    // Say why the run stopped, unless the failed episode already said it.
    const bool said = std::any_of(
        result->episodes.begin(), result->episodes.end(),
        [&](const EpisodeRecord& e) { return e.failed() && e.status == result->error; });
    if (!said) static_cast<void>(Fail(result->error));
    if (result->episodes.size() < static_cast<size_t>(options->episodes)) {
      std::fprintf(stderr, "rbplan-sim: stopped after %zu of %d episodes\n",
                   result->episodes.size(), options->episodes);
    }
    return 1;
  }
  if (result->failed > 0) {
    std::fprintf(stderr, "rbplan-sim: %d of %d episodes failed\n", result->failed,
                 options->episodes);
    return 1;
  }
  return 0;
}

}  // namespace
}  // namespace rbplan::sim

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "Plays episodes of the true world against rbplan-server. See docs/SIMULATOR.md.");
  rbplan::client::SetSessionFlagHelp(rbplan::sim::EpisodeSessionFlagHelp());
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  absl::ParseCommandLine(args.argc(), args.argv());
  return rbplan::sim::Run();
}
