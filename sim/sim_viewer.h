#ifndef RBPLAN_SIM_SIM_VIEWER_H_
#define RBPLAN_SIM_SIM_VIEWER_H_

// rbplan-sim's episodes as the viewer's frames (client/viewer/,
// docs/VIEWER.md): frame k is the world after k steps, the belief the server
// holds after k updates and the plan it made from that belief.

#include "client/viewer/viewer_document.h"
#include "sim/sim_records.h"

namespace rbplan::sim {

// `episode` as recorded with SimOptions::html set (the viewer fields
// filled); steps whose update was never confirmed have no belief.
viewer::ViewerEpisode ViewerEpisodeFromRecord(const EpisodeRecord& episode);

}  // namespace rbplan::sim

#endif  // RBPLAN_SIM_SIM_VIEWER_H_
