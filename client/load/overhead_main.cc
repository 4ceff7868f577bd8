// rbplan-plan-overhead: what the service adds to a plan. It creates one
// session on a (loopback) server, rebuilds the very same agent in process from
// the configuration the server reports (Session.config has every field set,
// seed included, and goes through the server's own SessionConfig → AgentConfig
// conversion), then alternates the same plan — same belief, same seed, same
// iteration cap, a time budget that never binds — in process
// (PlanningAgent::Plan) and over gRPC. Both do identical work (the tool checks
// that action and iteration count agree), so the difference of their p50s is
// the cost of the RPC: serialization, loopback, gRPC, the service's
// scheduling (docs/ARCHITECTURE.md, Performance targets: at most 0.3 ms).
//
//   rbplan-plan-overhead --server=127.0.0.1:50051 --calls=500 --iterations=50
//
// This links the server library only for that conversion, so that the
// in-process agent cannot drift from what a session is.

#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <string>

#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/str_format.h"
#include "client/load/latency_histogram.h"
#include "client/load/session_workload.h"
#include "client/rbplan_client.h"
#include "client/tls_flags.h"
#include "core/agent/planning_agent.h"
#include "core/util/command_line.h"
#include "wire/config_conversion.h"

ABSL_FLAG(std::string, server, "127.0.0.1:50051", "Server address.");
ABSL_FLAG(int, calls, 500, "Plans measured each way.");
ABSL_FLAG(int, warmup, 50, "Plans each way before measuring.");
ABSL_FLAG(int64_t, iterations, 50,
          "Iteration cap of every plan (with no --budget, the only bound).");
ABSL_FLAG(std::optional<int32_t>, particles, std::nullopt, "Session particles (default 100).");
ABSL_FLAG(std::string, filter, "", "Filter kind (default rbpf).");
ABSL_FLAG(std::string, planner, "", "Planner algorithm (default rb-pomcpow).");
ABSL_FLAG(uint64_t, seed, 7, "Session seed.");
ABSL_FLAG(std::optional<absl::Duration>, budget, std::nullopt,
          "Give every plan this time budget (and raise --iterations so that it binds): then "
          "the two sides no longer do identical work, but the in-process side shows how far "
          "the planner itself overruns a budget.");

