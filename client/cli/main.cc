// rbplan: the command-line client of the planning service.
//
//   rbplan [--server=HOST:PORT] [--output=json|text] [--deadline=30s] COMMAND [ARGS]
//
// Exit status: 0 on success, 1 when the call (or its arguments) failed, with
// "rbplan: CODE: message" on stderr (CODE the canonical gRPC code name), and
// 2 on a missing or unknown command.

#include <algorithm>
#include <cstdint>
#include <iostream>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "absl/time/time.h"
#include "client/cli/commands.h"
#include "client/cli/output.h"
#include "client/planning_client.h"
#include "client/session_flags.h"
#include "client/tls_flags.h"
#include "core/util/command_line.h"

ABSL_FLAG(std::string, server, "127.0.0.1:50051", "Server address (a gRPC target).");
ABSL_FLAG(absl::Duration, deadline, absl::Seconds(30), "Deadline of each call.");
ABSL_FLAG(std::string, output, "text", "Output format: json or text.");
ABSL_FLAG(bool, wait_for_ready, false,
          "Wait (up to --deadline) for the server to come up instead of failing at once.");

ABSL_FLAG(std::string, config_json, "",
          "create: a whole SessionConfig as proto3 JSON, or @FILE to read it from FILE. "
          "The other create flags override its fields.");
ABSL_FLAG(std::string, session_id, "", "create: the id to give the session (default: random).");
ABSL_FLAG(std::optional<int64_t>, iterations, std::nullopt,
          "create: the session's iteration cap per plan; plan: this plan's cap (0: no cap; "
          "default: none, a plan uses its budget).");
ABSL_FLAG(std::optional<absl::Duration>, budget, std::nullopt,
          "create: the session's default plan budget; plan: this plan's budget (e.g. 50ms).");
ABSL_FLAG(std::optional<int32_t>, threads, std::nullopt, "create: planning threads per plan.");
ABSL_FLAG(std::optional<uint64_t>, seed, std::nullopt, "create: seed of the belief and plans.");

ABSL_FLAG(std::optional<int32_t>, action, std::nullopt, "update: index of the action taken.");
ABSL_FLAG(std::string, observation, "",
          "update: the observation as comma-separated numbers, in the session model's order "
          "(Session.observation_dim values; localization: r1,b1,...,rJ,bJ; search_rescue: "
          "range,bearing,detection per landmark, nan for what was not read).");
ABSL_FLAG(std::string, readings, "",
          "update, search_rescue: the landmarks read, as LANDMARK:RANGE:BEARING pieces separated "
          "by commas (index, m, rad; e.g. 0:4.9:0.63,2:11.3:0.26), or none; sent as "
          "landmark_observation instead of --observation.");
ABSL_FLAG(std::string, detections, "",
          "update, search_rescue: a scan's detection bits, as LANDMARK:0 or LANDMARK:1 pieces "
          "separated by commas (e.g. 0:1,3:0), or none.");
ABSL_FLAG(std::optional<int64_t>, expected_step, std::nullopt,
          "update: the session's step before this update (default: read it first).");

ABSL_FLAG(std::optional<int32_t>, tree_depth, std::nullopt,
          "plan: also return the search trees down to this depth.");
ABSL_FLAG(std::string, html, "",
          "plan: also write the plan, its trees and the belief to this file as the episode "
          "viewer's page (docs/VIEWER.md).");

ABSL_FLAG(int32_t, page_size, 0, "list: sessions per page (0: the server's default).");
ABSL_FLAG(std::string, page_token, "", "list: the page to fetch (next_page_token).");
ABSL_FLAG(bool, all, false, "list: fetch every page.");

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// The shared session flags (client/session_flags.h) are create's.
rbplan::client::SessionFlagHelp CreateFlagHelp() {
  rbplan::client::SessionFlagHelp help;
  help.filter = "create: filter kind, rbpf or sirpf.";
  help.particles = "create: number of particles.";
  help.planner =
      "create: planner algorithm: rb-pomcpow, pomcpow, pomcpow-rb-sampled, rb-pomcp, pomcp.";
  help.rollout_policy =
      "create: rollout policy: random, heuristic (goal-seeking) or guided (steers around "
      "the obstacles).";
  help.leaf_value =
      "create: how a new tree leaf is valued: rollout, zero or heuristic (the model's "
      "cost-to-go estimate).";
  help.condition_on_survival =
      "create: true or false: continue a step that may end the episode with the surviving "
      "mass.";
  help.planner_preset =
      "create: planner preset to start from: default (the tuned defaults) or paper (the "
      "paper's configuration); the other planner flags override it.";
  return help;
}

