#ifndef RBPLAN_CLIENT_VIEWER_VIEWER_PAGE_H_
#define RBPLAN_CLIENT_VIEWER_VIEWER_PAGE_H_

// The episode viewer's page: one self-contained HTML file (inline CSS,
// JavaScript and SVG; nothing fetched from the network) with the document's
// JSON embedded, opened by any browser from disk. docs/VIEWER.md.

#include <string>

#include "absl/status/status.h"
#include "client/viewer/viewer_document.h"

namespace rbplan::viewer {

// The page for `document`: client/viewer/viewer.html (compiled in) with
// ViewerJson(document) in its data element.
std::string ViewerHtml(const ViewerDocument& document);

// Writes ViewerHtml(document) to `path` (replaced if it exists). Written to
// a temporary file beside it and renamed, so a reader never sees half a
// page. INVALID_ARGUMENT for an empty path, the OS error otherwise.
absl::Status WriteViewerHtml(const ViewerDocument& document, const std::string& path);

}  // namespace rbplan::viewer

#endif  // RBPLAN_CLIENT_VIEWER_VIEWER_PAGE_H_
