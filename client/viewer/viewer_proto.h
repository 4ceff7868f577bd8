#ifndef RBPLAN_CLIENT_VIEWER_VIEWER_PROTO_H_
#define RBPLAN_CLIENT_VIEWER_VIEWER_PROTO_H_

// The viewer's data from the service's messages: a plan (with its trees),
// a belief dump and a session's scenario.

#include "client/viewer/viewer_document.h"
#include "rbplan/v1/belief.pb.h"
#include "rbplan/v1/planning_service.pb.h"
#include "rbplan/v1/session.pb.h"

namespace rbplan::viewer {

// `tree_depth`: what the request asked for (-1: no trees). Action nodes of
// the trees are named from the root statistics' names.
ViewerPlan PlanFromProto(const rbplan::v1::PlanResponse& plan, double call_ms, int tree_depth);

// At most `particle_cap` particles, the heaviest; the summary covers all.
ViewerBelief BeliefFromProto(const rbplan::v1::Belief& belief, int particle_cap);

// The map of the session's scenario as the server reports it (every field in
// force is set there, so the defaults need not be known here), by its
// model's scene (client/viewer/viewer_scene.h).
ViewerScenario ScenarioFromSession(const rbplan::v1::Session& session);

// "rbpf", "sirpf"; "rb-pomcpow", ... as the flags spell them.
std::string FilterName(const rbplan::v1::SessionConfig& config);
std::string PlannerName(const rbplan::v1::SessionConfig& config);

}  // namespace rbplan::viewer

#endif  // RBPLAN_CLIENT_VIEWER_VIEWER_PROTO_H_
