#include "core/agent/agent_memory_ledger.h"

namespace rbplan {

int64_t AgentMemoryLedger::AddedBy(const AgentMemoryEstimate& estimate) const {
  if (estimate.table_key.empty()) return estimate.total();
  const bool table_held = holders_.find(estimate.table_key) != holders_.end();
  return estimate.own_bytes + (table_held ? 0 : estimate.table_bytes);
}

void AgentMemoryLedger::Add(const AgentMemoryEstimate& estimate) {
  bytes_ += AddedBy(estimate);
  if (!estimate.table_key.empty()) ++holders_[estimate.table_key];
}

void AgentMemoryLedger::Remove(const AgentMemoryEstimate& estimate) {
  bytes_ -= estimate.own_bytes;
  if (estimate.table_key.empty()) {
    bytes_ -= estimate.table_bytes;
    return;
  }
  auto it = holders_.find(estimate.table_key);
  if (it == holders_.end()) return;  // not added: nothing of it is counted
  if (--it->second == 0) {
    bytes_ -= estimate.table_bytes;
    holders_.erase(it);
  }
}

}  // namespace rbplan
