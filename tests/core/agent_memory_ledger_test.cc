// AgentMemoryLedger against a reference that recounts the whole set after
// every change: each agent's own bytes, each distinct table's once, a
// keyless table as the agent's own.

#include "core/agent/agent_memory_ledger.h"

#include <gtest/gtest.h>

#include <random>
#include <set>
#include <string>
#include <vector>

namespace rbplan {
namespace {

int64_t Recount(const std::vector<AgentMemoryEstimate>& set) {
  int64_t bytes = 0;
  std::set<std::string> tables;
  for (const AgentMemoryEstimate& agent : set) {
    bytes += agent.own_bytes;
    if (agent.table_key.empty()) {
      bytes += agent.table_bytes;
    } else if (tables.insert(agent.table_key).second) {
      bytes += agent.table_bytes;
    }
  }
  return bytes;
}

TEST(AgentMemoryLedgerTest, CountsEachTableOnceWhileHeld) {
  AgentMemoryLedger ledger;
  const AgentMemoryEstimate map_a{100, "a", 5000};
  const AgentMemoryEstimate map_b{200, "b", 7000};
  EXPECT_EQ(ledger.AddedBy(map_a), 5100);
  ledger.Add(map_a);
  EXPECT_EQ(ledger.AddedBy(map_a), 100);
  ledger.Add(map_a);
  ledger.Add(map_b);
  EXPECT_EQ(ledger.bytes(), 100 + 100 + 5000 + 200 + 7000);
  EXPECT_EQ(ledger.tables(), 2);
  ledger.Remove(map_a);
  EXPECT_EQ(ledger.bytes(), 100 + 5000 + 200 + 7000);
  ledger.Remove(map_a);
  EXPECT_EQ(ledger.bytes(), 200 + 7000);
  EXPECT_EQ(ledger.tables(), 1);
}

TEST(AgentMemoryLedgerTest, MatchesARecountOverRandomAddsAndRemoves) {
  std::mt19937 random(26);
  const std::vector<std::string> keys = {"", "map-1", "map-2", "map-3"};
  // A key's table has one size (equal keys, equal tables).
  const std::vector<int64_t> table_bytes = {300, 2'000'000, 1'500'000, 40};
  std::vector<AgentMemoryEstimate> set;
  AgentMemoryLedger ledger;
  for (int step = 0; step < 5000; ++step) {
    if (set.empty() || random() % 3 != 0) {
      const size_t k = random() % keys.size();
      const AgentMemoryEstimate agent{static_cast<int64_t>(1000 + random() % 50000), keys[k],
                                      table_bytes[k]};
      std::vector<AgentMemoryEstimate> with = set;
      with.push_back(agent);
      ASSERT_EQ(ledger.AddedBy(agent), Recount(with) - Recount(set)) << step;
      ledger.Add(agent);
      set = std::move(with);
    } else {
      const size_t i = random() % set.size();
      ledger.Remove(set[i]);
      set.erase(set.begin() + static_cast<std::ptrdiff_t>(i));
    }
    ASSERT_EQ(ledger.bytes(), Recount(set)) << step;
  }
}

}  // namespace
}  // namespace rbplan
