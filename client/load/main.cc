// rbplan-load: a load tester for rbplan-server in the manner of ghz. Creates
// --sessions sessions, drives calls on them from --concurrency threads for
// --calls calls or --duration, and reports throughput, latency percentiles, a
// histogram and status codes as text or JSON. See docs/LOAD_TESTING.md.
//
//   rbplan-load --server=127.0.0.1:50051 --mode=plan --concurrency=2
//               --calls=1000 --budget=20ms --max-p99=22
//
// Exit status: 0 done, 1 the load could not run (server unreachable, a
// session could not be made, --max-time ran out), 2 bad flags, 3 the --max-p99
// SLO was breached.

#include <fstream>
#include <iostream>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/strip.h"
#include "client/load/load_driver.h"
#include "client/load/load_options.h"
#include "client/load/load_report.h"
#include "client/session_config.h"
#include "client/session_flags.h"
#include "client/tls_flags.h"
#include "core/util/command_line.h"

ABSL_FLAG(std::string, server, "127.0.0.1:50051", "Server address (gRPC target).");
ABSL_FLAG(std::string, mode, "plan",
          "What one call is: plan (Plan), step (UpdateBelief with a simulated world's "
          "observation, then Plan) or run (one step of a Run stream).");
ABSL_FLAG(int, sessions, 0,
          "Sessions created before and deleted after the run (0: one per thread).");
ABSL_FLAG(int, concurrency, 1,
          "Load threads, each keeping one call in flight on its own sessions.");
ABSL_FLAG(int, connections, 1, "gRPC connections the threads are spread over.");
ABSL_FLAG(std::optional<int64_t>, calls, std::nullopt,
          "Measured calls (after the warmup). Default 200 when --duration is not given.");
ABSL_FLAG(std::optional<absl::Duration>, duration, std::nullopt,
          "Measured time (after the warmup), e.g. 10s.");
ABSL_FLAG(std::string, warmup, "",
          "Left out of the statistics at the start: a call count (100) or a duration (2s).");
ABSL_FLAG(double, rate, 0.0,
          "Open loop: total calls per second on a fixed schedule (latency from the scheduled "
          "start). 0: closed loop.");
ABSL_FLAG(absl::Duration, budget, absl::Milliseconds(20),
          "Time budget of each plan; the call's deadline is budget + --deadline-margin.");
ABSL_FLAG(absl::Duration, deadline_margin, absl::Milliseconds(10),
          "Added to the budget for the gRPC deadline; keep it above the server's "
          "--deadline-margin (5ms) for plans to get their whole budget.");
ABSL_FLAG(std::optional<int64_t>, iterations, std::nullopt,
          "Iteration cap of each plan; 0: none (default: the session's, none: each plan uses "
          "its whole budget).");
ABSL_FLAG(std::string, config_json, "",
          "The SessionConfig every session starts from, as proto3 JSON (as the rbplan CLI's and "
          "rbplan-sim's): the JSON itself, @FILE or a file path. Its scenario is also the "
          "simulated worlds' (step, run); the session flags override its fields, --seed its "
          "seed. Default: the canonical localization problem.");
ABSL_FLAG(std::string, model_plugin_dir, "",
          "Load the model plug-ins of this directory (as rbplan-server --model-plugin-dir), so "
          "that the step and run modes can simulate a plug-in model's world "
          "(docs/LOAD_TESTING.md, \"Plug-in models\"). Use the server's plug-ins.");
ABSL_FLAG(std::optional<int32_t>, planner_threads, std::nullopt, "Planning threads per plan.");
ABSL_FLAG(std::optional<uint64_t>, seed, std::nullopt,
          "Session seeds: session i gets seed + i (default: drawn by the server).");
ABSL_FLAG(uint64_t, world_seed, 1, "Seed of the simulated true worlds (step and run modes).");
ABSL_FLAG(int, max_retries, 0,
          "Client back-off: retry an RPC refused with RESOURCE_EXHAUSTED or UNAVAILABLE up to this "
          "many times (0: never; a refusal ends the call).");
ABSL_FLAG(absl::Duration, retry_initial_backoff, absl::Milliseconds(10),
          "Ceiling of the first retry's wait; retry r waits a uniform draw from [0, "
          "min(--retry_max_backoff, this x 2^(r-1))]. 0: retry at once (a retry storm).");