int Fail(const absl::Status& status) {
  // absl::Status::ToString() is "CODE: message" with the canonical code name.
  std::cerr << "rbplan: " << status.ToString() << "\n";
  return kExitFailure;
}

}  // namespace

int main(int argc, char** argv) {
  namespace cli = rbplan::client::cli;
  absl::SetProgramUsageMessage(absl::StrCat(
      "rbplan [flags] COMMAND [ARGS]\n\ncommands: ", absl::StrJoin(cli::CommandNames(), ", "),
      "\n  create                     new session (--filter, --particles, --planner, "
      "--iterations, --budget, --seed, --rollout_policy, --leaf_value, "
      "--condition_on_survival, --planner_preset, --config_json)\n"
      "  get NAME | delete NAME     one session\n"
      "  list                       sessions in name order (--page_size, --all)\n"
      "  update NAME                one belief step (--action, --observation or --readings "
      "and --detections, --expected_step)\n"
      "  plan NAME                  the next action (--budget, --iterations, --tree_depth, "
      "--html)\n"
      "  belief NAME                the particles (and the landmarks of a search_rescue "
      "session)\n"
      "  health [SERVICE]           grpc.health.v1 status\n"
      "  server-info                the server's version and API package\n"
      "  models                     the served models: SessionConfig field, sizes, actions\n"
      "NAME is sessions/ID or ID. See docs/CLIENTS.md."));
  rbplan::client::SetSessionFlagHelp(CreateFlagHelp());
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  std::vector<char*> positional = absl::ParseCommandLine(args.argc(), args.argv());
  if (positional.size() < 2) {
    std::cerr << absl::ProgramUsageMessage() << "\n";
    return kExitUsage;
  }
  const std::string command = positional[1];
  const std::vector<std::string> arguments(positional.begin() + 2, positional.end());
  const std::vector<std::string> names = cli::CommandNames();
  if (std::find(names.begin(), names.end(), command) == names.end()) {
    std::cerr << "rbplan: unknown command \"" << command << "\"; one of "
              << absl::StrJoin(names, ", ") << "\n";
    return kExitUsage;
  }

  cli::CommandOptions options;
  absl::StatusOr<cli::OutputFormat> output = cli::ParseOutputFormat(absl::GetFlag(FLAGS_output));
  if (!output.ok()) return Fail(output.status());
  options.output = *output;
  options.call.deadline = absl::GetFlag(FLAGS_deadline);
  options.call.wait_for_ready = absl::GetFlag(FLAGS_wait_for_ready);
  options.config_json = absl::GetFlag(FLAGS_config_json);
  options.session_id = absl::GetFlag(FLAGS_session_id);
  // As typed: create parses them, so that a bad name fails that command only.
  const rbplan::client::SessionFlags session = rbplan::client::SessionFlagsFromCommandLine();
  options.filter = session.filter;
  options.planner = session.planner;
  options.particles = session.particles;
  options.threads = absl::GetFlag(FLAGS_threads);
  options.seed = absl::GetFlag(FLAGS_seed);
  options.planner_flags = session.planner_flags;
  options.budget = absl::GetFlag(FLAGS_budget);
  options.iterations = absl::GetFlag(FLAGS_iterations);
  options.action = absl::GetFlag(FLAGS_action);
  options.observation = absl::GetFlag(FLAGS_observation);
  options.readings = absl::GetFlag(FLAGS_readings);
  options.detections = absl::GetFlag(FLAGS_detections);
  options.expected_step = absl::GetFlag(FLAGS_expected_step);
  options.tree_depth = absl::GetFlag(FLAGS_tree_depth);
  options.html = absl::GetFlag(FLAGS_html);
  options.page_size = absl::GetFlag(FLAGS_page_size);
  options.page_token = absl::GetFlag(FLAGS_page_token);
  options.all_pages = absl::GetFlag(FLAGS_all);

  rbplan::client::ClientOptions client_options;
  client_options.target = absl::GetFlag(FLAGS_server);
  client_options.default_deadline = absl::GetFlag(FLAGS_deadline);
  client_options.bearer_token = rbplan::client::BearerTokenFromFlags();
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      rbplan::client::ChannelCredentialsFromFlags();
  if (!credentials.ok()) return Fail(credentials.status());
  client_options.credentials = *std::move(credentials);
  absl::StatusOr<std::unique_ptr<rbplan::client::PlanningClient>> client =
      rbplan::client::PlanningClient::Connect(client_options);
  if (!client.ok()) return Fail(client.status());

  const absl::Status status = cli::RunCommand(command, arguments, options, **client, std::cout);
  std::cout.flush();
  if (!status.ok()) return Fail(status);
  return 0;
}
