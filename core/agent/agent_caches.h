#ifndef RBPLAN_CORE_AGENT_AGENT_CACHES_H_
#define RBPLAN_CORE_AGENT_AGENT_CACHES_H_

#include <memory>

#include "core/agent/model_table_cache.h"
#include "core/quadrature/rule_cache.h"

namespace rbplan {

// What agents share, owned by whoever owns the agents (a server, an
// experiment) and passed to every PlanningAgent::Create and Restore: the
// quadrature rules and the models' solved tables, each immutable once built.
struct AgentCaches {
  // Both caches new and empty.
  static AgentCaches Fresh() {
    return {std::make_shared<QuadratureRuleCache>(), std::make_shared<ModelTableCache>()};
  }

  std::shared_ptr<QuadratureRuleCache> rules;  // must not be null
  // Null: every agent solves its own tables.
  std::shared_ptr<ModelTableCache> tables;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_AGENT_AGENT_CACHES_H_