ABSL_FLAG(absl::Duration, retry_max_backoff, absl::Seconds(1),
          "Cap on the retry wait's ceiling (>= --retry_initial_backoff).");
ABSL_FLAG(std::optional<double>, max_p99, std::nullopt,
          "SLO in ms on the p99 of accepted calls; breached: exit code 3.");
ABSL_FLAG(std::string, format, "text", "Report format: text or json.");
ABSL_FLAG(std::string, output, "", "Write the report to this file instead of stdout.");
ABSL_FLAG(absl::Duration, max_time, absl::Minutes(10),
          "Hard bound on the whole run, setup included; the run stops there whatever is left.");
ABSL_FLAG(absl::Duration, connect_timeout, absl::Seconds(10), "Time to wait for the server.");
ABSL_FLAG(int, server_pid, 0,
          "PID of a server on this machine: report its VmRSS before and after the sessions.");

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;
constexpr int kExitSloBreached = 3;

// The shared session flags (client/session_flags.h) make the sessions loaded.
rbplan::client::SessionFlagHelp LoadSessionFlagHelp() {
  rbplan::client::SessionFlagHelp help;
  help.filter = "Session filter kind: rbpf or sirpf (default: server's, rbpf).";
  help.particles = "Session particles.";
  help.planner = "Session planner: rb-pomcpow, pomcpow, pomcpow-rb-sampled, rb-pomcp, pomcp.";
  help.rollout_policy =
      "Session rollout policy: random, heuristic (goal-seeking) or guided (steers around the "
      "obstacles). Default: the server's.";
  help.leaf_value =
      "Session leaf value: rollout, zero or heuristic (the model's cost-to-go estimate). "
      "Default: the server's.";
  help.condition_on_survival =
      "Session survival conditioning, true or false. Default: the server's.";
  help.planner_preset =
      "Session planner preset: default or paper; the other planner flags override it.";
  return help;
}

// --config_json as rbplan-sim reads it: JSON when it starts with '{', else a
// file (a leading '@' allowed, as the CLI spells it).
absl::StatusOr<rbplan::v1::SessionConfig> ReadConfigJson(const std::string& value) {
  absl::string_view text = absl::StripAsciiWhitespace(value);
  std::string json(text);
  if (!absl::StartsWith(text, "{")) {
    absl::string_view path = text;
    absl::ConsumePrefix(&path, "@");
    std::ifstream file{std::string(path)};
    if (!file) return absl::NotFoundError(absl::StrCat("config_json: cannot read ", path));
    std::ostringstream contents;
    contents << file.rdbuf();
    json = contents.str();
  }
  absl::StatusOr<rbplan::v1::SessionConfig> config = rbplan::client::SessionConfigFromJson(json);
  if (!config.ok()) {
    return absl::InvalidArgumentError(absl::StrCat("config_json: ", config.status().message()));
  }
  return config;
}

