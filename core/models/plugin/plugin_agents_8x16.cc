// The plug-in agents of capacity rung (8 sampled, 16 analytic components),
// compiled on their own (plugin_agents.h).
#include "core/models/plugin/plugin_agents_impl.h"

namespace rbplan {
RBPLAN_INSTANTIATE_PLUGIN_RUNG(8, 16)
}  // namespace rbplan
