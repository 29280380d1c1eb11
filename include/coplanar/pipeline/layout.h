#pragma once
// How `coplanar run` lays out its videos (`--layout`, issue 14): what pass 2
// encodes, and at which sizes. The overlay is drawn on the input frame at the
// input's size in every layout; the layouts differ in where the re-animation
// of the 3D legs goes and so in how many encodes pass 2 pays.
//   separate      overlay.mp4 at the input's size and animation.mp4 at
//                 AnimationOptions' size (default 640x360): two encoders, the
//                 second at a quarter of a 720p frame's pixels (the default:
//                 both files of docs/reference.md "Files").
//   side-by-side  overlay.mp4 alone: the overlay on the left, the animation
//                 on the right as tall as the input and half its width (one
//                 encoder, 1.5x the input's pixels).
//   overlay       overlay.mp4 alone: the animation as an inset in its free
//                 top-right corner (one encoder at the input's size).
// Without the animation (--no-animation) every layout writes the overlay
// alone at the input's size.
#include <opencv2/core.hpp>
#include <string>

#include "coplanar/render/animation.h"

namespace coplanar {

enum class VideoLayout { kSeparate, kSideBySide, kOverlay };

const char* ToString(VideoLayout layout);  // separate|side-by-side|overlay
// Throws InputError naming the value and the layouts.
VideoLayout VideoLayoutFromString(const std::string& name);

// The side-by-side panel's width, of the input's width: the walker's legs
// are taller than wide, and the half-width panel (640x720 at 720p) holds the
// figure, its trails and its text (measured on the synth walk at 20 deg).
constexpr double kSideBySidePanelWidthFrac = 0.5;
// The inset's width, of the input's width (the knee plot's is 0.30, at the
// bottom right; the text block at the top left is 0.34 wide at 720p).
constexpr double kInsetWidthFrac = 0.32;
// The inset's margin from the frame's edges, pixels at 720 rows (the knee
// plot's).
constexpr double kInsetMarginPx = 10.0;

// Pass 2's frames for one layout.
struct LayoutPlan {
  cv::Size overlay;    // overlay.mp4's frame size
  cv::Rect input;      // the input frame (cropped to even) in that frame
  cv::Rect panel;      // the animation drawn in that frame; empty = none
  cv::Size animation;  // animation.mp4's size; empty = no animation.mp4
  // The animation's options at its drawn size (the panel's or the file's).
  AnimationOptions animation_options;
  bool has_animation() const { return !panel.empty() || !animation.empty(); }
};

// For an input of `width` x `height` pixels (cropped to even: yuv420p) and
// the animation on or off.
LayoutPlan PlanLayout(VideoLayout layout, int width, int height,
                      const AnimationOptions& animation, bool with_animation);

}  // namespace coplanar
