#ifndef RBPLAN_CORE_AGENT_AGENT_MEMORY_LEDGER_H_
#define RBPLAN_CORE_AGENT_AGENT_MEMORY_LEDGER_H_

#include <cstdint>
#include <map>
#include <string>

namespace rbplan {

// What an agent holds, split by what it shares (EstimateAgentMemory,
// planning_agent.h).
struct AgentMemoryEstimate {
  // The particles and the fixed allowance: the agent's alone.
  int64_t own_bytes = 0;
  // Scenario::ModelTableKey; empty when the model shares no table.
  std::string table_key;
  // Scenario::ModelBytes: the table's, held once by all the agents of one
  // key (ModelTableCache), by the agent itself when the key is empty.
  int64_t table_bytes = 0;

  // The agent on its own (EstimatedAgentMemoryBytes).
  int64_t total() const { return own_bytes + table_bytes; }
};

// The memory of a set of agents as they hold it: each agent's own bytes,
// and each distinct table's once while any agent of the set holds it. Not
// thread-safe: its owner's lock guards it.
class AgentMemoryLedger {
 public:
  // What adding an agent of `estimate` to the set would add now.
  int64_t AddedBy(const AgentMemoryEstimate& estimate) const;
  void Add(const AgentMemoryEstimate& estimate);
  // `estimate` must be one that was added and not removed since.
  void Remove(const AgentMemoryEstimate& estimate);

  int64_t bytes() const { return bytes_; }
  // Distinct tables held by the set.
  int64_t tables() const { return static_cast<int64_t>(holders_.size()); }

 private:
  // Agents of the set holding each table.
  std::map<std::string, int64_t, std::less<>> holders_;
  int64_t bytes_ = 0;
};

}  // namespace rbplan

#endif  // RBPLAN_CORE_AGENT_AGENT_MEMORY_LEDGER_H_
