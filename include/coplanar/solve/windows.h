#pragma once
// "Virtual planes" (Pan & Ma section 4.2; docs/reference.md "Windows"): real
// gait is planar only over short stretches, so the frames are cut into windows,
// each with its own plane. A window starts with `min_frames` frames and
// grows by `step_frames` while its error (RMS reprojection, pixels) stays
// under `threshold_px` and it is shorter than `max_frames`; then a new
// window starts, sharing `overlap_frames` with the previous one;
// neighbours that fit together are merged (WindowOptions::merge_windows).
#include <functional>
#include <vector>

namespace coplanar {

struct WindowOptions {
  int min_frames = 15;  // frames a new window starts with (raised to
                        // what the model needs: Table 1), >= 2
  // Longest window, frames; 0 = unlimited. Each growth step refits the
  // whole window, so a window of n frames costs O(n^2 / step_frames): the
  // bound keeps the selection linear in the clip's length (a planar clip
  // was one window: 5 000 frames took 52 s). 150 frames is 5 s at 30 fps,
  // several strides: the whole-clip model lets the plane turn within and
  // across windows anyway.
  int max_frames = 150;
  int step_frames = 5;        // frames added per growth step, >= 1
  double threshold_px = 2.0;  // a window grows while its RMS marker
                              // reprojection error stays <= this, pixels
  int overlap_frames = 0;     // frames a window shares with the previous
                              // one, >= 0 and < min_frames
  int max_gap_frames = 15;    // more consecutive unusable frames than this
                              // (markers lost) end a window (auto mode)
  // Then neighbouring windows whose union, fitted afresh, stays under
  // threshold_px (and max_frames) are merged: a growth step can fail at a
  // local optimum of its search where a longer window fits again.
  bool merge_windows = true;
  // Throws InputError naming the bad field and value.
  void Check() const;
};

// A window over frames [first, last] (indices into the fitted frame list).
struct WindowSpan {
  int first = 0;
  int last = 0;
  double error_px = 0.0;  // the fit's error when the window was closed
  int num_frames() const { return last - first + 1; }
};

// Fits frames [first, last]; `grow_from` is -1 for a new window, else the
// `last` of the accepted fit this one extends (warm start). Returns the
// error in pixels (+inf when the fit failed).
using WindowFit = std::function<double(int first, int last, int grow_from)>;

// Cuts frames 0..num_frames-1 into windows; `min_frames` is the effective
// minimum (>= the model's need). A tail shorter than min_frames gets a window
// of the last min_frames frames (overlapping the previous one). Every frame
// is in at least one window when num_frames >= min_frames.
std::vector<WindowSpan> SegmentVirtualPlanes(int num_frames, int min_frames,
                                             const WindowOptions& options,
                                             const WindowFit& fit);

}  // namespace coplanar
