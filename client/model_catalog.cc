#include "client/model_catalog.h"

#include <utility>
#include <vector>

#include "wire/models/plugin/plugin_codec.h"
#include "world/models/plugin/plugin_world.h"

namespace rbplan::client {

std::set<std::string> ModelCatalog::BuiltInModelNames() {
  const std::vector<std::string> names = server::ScenarioCodecs::BuiltIn().ModelNames();
  return std::set<std::string>(names.begin(), names.end());
}

std::shared_ptr<const ModelCatalog> ModelCatalog::BuiltIn() {
  // Built once: the built-in registries are immutable, so is a copy of them.
  static const std::shared_ptr<const ModelCatalog> built_in = [] {
    std::shared_ptr<ModelCatalog> catalog(new ModelCatalog());
    catalog->codecs_ = server::ScenarioCodecs::BuiltIn();
    catalog->worlds_ = sim::WorldFactories::BuiltIn();
    return std::shared_ptr<const ModelCatalog>(std::move(catalog));
  }();
  return built_in;
}

absl::StatusOr<std::shared_ptr<const ModelCatalog>> ModelCatalog::WithPluginDirectory(
    const std::string& directory) {
  if (directory.empty()) return BuiltIn();
  absl::StatusOr<plugins::ModelPluginSet> loaded =
      plugins::ModelPluginSet::LoadDirectory(directory, BuiltInModelNames());
  // The loader's messages name the flag and the file already.
  if (!loaded.ok()) return loaded.status();
  std::shared_ptr<ModelCatalog> catalog(new ModelCatalog());
  catalog->plugins_ = *std::move(loaded);
  // The codecs as the server builds them (rbplan-server --model-plugin-dir),
  // so that both read a config alike.
  absl::StatusOr<server::ScenarioCodecs> codecs =
      server::WithPluginModels(server::ScenarioCodecs::BuiltIn(), catalog->plugins_.families());
  if (!codecs.ok()) return codecs.status();
  catalog->codecs_ = *std::move(codecs);
  catalog->worlds_ = sim::WorldFactories::BuiltIn();
  for (const std::shared_ptr<const PluginModelFamily>& family : catalog->plugins_.families()) {
    // One factory for every plug-in: MakePluginWorld takes the model from
    // the scenario the family's codec made. The reserved names keep it from
    // colliding with a built-in model's world.
    if (absl::Status s = catalog->worlds_.Add(family->name(), sim::MakePluginWorld); !s.ok()) {
      return s;
    }
  }
  return std::shared_ptr<const ModelCatalog>(std::move(catalog));
}

}  // namespace rbplan::client
