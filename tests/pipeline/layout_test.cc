// `coplanar run --layout`: what each layout of pass 2's videos writes
// (files, frame sizes, where the animation goes) and its plan's sizes.
#include "coplanar/pipeline/layout.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/core.hpp>

#include "coplanar/core/error.h"
#include "coplanar/io/json.h"
#include "coplanar/video/video_reader.h"
#include "pipeline/pipeline_test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

TEST(PlanLayout, SeparateKeepsTheInputsSizeAndWritesTheAnimationFile) {
  const AnimationOptions a;
  const LayoutPlan p =
      PlanLayout(VideoLayout::kSeparate, 1280, 720, a, /*with_animation=*/true);
  EXPECT_EQ(p.overlay, cv::Size(1280, 720));
  EXPECT_EQ(p.input, cv::Rect(0, 0, 1280, 720));
  EXPECT_TRUE(p.panel.empty());
  EXPECT_EQ(p.animation, cv::Size(a.width, a.height));
  EXPECT_EQ(p.animation_options.width, a.width);
  EXPECT_TRUE(p.has_animation());
}

TEST(PlanLayout, SideBySidePutsAHalfWidthPanelRightOfTheInput) {
  const LayoutPlan p =
      PlanLayout(VideoLayout::kSideBySide, 1281, 721, AnimationOptions(), true);
  // An odd input is cropped to even (yuv420p), the panel beside it.
  EXPECT_EQ(p.input, cv::Rect(0, 0, 1280, 720));
  EXPECT_EQ(p.overlay, cv::Size(1920, 720));
  EXPECT_EQ(p.panel, cv::Rect(1280, 0, 640, 720));
  EXPECT_TRUE(p.animation.empty());
  EXPECT_EQ(p.animation_options.width, 640);
  EXPECT_EQ(p.animation_options.height, 720);
}

TEST(PlanLayout, OverlayInsetsThePanelInTheTopRightCorner) {
  const LayoutPlan p =
      PlanLayout(VideoLayout::kOverlay, 1920, 1080, AnimationOptions(), true);
  EXPECT_EQ(p.overlay, cv::Size(1920, 1080));
  EXPECT_TRUE(p.animation.empty());
  ASSERT_FALSE(p.panel.empty());
  EXPECT_EQ(p.panel.width % 2, 0);
  EXPECT_EQ(p.panel.height % 2, 0);
  EXPECT_NEAR(p.panel.width, kInsetWidthFrac * 1920, 2);
  // The animation's aspect (16:9 by default), inside the frame, top right.
  EXPECT_NEAR(p.panel.height, p.panel.width * 9.0 / 16, 2);
  EXPECT_GT(p.panel.x, 1920 / 2);
  EXPECT_LT(p.panel.y, 1080 / 10);
  EXPECT_EQ(p.panel & cv::Rect(0, 0, 1920, 1080), p.panel);
  EXPECT_EQ(p.animation_options.width, p.panel.width);
}

TEST(PlanLayout, WithoutTheAnimationEveryLayoutIsTheOverlayAlone) {
  for (VideoLayout l : {VideoLayout::kSeparate, VideoLayout::kSideBySide,
                        VideoLayout::kOverlay}) {
    const LayoutPlan p = PlanLayout(l, 640, 360, AnimationOptions(), false);
    EXPECT_EQ(p.overlay, cv::Size(640, 360)) << ToString(l);
    EXPECT_FALSE(p.has_animation()) << ToString(l);
  }
}

TEST(VideoLayout, NamesRoundTripAndABadOneIsRefusedWithTheList) {
  for (VideoLayout l : {VideoLayout::kSeparate, VideoLayout::kSideBySide,
                        VideoLayout::kOverlay}) {
    EXPECT_EQ(VideoLayoutFromString(ToString(l)), l);
  }
  try {
    VideoLayoutFromString("inset");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("overlay|side-by-side|separate"),
              std::string::npos)
        << e.what();
  }
}

// The run_test.cc clip: 45 frames, 640x360.
const testing::Clip& SmallClip() {
  SynthOptions o = testing::DefaultScenario(20, 45);
  o.width = 640;
  o.height = 360;
  return testing::MakeClip("small-20", o);
}

struct Video {
  cv::Size size;
  long frames = 0;
  cv::Mat middle;  // the middle frame, BGR
};

Video ReadVideo(const fs::path& path) {
  VideoReader reader(path.string());
  Video v;
  v.size = cv::Size(reader.width(), reader.height());
  std::vector<cv::Mat> frames;
  VideoFrame frame;
  while (reader.Read(&frame)) frames.push_back(frame.bgr.clone());
  v.frames = static_cast<long>(frames.size());
  if (!frames.empty()) v.middle = frames[frames.size() / 2];
  return v;
}

// Runs the small clip with `flags`; returns the output folder's path.
fs::path RunWith(const testing::TempDir& out, const std::string& flags) {
  const testing::Clip& clip = SmallClip();
  const auto r = testing::RunCoplanar(
      "run " + clip.video() + " --camera " + clip.camera() + " --markers " +
      clip.markers() + " --out " + out.str() + " --quiet --no-report " + flags);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return fs::path(out.str());
}

