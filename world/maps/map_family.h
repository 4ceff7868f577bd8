#ifndef RBPLAN_WORLD_MAPS_MAP_FAMILY_H_
#define RBPLAN_WORLD_MAPS_MAP_FAMILY_H_

// The map family of the planner experiments and of the tuning sweep: the
// canonical scenario (docs/ARCHITECTURE.md, The canonical scenario) and
// variations of it — obstacles on and
// off the start–goal line, several obstacles, other landmark layouts and
// starts. One place defines them; rbplan-experiments, rbplan_planner_sweep
// and the tests all take them from here.
//
// Each map is marked for tuning or for reporting: defaults are tuned on the
// tuning maps and reported on every map, with the held-out ones (among them
// the canonical scenario) saying how well the tuning carries over.

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/models/localization/localization_model.h"

namespace rbplan::sim {

struct NamedMap {
  std::string name;         // e.g. "canonical"
  std::string description;  // one line
  LocalizationOptions scenario;
  bool tuning = false;  // true: tuning set; false: held out
};

// Every map, the canonical one first.
std::vector<NamedMap> MapFamily();

// The maps whose names appear in `names` (comma-separated; "all" or empty:
// every map; "tuning", "held-out": those sets). NOT_FOUND names the unknown.
absl::StatusOr<std::vector<NamedMap>> SelectMaps(const std::string& names);

}  // namespace rbplan::sim

#endif  // RBPLAN_WORLD_MAPS_MAP_FAMILY_H_
