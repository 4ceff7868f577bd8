#ifndef RBPLAN_CLIENT_MODEL_CATALOG_H_
#define RBPLAN_CLIENT_MODEL_CATALOG_H_

// The models a client program that holds true worlds knows (rbplan-sim,
// rbplan-load): the wire codec of each (to read a SessionConfig's scenario
// as the server does) and its world (world/world.h), for the models of this
// repository and, with --model-plugin-dir, the plug-ins of a directory
// (docs/MODELS.md). One place builds both from the same plug-ins, so that a
// program cannot read a plug-in's scenario it has no world for, or the
// reverse.
//
// It sits in the top layer (docs/ARCHITECTURE.md, Layers) because it ties
// three lower ones together: the wire's ScenarioCodecs, the world's
// WorldFactories and the plug-in loader.

#include <memory>
#include <set>
#include <string>

#include "absl/status/statusor.h"
#include "plugins/model_plugin_library.h"
#include "wire/scenario_codec.h"
#include "world/world.h"

namespace rbplan::client {

class ModelCatalog {
 public:
  // The models of this repository only (ScenarioCodecs::BuiltIn(),
  // WorldFactories::BuiltIn()).
  static std::shared_ptr<const ModelCatalog> BuiltIn();

  // The built-in models and the plug-ins of `directory`
  // (ModelPluginSet::LoadDirectory, the built-in names reserved: a plug-in
  // may not shadow one). An empty `directory`: BuiltIn(). The loader's
  // FAILED_PRECONDITION ("--model-plugin-dir DIR: ...", naming the file)
  // when a plug-in does not load: the program stops, as the server does,
  // rather than run without a model its user asked for.
  static absl::StatusOr<std::shared_ptr<const ModelCatalog>> WithPluginDirectory(
      const std::string& directory);

  // The names the plug-ins may not take: every model compiled in.
  static std::set<std::string> BuiltInModelNames();

  const server::ScenarioCodecs& codecs() const { return codecs_; }
  const sim::WorldFactories& worlds() const { return worlds_; }
  // The loaded families (empty for BuiltIn()); they keep their libraries
  // mapped as long as this catalog, and the scenarios and worlds made
  // from it, live.
  const plugins::ModelPluginSet& plugins() const { return plugins_; }

 private:
  ModelCatalog() = default;

  server::ScenarioCodecs codecs_;
  sim::WorldFactories worlds_;
  plugins::ModelPluginSet plugins_;
};

}  // namespace rbplan::client

#endif  // RBPLAN_CLIENT_MODEL_CATALOG_H_
