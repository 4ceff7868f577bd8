#ifndef RBPLAN_WIRE_FIELD_PATH_H_
#define RBPLAN_WIRE_FIELD_PATH_H_

#include <cmath>
#include <string>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace rbplan::server {

// Builds "session_config.filter.particles"-style paths and errors under them:
// every refusal of a config names the proto field it is about.
class FieldPath {
 public:
  explicit FieldPath(std::string path) : path_(std::move(path)) {}
  FieldPath operator/(absl::string_view child) const {
    return FieldPath(absl::StrCat(path_, ".", child));
  }
  const std::string& str() const { return path_; }
  absl::Status Invalid(absl::string_view reason) const {
    return absl::InvalidArgumentError(absl::StrCat(path_, ": ", reason));
  }

 private:
  std::string path_;
};

inline absl::Status RequireFinite(double value, const FieldPath& path) {
  if (!std::isfinite(value)) return path.Invalid(absl::StrCat("must be finite, got ", value));
  return absl::OkStatus();
}

}  // namespace rbplan::server

#endif  // RBPLAN_WIRE_FIELD_PATH_H_
