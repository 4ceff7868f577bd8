#ifndef RBPLAN_CLIENT_LOAD_WORLD_WORKLOADS_H_
#define RBPLAN_CLIENT_LOAD_WORLD_WORKLOADS_H_

// The workloads that feed the filter observations of a simulated true world
// (step: UpdateBelief + Plan; run: a Run stream). Made through
// SessionWorkload::Create; declared here so that file stays about the common
// part.

#include <memory>

#include "client/load/session_workload.h"

namespace rbplan::load {

std::unique_ptr<SessionWorkload> MakeStepWorkload(const WorkloadContext& context, int index);
std::unique_ptr<SessionWorkload> MakeRunWorkload(const WorkloadContext& context, int index);

}  // namespace rbplan::load

#endif  // RBPLAN_CLIENT_LOAD_WORLD_WORKLOADS_H_