namespace {

namespace load = rbplan::load;

int Fail(const absl::Status& status, int exit_code) {
  std::cerr << "rbplan-plan-overhead: " << status.ToString() << "\n";
  return exit_code;
}

std::string Line(const char* what, const load::LatencyHistogram& h) {
  return absl::StrFormat("  %-28s p50 %8.3f ms  p90 %8.3f ms  p99 %8.3f ms  mean %8.3f ms\n", what,
                         h.Percentile(50) * 1e-6, h.Percentile(90) * 1e-6, h.Percentile(99) * 1e-6,
                         h.mean() * 1e-6);
}

int Run() {
  rbplan::client::SessionSettings settings;
  settings.particles = absl::GetFlag(FLAGS_particles);
  settings.seed = absl::GetFlag(FLAGS_seed);
  if (!absl::GetFlag(FLAGS_filter).empty()) {
    auto kind = rbplan::client::ParseFilterKind(absl::GetFlag(FLAGS_filter));
    if (!kind.ok()) return Fail(kind.status(), 2);
    settings.filter = *kind;
  }
  if (!absl::GetFlag(FLAGS_planner).empty()) {
    auto algorithm = rbplan::client::ParsePlannerAlgorithm(absl::GetFlag(FLAGS_planner));
    if (!algorithm.ok()) return Fail(algorithm.status(), 2);
    settings.planner = *algorithm;
  }
  absl::StatusOr<rbplan::v1::SessionConfig> config = rbplan::client::MakeSessionConfig(settings);
  if (!config.ok()) return Fail(config.status(), 2);

  rbplan::client::ClientOptions client_options;
  client_options.target = absl::GetFlag(FLAGS_server);
  absl::StatusOr<std::shared_ptr<grpc::ChannelCredentials>> credentials =
      rbplan::client::ChannelCredentialsFromFlags();
  if (!credentials.ok()) {
    std::cerr << "rbplan-plan-overhead: " << credentials.status().message() << "\n";
    return 2;
  }
  client_options.credentials = *std::move(credentials);
  client_options.bearer_token = rbplan::client::BearerTokenFromFlags();
  auto client = rbplan::client::PlanningClient::Connect(client_options);
  if (!client.ok()) return Fail(client.status(), 1);
  if (absl::Status ready = (*client)->WaitForReady(absl::Seconds(10)); !ready.ok()) {
    return Fail(ready, 1);
  }
  absl::StatusOr<rbplan::v1::Session> session = (*client)->CreateSession(*config);
  if (!session.ok()) return Fail(session.status(), 1);

  // Limits wide enough for any config the server accepted.
  rbplan::server::ConfigLimits limits;
  limits.max_particles = 1 << 30;
  limits.workers = 256;
  limits.max_budget = absl::Hours(1);
  absl::StatusOr<rbplan::server::SessionSettings> resolved =
      rbplan::server::SessionSettingsFromProto(session->config(), limits, session->config().seed());
  if (!resolved.ok()) return Fail(resolved.status(), 1);
  absl::StatusOr<std::unique_ptr<rbplan::PlanningAgent>> agent = rbplan::PlanningAgent::Create(
      resolved->agent, std::make_shared<rbplan::QuadratureRuleCache>());
  if (!agent.ok()) return Fail(agent.status(), 1);

  const int64_t iterations = absl::GetFlag(FLAGS_iterations);
  const std::optional<absl::Duration> time_budget = absl::GetFlag(FLAGS_budget);
  rbplan::PlannerBudget budget;
  budget.max_iterations = iterations;  // no time limit: the cap alone ends the search
  rbplan::client::PlanOptions remote;
  remote.max_iterations = iterations;
  remote.budget = absl::Seconds(5);  // far above any capped plan: never binds
  if (time_budget) {
    budget.time_budget_nanos = absl::ToInt64Nanoseconds(*time_budget);
    remote.budget = *time_budget;
  }
  rbplan::client::CallOptions call;
  call.deadline = absl::Seconds(10);

  load::LatencyHistogram local, wire, server_search, wire_minus_search, local_search;
  // The floor under the overhead: a call the server answers on gRPC's own
  // thread (GetSession: no worker, no search), and a one-iteration plan (the
  // hand-off to a worker and back, next to no search).
  load::LatencyHistogram health_check, get_session, tiny_plan;
  rbplan::client::PlanOptions one_iteration;
  one_iteration.max_iterations = 1;
  int mismatches = 0;
  const int warmup = absl::GetFlag(FLAGS_warmup);
  const int calls = absl::GetFlag(FLAGS_calls);
  for (int i = 0; i < warmup + calls; ++i) {
    const bool measured = i >= warmup;
    int64_t start = load::MonotonicNanos();
    absl::StatusOr<rbplan::PlanResult> in_process = (*agent)->Plan(budget);
    const int64_t local_nanos = load::MonotonicNanos() - start;
    start = load::MonotonicNanos();
    absl::StatusOr<rbplan::v1::PlanResponse> over_wire =
        (*client)->Plan(session->name(), remote, call);
    const int64_t wire_nanos = load::MonotonicNanos() - start;
    if (!in_process.ok() || !over_wire.ok()) {
      std::fprintf(stderr, "plan failed: %s / %s\n", in_process.status().ToString().c_str(),
                   over_wire.status().ToString().c_str());
      (*client)->DeleteSession(session->name()).IgnoreError();
      return 1;
    }
    // Identical work is only promised when the iteration cap ends both.
    if (!time_budget && (in_process->best_action != over_wire->action() ||
                         in_process->iterations != over_wire->statistics().iterations())) {
      ++mismatches;
    }
    start = load::MonotonicNanos();
    const absl::Status healthy = (*client)->CheckHealth("", call).status();
    const int64_t health_nanos = load::MonotonicNanos() - start;
    start = load::MonotonicNanos();
    const absl::Status got = (*client)->GetSession(session->name(), call).status();
    const int64_t get_nanos = load::MonotonicNanos() - start;
    start = load::MonotonicNanos();
    const absl::Status tiny = (*client)->Plan(session->name(), one_iteration, call).status();
    const int64_t tiny_nanos = load::MonotonicNanos() - start;
    if (!healthy.ok() || !got.ok() || !tiny.ok()) {
      std::fprintf(stderr, "floor calls failed: %s / %s / %s\n", healthy.ToString().c_str(),
                   got.ToString().c_str(), tiny.ToString().c_str());
      (*client)->DeleteSession(session->name()).IgnoreError();
      return 1;
    }
    if (!measured) continue;
    health_check.Record(health_nanos);
    get_session.Record(get_nanos);
    tiny_plan.Record(tiny_nanos);
    const int64_t search = absl::ToInt64Nanoseconds(
        rbplan::client::FromProtoDuration(over_wire->statistics().elapsed()));
    local.Record(local_nanos);
    local_search.Record(in_process->elapsed_nanos);
    wire.Record(wire_nanos);
    server_search.Record(search);
    wire_minus_search.Record(wire_nanos - search);
  }
  (*client)->DeleteSession(session->name()).IgnoreError();

  std::cout << absl::StrFormat(
      "rbplan-plan-overhead: %d plans each way, %d iterations, budget %s, session %s (%s, %d "
      "particles)\n",
      calls, iterations, time_budget ? absl::FormatDuration(*time_budget) : "none", session->name(),
      rbplan::v1::FilterKind_Name(session->config().filter().kind()),
      session->config().filter().particles());
  std::cout << Line("in process (PlanningAgent)", local)
            << Line("in process: search elapsed", local_search)
            << Line("over gRPC (client latency)", wire) << Line("server search time", server_search)
            << Line("gRPC latency - search", wire_minus_search)
            << Line("Health.Check (gRPC's own)", health_check)
            << Line("GetSession (no worker)", get_session)
            << Line("Plan, 1 iteration", tiny_plan);
  std::cout << absl::StrFormat("  overhead (p50 gRPC - p50 in process): %.3f ms\n",
                               (wire.Percentile(50) - local.Percentile(50)) * 1e-6);
  std::cout << absl::StrFormat("  plans that differed (action or iterations): %d of %d\n",
                               mismatches, warmup + calls);
  return mismatches == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  absl::SetProgramUsageMessage("rbplan-plan-overhead: the same plan in process and over gRPC.");
  rbplan::ListOwnFlagsInHelp();
  rbplan::UnderscoreFlagArgv args(argc, argv);
  absl::ParseCommandLine(args.argc(), args.argv());
  return Run();
}
