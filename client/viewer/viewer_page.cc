#include "client/viewer/viewer_page.h"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace rbplan::viewer {

// Generated at build time from client/viewer/viewer.html (embed_file.cmake).
extern const char kViewerTemplate[];

namespace {
// The template's data element holds exactly this, which the JSON replaces.
constexpr absl::string_view kDataMarker = "/*RBPLAN_VIEWER_DATA*/";
}  // namespace

std::string ViewerHtml(const ViewerDocument& document) {
  const absl::string_view page(kViewerTemplate);
  const size_t at = page.find(kDataMarker);
  // The marker is in the compiled-in template; a build without it is a bug
  // caught by the viewer tests, and the page then shows no data rather than
  // breaking the caller.
  if (at == absl::string_view::npos) return std::string(page);
  return absl::StrCat(page.substr(0, at), ViewerJson(document),
                      page.substr(at + kDataMarker.size()));
}

absl::Status WriteViewerHtml(const ViewerDocument& document, const std::string& path) {
  if (path.empty()) return absl::InvalidArgumentError("html: the path is empty");
  const std::string html = ViewerHtml(document);
  const std::string temporary = absl::StrCat(path, ".tmp");
  std::FILE* file = std::fopen(temporary.c_str(), "wb");
  if (file == nullptr) {
    return absl::UnavailableError(
        absl::StrCat("html: cannot write ", temporary, ": ", std::strerror(errno)));
  }
  const bool written = std::fwrite(html.data(), 1, html.size(), file) == html.size();
  const bool closed = std::fclose(file) == 0;
  if (!written || !closed) {
    std::remove(temporary.c_str());
    return absl::UnavailableError(absl::StrCat("html: cannot write ", temporary));
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const std::string reason = std::strerror(errno);
    std::remove(temporary.c_str());
    return absl::UnavailableError(absl::StrCat("html: cannot rename to ", path, ": ", reason));
  }
  return absl::OkStatus();
}

}  // namespace rbplan::viewer
