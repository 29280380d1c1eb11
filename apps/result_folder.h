#pragma once
// What `coplanar report` and `coplanar animate` share: a finished result
// folder of `coplanar run`/`solve` read back, and a file written later into
// it listed in its manifest (so the next run may still replace the folder).
#include <string>

#include "coplanar/io/json.h"
#include "coplanar/render/animation.h"

namespace coplanar::cli {

// Throws InputError naming `dir` when it is not a folder.
void RequireResultFolder(const std::string& dir);

// DIR/summary.json parsed; null when absent or unreadable (an older or a
// hand-made folder still renders from its CSV files).
Json ReadResultSummary(const std::string& dir);

// The floor of summary.json's world frame (invalid when it has none).
WorldFloor FloorFromSummary(const Json& summary);

// Lists `path` in the manifest of `dir` when it was written inside `dir`.
void AddToFolderWhenInside(const std::string& dir, const std::string& path);

}  // namespace coplanar::cli
