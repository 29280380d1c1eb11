#include "coplanar/pipeline/layout.h"

#include <cmath>

#include "coplanar/core/error.h"

namespace coplanar {

const char* ToString(VideoLayout layout) {
  switch (layout) {
    case VideoLayout::kSeparate:
      return "separate";
    case VideoLayout::kSideBySide:
      return "side-by-side";
    case VideoLayout::kOverlay:
      return "overlay";
  }
  return "separate";
}

VideoLayout VideoLayoutFromString(const std::string& name) {
  for (VideoLayout l : {VideoLayout::kSeparate, VideoLayout::kSideBySide,
                        VideoLayout::kOverlay}) {
    if (name == ToString(l)) return l;
  }
  throw InputError("--layout: '" + name +
                   "' is not a layout (overlay|side-by-side|separate)");
}

namespace {

int Even(double v) { return 2 * static_cast<int>(std::lround(v / 2)); }

}  // namespace

LayoutPlan PlanLayout(VideoLayout layout, int width, int height,
                      const AnimationOptions& animation, bool with_animation) {
  LayoutPlan plan;
  const int w = width & ~1, h = height & ~1;
  plan.overlay = cv::Size(w, h);
  plan.input = cv::Rect(0, 0, w, h);
  plan.animation_options = animation;
  if (!with_animation) return plan;
  switch (layout) {
    case VideoLayout::kSeparate:
      plan.animation = cv::Size(animation.width, animation.height);
      break;
    case VideoLayout::kSideBySide: {
      const int pw = std::max(16, Even(kSideBySidePanelWidthFrac * w));
      plan.overlay = cv::Size(w + pw, h);
      plan.panel = cv::Rect(w, 0, pw, h);
      break;
    }
    case VideoLayout::kOverlay: {
      const double aspect =
          static_cast<double>(animation.height) / animation.width;
      const int pw = std::max(16, Even(kInsetWidthFrac * w));
      const int ph = std::max(16, Even(pw * aspect));
      const int margin =
          static_cast<int>(std::lround(kInsetMarginPx * h / 720.0));
      if (pw + margin <= w && ph + margin <= h) {
        plan.panel = cv::Rect(w - pw - margin, margin, pw, ph);
      }
      break;
    }
  }
  if (!plan.panel.empty()) {
    plan.animation_options.width = plan.panel.width;
    plan.animation_options.height = plan.panel.height;
  }
  return plan;
}

}  // namespace coplanar