std::string LayoutInSummary(const fs::path& dir) {
  const Json s =
      Json::Parse(testing::ReadText((dir / "summary.json").string()));
  const Json* layout = s.Get("layout");
  return layout ? layout->string() : "";
}

// The animation's empty background (AnimationRenderer's blank frame), BGR.
const cv::Scalar kAnimationBackground(40, 36, 32);
// A panel of mostly background and grid lies within this of its colour
// (mean per channel, 0..255); the synth clip's wall and floor are lighter
// by more than 60.
constexpr double kPanelMeanTolerance = 30.0;

double MeanDistance(const cv::Mat& img, const cv::Scalar& colour) {
  const cv::Scalar m = cv::mean(img);
  double d = 0;
  for (int k = 0; k < 3; ++k) d = std::max(d, std::abs(m[k] - colour[k]));
  return d;
}

TEST(RunLayout, EachLayoutWritesWhatItSays) {
  testing::TempDir separate_out("layout-separate"), side_out("layout-side"),
      inset_out("layout-inset");
  const fs::path separate = RunWith(separate_out, "");  // the default
  const fs::path side = RunWith(side_out, "--layout side-by-side");
  const fs::path inset = RunWith(inset_out, "--layout overlay");

  // separate: overlay.mp4 at the input's size, animation.mp4 at its own.
  const Video s_overlay = ReadVideo(separate / "overlay.mp4");
  ASSERT_TRUE(fs::exists(separate / "animation.mp4"));
  const Video s_anim = ReadVideo(separate / "animation.mp4");
  EXPECT_EQ(s_overlay.size, cv::Size(640, 360));
  EXPECT_EQ(s_overlay.frames, 45);
  EXPECT_EQ(s_anim.size,
            cv::Size(AnimationOptions().width, AnimationOptions().height));
  EXPECT_EQ(s_anim.frames, 45);
  EXPECT_EQ(LayoutInSummary(separate), "separate");

  // side-by-side: one video, the overlay on the left (the same picture,
  // within the encoder's noise), the animation's panel on the right.
  EXPECT_FALSE(fs::exists(side / "animation.mp4"));
  const Video sbs = ReadVideo(side / "overlay.mp4");
  EXPECT_EQ(sbs.size, cv::Size(960, 360));
  EXPECT_EQ(sbs.frames, 45);
  ASSERT_FALSE(sbs.middle.empty());
  EXPECT_GT(cv::PSNR(sbs.middle(cv::Rect(0, 0, 640, 360)), s_overlay.middle),
            35.0);
  EXPECT_LT(MeanDistance(sbs.middle(cv::Rect(640, 0, 320, 360)),
                         kAnimationBackground),
            kPanelMeanTolerance);
  EXPECT_EQ(LayoutInSummary(side), "side-by-side");

  // overlay: one video at the input's size, the animation inset where the
  // separate layout shows the input.
  EXPECT_FALSE(fs::exists(inset / "animation.mp4"));
  const Video ov = ReadVideo(inset / "overlay.mp4");
  EXPECT_EQ(ov.size, cv::Size(640, 360));
  EXPECT_EQ(ov.frames, 45);
  const cv::Rect panel =
      PlanLayout(VideoLayout::kOverlay, 640, 360, AnimationOptions(), true)
          .panel;
  ASSERT_FALSE(ov.middle.empty());
  EXPECT_LT(MeanDistance(ov.middle(panel), kAnimationBackground),
            kPanelMeanTolerance);
  EXPECT_GT(MeanDistance(s_overlay.middle(panel), kAnimationBackground),
            2 * kPanelMeanTolerance);
  // Outside the inset: the same overlay.
  EXPECT_GT(cv::PSNR(ov.middle(cv::Rect(0, 0, 320, 360)),
                     s_overlay.middle(cv::Rect(0, 0, 320, 360))),
            35.0);
  EXPECT_EQ(LayoutInSummary(inset), "overlay");
}

TEST(RunLayout, WithoutTheAnimationTheOverlayIsTheInputsSize) {
  testing::TempDir out("layout-noanim");
  const fs::path dir = RunWith(out, "--layout side-by-side --no-animation");
  EXPECT_FALSE(fs::exists(dir / "animation.mp4"));
  EXPECT_EQ(ReadVideo(dir / "overlay.mp4").size, cv::Size(640, 360));
}

TEST(RunLayout, UnknownLayoutExitsTwoNamingTheLayouts) {
  const testing::Clip& clip = SmallClip();
  testing::TempDir out("layout-bad");
  const auto r = testing::RunCoplanar("run " + clip.video() + " --camera " +
                                      clip.camera() + " --out " + out.str() +
                                      "/x --layout inset");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("--layout: 'inset' is not a layout"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out / "x"));
}

}  // namespace
}  // namespace coplanar
