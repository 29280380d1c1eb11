#pragma once
// Pass 2 of `coplanar run` (run.cc): decode the video again, draw the
// overlay and the animation in RunOptions::layout, encode (layout.h).
#include <functional>
#include <string>

#include "coplanar/analysis/exports.h"
#include "coplanar/pipeline/run.h"

namespace coplanar::internal {

// Stages a result file under its final name (listed in summary.json).
using StageFn = std::function<std::string(const std::string&)>;

// Writes overlay.mp4 (and animation.mp4 in the separate layout) through
// `stage`; adds the render timing and any frame-count warning to `result`.
void RenderPass(const RunOptions& options, const ExportResult& exported,
                const StageFn& stage, RunResult* result);

}  // namespace coplanar::internal