absl::StatusOr<rbplan::load::LoadOptions> OptionsFromFlags() {
  namespace load = rbplan::load;
  load::LoadOptions options;
  options.server = absl::GetFlag(FLAGS_server);
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      rbplan::client::ChannelCredentialsFromFlags();
  if (!credentials.ok()) return credentials.status();
  options.credentials = *std::move(credentials);
  options.bearer_token = rbplan::client::BearerTokenFromFlags();
  absl::StatusOr<load::LoadMode> mode = load::ParseLoadMode(absl::GetFlag(FLAGS_mode));
  if (!mode.ok()) return mode.status();
  options.mode = *mode;
  options.sessions = absl::GetFlag(FLAGS_sessions);
  options.concurrency = absl::GetFlag(FLAGS_concurrency);
  options.connections = absl::GetFlag(FLAGS_connections);
  options.calls = absl::GetFlag(FLAGS_calls);
  options.duration = absl::GetFlag(FLAGS_duration);
  if (!options.calls && !options.duration) options.calls = 200;
  absl::StatusOr<load::Warmup> warmup = load::ParseWarmup(absl::GetFlag(FLAGS_warmup));
  if (!warmup.ok()) return warmup.status();
  options.warmup = *warmup;
  options.rate = absl::GetFlag(FLAGS_rate);
  options.budget = absl::GetFlag(FLAGS_budget);
  options.deadline_margin = absl::GetFlag(FLAGS_deadline_margin);
  options.iterations = absl::GetFlag(FLAGS_iterations);
  absl::StatusOr<std::shared_ptr<const rbplan::client::ModelCatalog>> models =
      rbplan::client::ModelCatalog::WithPluginDirectory(absl::GetFlag(FLAGS_model_plugin_dir));
  if (!models.ok()) return models.status();
  options.models = *std::move(models);
  if (!absl::GetFlag(FLAGS_config_json).empty()) {
    absl::StatusOr<rbplan::v1::SessionConfig> config =
        ReadConfigJson(absl::GetFlag(FLAGS_config_json));
    if (!config.ok()) return config.status();
    options.config = *std::move(config);
  }
  if (absl::Status s = rbplan::client::ApplySessionFlags(&options.session); !s.ok()) return s;
  options.session.threads = absl::GetFlag(FLAGS_planner_threads);
  options.session.seed = absl::GetFlag(FLAGS_seed);
  options.world_seed = absl::GetFlag(FLAGS_world_seed);
  options.retry.max_retries = absl::GetFlag(FLAGS_max_retries);
  options.retry.initial_backoff = absl::GetFlag(FLAGS_retry_initial_backoff);
  options.retry.max_backoff = absl::GetFlag(FLAGS_retry_max_backoff);
  options.max_p99_ms = absl::GetFlag(FLAGS_max_p99);
  absl::StatusOr<load::ReportFormat> format = load::ParseReportFormat(absl::GetFlag(FLAGS_format));
  if (!format.ok()) return format.status();
  options.format = *format;
  options.output = absl::GetFlag(FLAGS_output);
  options.max_time = absl::GetFlag(FLAGS_max_time);
  options.connect_timeout = absl::GetFlag(FLAGS_connect_timeout);
  options.server_pid = absl::GetFlag(FLAGS_server_pid);
  if (absl::Status valid = options.Validate(); !valid.ok()) return valid;
  return options;
}

bool WriteReport(const std::string& report, const std::string& path) {
  if (path.empty()) {
    std::cout << report << std::flush;
    return true;
  }
  std::ofstream file(path);
  file << report;
  file.close();
  if (!file) {
    std::cerr << "rbplan-load: cannot write " << path << "\n";
    return false;
  }
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage(
      "rbplan-load [flags]: load-tests rbplan-server (see docs/LOAD_TESTING.md).");
  rbplan::client::SetSessionFlagHelp(LoadSessionFlagHelp());
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  const std::vector<char*> positional = absl::ParseCommandLine(args.argc(), args.argv());
  if (positional.size() > 1) {
    std::cerr << "rbplan-load: unexpected argument \"" << positional[1] << "\"\n";
    return kExitUsage;
  }
  absl::StatusOr<rbplan::load::LoadOptions> options = OptionsFromFlags();
  if (!options.ok()) {
    std::cerr << "rbplan-load: " << options.status().message() << "\n";
    return kExitUsage;
  }

  absl::StatusOr<rbplan::load::LoadResult> result = rbplan::load::RunLoad(*options);
  if (!result.ok()) {
    std::cerr << "rbplan-load: " << result.status().ToString() << "\n";
    return kExitFailure;
  }
  const std::string report = options->format == rbplan::load::ReportFormat::kJson
                                 ? rbplan::load::FormatJsonReport(*result)
                                 : rbplan::load::FormatTextReport(*result);
  if (!WriteReport(report, options->output)) return kExitFailure;
  if (result->truncated) {
    std::cerr << "rbplan-load: --max-time ran out before the run was complete\n";
    return kExitFailure;
  }
  const rbplan::load::SloVerdict slo = rbplan::load::CheckSlo(*result);
  if (slo.checked && !slo.met) {
    std::cerr << "rbplan-load: SLO breached: p99 of accepted calls "
              << (slo.p99_ms ? absl::StrCat(*slo.p99_ms, " ms") : std::string("(none accepted)"))
              << " > " << slo.limit_ms << " ms\n";
    return kExitSloBreached;
  }
  return 0;
}
