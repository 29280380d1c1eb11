#include "coplanar/solve/windows.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coplanar/core/error.h"

namespace coplanar {

namespace {
template <typename T>
[[noreturn]] void Bad(const std::string& field, const T& value,
                      const std::string& rule) {
  ThrowBadOption("WindowOptions." + field, value, rule);
}
}  // namespace

void WindowOptions::Check() const {
  if (min_frames < 2) Bad("min_frames", min_frames, "must be >= 2");
  if (max_frames < 0) Bad("max_frames", max_frames, "must be >= 0");
  if (max_frames > 0 && max_frames < min_frames) {
    Bad("max_frames", max_frames,
        "must be 0 (unlimited) or >= min_frames (" +
            std::to_string(min_frames) + ")");
  }
  if (step_frames < 1) Bad("step_frames", step_frames, "must be >= 1");
  if (!(threshold_px > 0.0)) Bad("threshold_px", threshold_px, "must be > 0");
  if (overlap_frames < 0 || overlap_frames >= min_frames) {
    Bad("overlap_frames", overlap_frames,
        "must be >= 0 and < min_frames (" + std::to_string(min_frames) + ")");
  }
  if (max_gap_frames < 0) Bad("max_gap_frames", max_gap_frames, "must be >= 0");
}

std::vector<WindowSpan> SegmentVirtualPlanes(int num_frames, int min_frames,
                                             const WindowOptions& options,
                                             const WindowFit& fit) {
  std::vector<WindowSpan> spans;
  if (num_frames <= 0) return spans;
  min_frames = std::max(min_frames, 1);
  const int max_frames = options.max_frames > 0
                             ? std::max(options.max_frames, min_frames)
                             : num_frames;
  const int overlap = std::min(options.overlap_frames, min_frames - 1);
  int start = 0;
  while (start < num_frames) {
    if (num_frames - start < min_frames) {
      // Short tail: the last min_frames frames (or all there are).
      const int first = std::max(0, num_frames - min_frames);
      spans.push_back({first, num_frames - 1, fit(first, num_frames - 1, -1)});
      break;
    }
    int last = start + min_frames - 1;
    double error = fit(start, last, -1);
    while (last < num_frames - 1 && last - start + 1 < max_frames) {
      const int next = std::min(
          {num_frames - 1, last + options.step_frames, start + max_frames - 1});
      const double e = fit(start, next, last);
      if (!(e <= options.threshold_px)) break;
      last = next;
      error = e;
    }
    spans.push_back({start, last, error});
    if (last >= num_frames - 1) break;
    start = std::max(start + 1, last + 1 - overlap);
  }
  if (!options.merge_windows) return spans;
  // A growth step can fail where a longer window fits again (a local
  // optimum of that step's search): neighbours whose union, fitted afresh,
  // stays under the threshold become one window.
  for (size_t i = 0; i + 1 < spans.size();) {
    const int first = spans[i].first, last = spans[i + 1].last;
    const double e =
        last - first + 1 <= max_frames ? fit(first, last, -1) : INFINITY;
    if (e <= options.threshold_px) {
      spans[i] = {first, last, e};
      spans.erase(spans.begin() + i + 1);
    } else {
      ++i;
    }
  }
  return spans;
}

}  // namespace coplanar
