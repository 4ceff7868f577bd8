#ifndef RBPLAN_CORE_PLUGIN_MODEL_CONTRACT_H_
#define RBPLAN_CORE_PLUGIN_MODEL_CONTRACT_H_

// The contract a model plug-in must keep (docs/MODELS.md, "The contract"),
// checked by running it: what `rbplan-model-check` prints and what the
// server checks before it serves a plug-in's model. Each check plays seeded
// random walks through the model (actions drawn uniformly, the analytic
// part drawn from its Gaussian) and looks at every number it returns.

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "core/plugin/plugin_model.h"

namespace rbplan {

struct ContractOptions {
  uint64_t seed = 1;
  int walks = 8;        // random walks per check
  int steps = 50;       // at most, each (a walk ends at a terminal event)
  bool threads = true;  // also run walks on two threads at once
  // Draws per action when a plug-in gives its own full-state views, which
  // are compared with the host's composition of them by their moments.
  int full_state_draws = 4000;
};

struct ContractCheck {
  std::string name;     // "deterministic with a seed"
  absl::Status result;  // OK, or what broke it (FAILED_PRECONDITION)
};

// Every check, in order, for a model of `values` (one made by the family,
// then a second one to compare with). The first check is that the family
// makes a model of these values at all; if it does not, it is the only one.
std::vector<ContractCheck> CheckModelContract(const PluginModelFamily& family,
                                              const std::vector<double>& values,
                                              const ContractOptions& options = {});

// OK when every check passed; else the first failure, naming its check.
absl::Status ContractStatus(const std::vector<ContractCheck>& checks);

}  // namespace rbplan

#endif  // RBPLAN_CORE_PLUGIN_MODEL_CONTRACT_H_
