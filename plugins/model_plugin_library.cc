#include "plugins/model_plugin_library.h"

#include <dirent.h>
#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <utility>

#include "absl/strings/match.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"

namespace rbplan::plugins {
namespace {

absl::Status Refused(const std::string& path, absl::string_view why) {
  return absl::FailedPreconditionError(absl::StrCat("model plug-in ", path, ": ", why));
}

// The path with symbolic links and dots resolved; empty with errno set on
// failure.
std::string RealPath(const std::string& path) {
  char resolved[PATH_MAX];
  if (realpath(path.c_str(), resolved) == nullptr) return "";
  return resolved;
}

std::string Parent(const std::string& path) {
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

// Root or this process's effective user owns it, and no one else may write
// to it: whoever could would choose the code the server runs.
absl::Status CheckTrusted(const std::string& shown, const std::string& path, bool directory) {
  struct stat info;
  if (stat(path.c_str(), &info) != 0) return Refused(shown, std::strerror(errno));
  const char* what = directory ? "its directory " : "";
  if (directory ? !S_ISDIR(info.st_mode) : !S_ISREG(info.st_mode)) {
    return Refused(
        shown, absl::StrCat(what, path, " is not a ", directory ? "directory" : "regular file"));
  }
  if (info.st_uid != 0 && info.st_uid != geteuid()) {
    return Refused(shown,
                   absl::StrCat(what, path, " is owned by uid ", info.st_uid,
                                ", neither root nor this server's user (uid ", geteuid(), ")"));
  }
  if ((info.st_mode & (S_IWGRP | S_IWOTH)) != 0) {
    return Refused(shown,
                   absl::StrCat(what, path, " is writable by its group or others (mode ",
                                absl::StrFormat("%03o", info.st_mode & 0777), "): chmod go-w it"));
  }
  return absl::OkStatus();
}

}  // namespace

absl::StatusOr<std::shared_ptr<const PluginModelFamily>> LoadModelPlugin(const std::string& path) {
  const std::string real = RealPath(path);
  if (real.empty()) return Refused(path, std::strerror(errno));
  if (absl::Status trusted = CheckTrusted(path, Parent(real), /*directory=*/true); !trusted.ok()) {
    return trusted;
  }
  if (absl::Status trusted = CheckTrusted(path, real, /*directory=*/false); !trusted.ok()) {
    return trusted;
  }
  // RTLD_NOW: an undefined symbol is an error here, not a crash in the
  // middle of a plan. RTLD_LOCAL: the plug-in's symbols do not resolve
  // another plug-in's.
  void* handle = dlopen(real.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    const char* error = dlerror();
    return Refused(path, absl::StrCat("cannot be loaded: ", error == nullptr ? "?" : error));
  }
  std::shared_ptr<const void> library(handle, [](const void* h) { dlclose(const_cast<void*>(h)); });
  dlerror();
  void* entry = dlsym(handle, RBPLAN_MODEL_PLUGIN_ENTRY_POINT);
  if (entry == nullptr) {
    return Refused(path, absl::StrCat("exports no ", RBPLAN_MODEL_PLUGIN_ENTRY_POINT,
                                      "() (is RBPLAN_MODEL_PLUGIN(Family) in it?)"));
  }
  const auto get_table = reinterpret_cast<rbplan_model_plugin_entry>(entry);
  return PluginModelFamily::FromTable(get_table(), std::move(library), path);
}

absl::StatusOr<ModelPluginSet> ModelPluginSet::LoadDirectory(
    const std::string& directory, const std::set<std::string>& reserved) {
  const std::string real_directory = RealPath(directory);
  if (real_directory.empty()) {
    return absl::FailedPreconditionError(
        absl::StrCat("--model-plugin-dir ", directory, ": ", std::strerror(errno)));
  }
  DIR* listing = opendir(real_directory.c_str());
  if (listing == nullptr) {
    return absl::FailedPreconditionError(
        absl::StrCat("--model-plugin-dir ", directory, ": ", std::strerror(errno)));
  }
  std::vector<std::string> names;
  while (const dirent* entry = readdir(listing)) {
    const std::string name = entry->d_name;
    if (absl::EndsWith(name, ".so")) names.push_back(name);
  }
  closedir(listing);
  std::sort(names.begin(), names.end());

  ModelPluginSet set;
  std::set<std::string> loaded_files;
  for (const std::string& name : names) {
    const std::string path = absl::StrCat(directory, "/", name);
    const std::string real = RealPath(path);
    if (real.empty()) return Refused(path, std::strerror(errno));
    if (Parent(real) != real_directory) {
      return Refused(path, absl::StrCat("is a link to ", real, ", outside ", directory,
                                        " (plug-ins load from --model-plugin-dir only)"));
    }
    if (!loaded_files.insert(real).second) continue;  // a link to a file already loaded
    absl::StatusOr<std::shared_ptr<const PluginModelFamily>> family = LoadModelPlugin(path);
    if (!family.ok()) return family.status();
    const std::string& model = (*family)->name();
    if (reserved.count(model) != 0) {
      return Refused(path, absl::StrCat("its model name ", model,
                                        " is a model built into rbplan; rename the plug-in's"));
    }
    if (const auto taken = set.families_.find(model); taken != set.families_.end()) {
      return Refused(
          path, absl::StrCat("its model name ", model, " is taken by ", taken->second->origin()));
    }
    set.families_.emplace(model, *std::move(family));
  }
  return set;
}

std::shared_ptr<const PluginModelFamily> ModelPluginSet::Find(const std::string& name) const {
  const auto found = families_.find(name);
  return found == families_.end() ? nullptr : found->second;
}

std::vector<std::shared_ptr<const PluginModelFamily>> ModelPluginSet::families() const {
  std::vector<std::shared_ptr<const PluginModelFamily>> out;
  for (const auto& [name, family] : families_) out.push_back(family);
  return out;
}

}  // namespace rbplan::plugins
