#ifndef RBPLAN_PLUGINS_MODEL_PLUGIN_LIBRARY_H_
#define RBPLAN_PLUGINS_MODEL_PLUGIN_LIBRARY_H_

// Loading model plug-ins (docs/MODELS.md, docs/SECURITY.md "Model
// plug-ins"): shared libraries an operator installs in one directory, each
// exporting the table of core/plugin/model_plugin_abi.h. A plug-in runs in
// the server's process with the server's rights, like an nginx module, so
// the loader takes only files nobody but their owner (root or the server's
// own user) can change, from that directory only.

#include <map>
#include <memory>
#include <set>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "core/plugin/plugin_model.h"

namespace rbplan::plugins {

// Opens the shared library at `path` (after the checks described above,
// applied to the file and the directory it is in), finds its entry point
// and checks its table (PluginModelFamily::FromTable). FAILED_PRECONDITION
// naming the file and the reason otherwise; nothing stays loaded then.
absl::StatusOr<std::shared_ptr<const PluginModelFamily>> LoadModelPlugin(const std::string& path);

// The plug-ins of one directory, by model name.
class ModelPluginSet {
 public:
  ModelPluginSet() = default;
  // Every file of `directory` whose name ends in ".so" (not its
  // subdirectories), loaded with LoadModelPlugin; a symbolic link counts
  // only if it resolves to a file in the directory (loaded once). Fails on
  // the first plug-in that does not load, on two plug-ins of one name, and on
  // a name in `reserved` (a model compiled into the program): the operator
  // fixes the directory, rather than the server starting without a model
  // its clients expect.
  static absl::StatusOr<ModelPluginSet> LoadDirectory(const std::string& directory,
                                                      const std::set<std::string>& reserved);

  // Null when no plug-in has this name.
  std::shared_ptr<const PluginModelFamily> Find(const std::string& name) const;
  // In name order.
  std::vector<std::shared_ptr<const PluginModelFamily>> families() const;
  bool empty() const { return families_.empty(); }

 private:
  std::map<std::string, std::shared_ptr<const PluginModelFamily>> families_;
};

}  // namespace rbplan::plugins

#endif  // RBPLAN_PLUGINS_MODEL_PLUGIN_LIBRARY_H_
