// rbplan used as an installed library: plans in process with the core
// (rbplan::core) and talks to a running rbplan-server with the client
// (rbplan::client), checking that the server's version is the library's.
//
//   rbplan_consumer --server=HOST:PORT
//
// Prints a line per check and "consumer: ok"; exits 1 at the first failure.
#include <cstdio>
#include <cstring>
#include <memory>
#include <string>

#include "client/rbplan_client.h"
#include "core/agent/planning_agent.h"
#include "core/quadrature/rule_cache.h"
#include "core/version/version.h"

namespace {

int Fail(const std::string& what) {
  std::fprintf(stderr, "consumer: FAILED: %s\n", what.c_str());
  return 1;
}

}  // namespace

int main(int argc, char** argv) {
  std::string server;
  for (int i = 1; i < argc; ++i) {
    if (std::strncmp(argv[i], "--server=", 9) == 0) server = argv[i] + 9;
  }
  if (server.empty()) return Fail("usage: rbplan_consumer --server=HOST:PORT");
  std::printf("consumer: rbplan %s\n", rbplan::kVersion);

  // In process: the canonical scenario, an RBPF belief and RB-POMCPOW.
  rbplan::AgentConfig config;
  config.seed = 7;
  config.rbpf.num_particles = 50;
  auto agent = rbplan::PlanningAgent::Create(config, std::make_shared<rbplan::QuadratureRuleCache>());
  if (!agent.ok()) return Fail("PlanningAgent::Create: " + agent.status().ToString());
  rbplan::PlannerBudget budget;
  budget.max_iterations = 50;
  auto local_plan = (*agent)->Plan(budget);
  if (!local_plan.ok()) return Fail("in-process Plan: " + local_plan.status().ToString());
  if (local_plan->best_action < 0 || local_plan->best_action >= (*agent)->num_actions() ||
      local_plan->iterations != 50) {
    return Fail("in-process plan: action " + std::to_string(local_plan->best_action) + ", " +
                std::to_string(local_plan->iterations) + " iterations");
  }
  std::printf("consumer: in process: action %d after %lld iterations\n", local_plan->best_action,
              static_cast<long long>(local_plan->iterations));

  // Over the wire.
  rbplan::client::ClientOptions options;
  options.target = server;
  auto client = rbplan::client::PlanningClient::Connect(options);
  if (!client.ok()) return Fail("Connect: " + client.status().ToString());
  auto info = (*client)->GetServerInfo();
  if (!info.ok()) return Fail("GetServerInfo: " + info.status().ToString());
  if (info->version() != rbplan::kVersion || info->api_package() != rbplan::kApiPackage) {
    return Fail("server reports " + info->version() + " (" + info->api_package() +
                "), this library is " + rbplan::kVersion);
  }
  std::printf("consumer: server %s (%s)\n", info->version().c_str(), info->api_package().c_str());
  rbplan::client::SessionSettings settings;
  settings.particles = 50;
  settings.seed = 7;
  auto session_config = rbplan::client::MakeSessionConfig(settings);
  if (!session_config.ok()) return Fail("MakeSessionConfig: " + session_config.status().ToString());
  auto session = (*client)->CreateSession(*session_config);
  if (!session.ok()) return Fail("CreateSession: " + session.status().ToString());
  rbplan::client::PlanOptions plan_options;
  plan_options.max_iterations = 50;
  auto remote_plan = (*client)->Plan(session->name(), plan_options);
  if (!remote_plan.ok()) return Fail("Plan: " + remote_plan.status().ToString());
  std::printf("consumer: %s: action %d\n", session->name().c_str(), remote_plan->action());
  if (absl::Status deleted = (*client)->DeleteSession(session->name()); !deleted.ok()) {
    return Fail("DeleteSession: " + deleted.ToString());
  }
  std::printf("consumer: ok\n");
  return 0;
}
