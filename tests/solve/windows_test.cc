#include "coplanar/solve/windows.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "coplanar/core/error.h"

namespace coplanar {
namespace {

// A fake fit: the error is small unless the window contains both sides of
// a break (the motion leaves its plane there).
struct BreakFit {
  std::vector<int> breaks;  // first frame of each new plane
  int calls = 0;
  int warm_calls = 0;
  double operator()(int first, int last, int grow_from) {
    ++calls;
    if (grow_from >= 0) {
      ++warm_calls;
      EXPECT_GE(grow_from, first);
      EXPECT_LT(grow_from, last);
    }
    for (int b : breaks) {
      if (first < b && last >= b) return 10.0;
    }
    return 0.5;
  }
};

void ExpectCovered(const std::vector<WindowSpan>& spans, int frames) {
  ASSERT_FALSE(spans.empty());
  EXPECT_EQ(spans.front().first, 0);
  EXPECT_EQ(spans.back().last, frames - 1);
  for (size_t i = 1; i < spans.size(); ++i) {
    EXPECT_LE(spans[i].first, spans[i - 1].last + 1) << "gap before " << i;
    EXPECT_GT(spans[i].last, spans[i - 1].last);
  }
}

TEST(SegmentVirtualPlanes, GrowsWhileErrorStaysUnderThreshold) {
  WindowOptions options;
  options.min_frames = 10;
  options.step_frames = 5;
  options.max_frames = 0;
  BreakFit fit{{40, 75}};
  const auto spans = SegmentVirtualPlanes(
      100, 10, options, [&](int a, int b, int g) { return fit(a, b, g); });
  ExpectCovered(spans, 100);
  ASSERT_EQ(spans.size(), 3u);
  EXPECT_EQ(spans[0].first, 0);
  EXPECT_EQ(spans[0].last, 39);
  EXPECT_EQ(spans[1].first, 40);
  EXPECT_EQ(spans[1].last, 74);
  EXPECT_EQ(spans[2].first, 75);
  EXPECT_EQ(spans[2].last, 99);
  for (const WindowSpan& s : spans) EXPECT_LE(s.error_px, options.threshold_px);
  EXPECT_GT(fit.warm_calls, 0);
}

TEST(SegmentVirtualPlanes, RespectsMaxFramesAndOverlap) {
  WindowOptions options;
  options.min_frames = 10;
  options.step_frames = 7;
  options.max_frames = 25;
  options.overlap_frames = 3;
  BreakFit fit;
  const auto spans = SegmentVirtualPlanes(
      80, 10, options, [&](int a, int b, int g) { return fit(a, b, g); });
  ExpectCovered(spans, 80);
  for (size_t i = 0; i < spans.size(); ++i) {
    EXPECT_LE(spans[i].num_frames(), 25);
    if (i > 0 && spans[i].last != 79) {
      EXPECT_EQ(spans[i].first, spans[i - 1].last + 1 - 3);
    }
  }
  EXPECT_EQ(spans[0].num_frames(), 25);
}

TEST(SegmentVirtualPlanes, ShortTailGetsTheLastMinFrames) {
  WindowOptions options;
  options.min_frames = 10;
  options.step_frames = 5;
  options.max_frames = 0;
  BreakFit fit{{45}};
  const auto spans = SegmentVirtualPlanes(
      50, 10, options, [&](int a, int b, int g) { return fit(a, b, g); });
  ExpectCovered(spans, 50);
  ASSERT_EQ(spans.size(), 2u);
  EXPECT_EQ(spans[0].last, 44);
  EXPECT_EQ(spans[1].first, 40);  // 5 frames left: the last 10 instead
  EXPECT_EQ(spans[1].last, 49);
}

TEST(SegmentVirtualPlanes, FewerFramesThanMinimumGiveOneWindow) {
  WindowOptions options;
  BreakFit fit;
  const auto spans = SegmentVirtualPlanes(
      6, 10, options, [&](int a, int b, int g) { return fit(a, b, g); });
  ASSERT_EQ(spans.size(), 1u);
  EXPECT_EQ(spans[0].first, 0);
  EXPECT_EQ(spans[0].last, 5);
}

TEST(SegmentVirtualPlanes, FailedFitsDoNotGrowTheWindow) {
  WindowOptions options;
  options.min_frames = 4;
  options.max_frames = 0;
  options.merge_windows = false;  // fresh fits of any length succeed here
  const auto spans =
      SegmentVirtualPlanes(12, 4, options, [](int, int, int grow_from) {
        return grow_from < 0 ? 0.1 : std::numeric_limits<double>::infinity();
      });
  ASSERT_EQ(spans.size(), 3u);
  for (const WindowSpan& s : spans) EXPECT_EQ(s.num_frames(), 4);
}

// A growth step that fails (a local optimum of its warm-started search)
// where the longer window fits again afresh: the neighbours are merged,
// unless merging is off; a real break is never merged over.
TEST(SegmentVirtualPlanes, NeighboursThatFitTogetherAreMerged) {
  WindowOptions options;
  options.min_frames = 10;
  options.step_frames = 5;
  BreakFit breaks{{60}};
  auto fit = [&](int a, int b, int g) {
    if (g >= 0 && b == 14) return 10.0;  // the failed step
    return breaks(a, b, g);
  };
  const auto merged = SegmentVirtualPlanes(100, 10, options, fit);
  ExpectCovered(merged, 100);
  ASSERT_EQ(merged.size(), 2u);
  EXPECT_EQ(merged[0].last, 59);
  EXPECT_EQ(merged[1].first, 60);
  for (const WindowSpan& s : merged)
    EXPECT_LE(s.error_px, options.threshold_px);
  options.merge_windows = false;
  const auto split = SegmentVirtualPlanes(100, 10, options, fit);
  ExpectCovered(split, 100);
  ASSERT_EQ(split.size(), 3u);
  EXPECT_EQ(split[0].last, 9);
  EXPECT_EQ(split[1].first, 10);
  EXPECT_EQ(split[1].last, 59);
}

TEST(WindowOptions, CheckNamesTheBadFieldAndValue) {
  WindowOptions o;
  o.overlap_frames = 15;  // = min_frames
  try {
    o.Check();
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlap_frames = 15"),
              std::string::npos);
  }
  o = WindowOptions();
  o.threshold_px = 0;
  EXPECT_THROW(o.Check(), InputError);
  o = WindowOptions();
  o.max_frames = 5;
  EXPECT_THROW(o.Check(), InputError);
  EXPECT_NO_THROW(WindowOptions().Check());
}

// The selection's cost is linear in the clip's length: every frame a fit
// sees counts (a fit costs time proportional to its frames), and a
// perfectly planar clip (one plane fits everything, the worst case) of
// 20 000 frames costs no more frames per clip frame than one of 2 000.
TEST(SegmentVirtualPlanes, CostIsLinearInTheClipsLength) {
  auto fitted_frames_per_frame = [](int frames) {
    WindowOptions options;  // defaults: max_frames bounds a window
    long long fitted = 0;
    const auto spans = SegmentVirtualPlanes(frames, options.min_frames, options,
                                            [&](int a, int b, int) {
                                              fitted += b - a + 1;
                                              return 0.0;
                                            });
    ExpectCovered(spans, frames);
    return double(fitted) / frames;
  };
  const double short_clip = fitted_frames_per_frame(2000);
  const double long_clip = fitted_frames_per_frame(20000);
  EXPECT_LE(long_clip, 1.05 * short_clip);
  EXPECT_LT(long_clip, 30.0);  // 150-frame windows grown 5 frames a step
}

}  // namespace
}  // namespace coplanar
