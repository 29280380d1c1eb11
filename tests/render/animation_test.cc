#include "coplanar/render/animation.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "coplanar/core/error.h"
#include "coplanar/video/video_reader.h"
#include "io/io_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {

int CountColour(const cv::Mat& img, const cv::Scalar& c, int tol = 30) {
  int n = 0;
  for (int y = 0; y < img.rows; ++y) {
    for (int x = 0; x < img.cols; ++x) {
      const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
      bool near = true;
      for (int k = 0; k < 3; ++k) near = near && std::abs(p[k] - c[k]) <= tol;
      n += near;
    }
  }
  return n;
}

TEST(AnimationRenderer, DrawsEachLegInItsColourAndFollowsTheWalker) {
  const Trajectories3D t = testing::MakeWalk(60);
  const MarkerSet markers = MarkerSet::Default();
  AnimationOptions options;
  AnimationRenderer renderer(t, markers, options);
  for (int row : {0, 30, 59}) {
    const cv::Mat img = renderer.Render(row);
    ASSERT_EQ(img.cols, options.width);
    ASSERT_EQ(img.rows, options.height);
    for (const LegMarkers& leg : markers.legs) {
      EXPECT_GT(
          CountColour(img, cv::Scalar(leg.paint_b, leg.paint_g, leg.paint_r)),
          50)
          << leg.name << " row " << row;
    }
    // Every joint of the frame is inside the image (the view follows).
    for (const JointTrajectory& j : t.joints) {
      const Eigen::Vector2d p = renderer.Project(j.camera[row], row);
      EXPECT_GT(p.x(), 0);
      EXPECT_LT(p.x(), options.width);
      EXPECT_GT(p.y(), 0);
      EXPECT_LT(p.y(), options.height);
    }
  }
}

TEST(AnimationRenderer, ViewpointChangesThePicture) {
  const Trajectories3D t = testing::MakeWalk(20);
  AnimationOptions front, side;
  side.azimuth_deg = 90;
  const MarkerSet markers = MarkerSet::Default();
  const cv::Mat a = AnimationRenderer(t, markers, front).Render(10);
  const cv::Mat b = AnimationRenderer(t, markers, side).Render(10);
  EXPECT_GT(cv::norm(a, b, cv::NORM_L1), 1000.0);
}

TEST(AnimationRenderer, NoPointsGiveABlankFrame) {
  Trajectories3D t = testing::MakeWalk(5);
  for (auto& j : t.joints) {
    for (auto& p : j.camera) p = Eigen::Vector3d::Constant(NAN);
  }
  AnimationRenderer renderer(t, MarkerSet::Default());
  const cv::Mat img = renderer.Render(2);
  EXPECT_EQ(img.cols, AnimationOptions().width);
  const cv::Mat blank(img.size(), img.type(), img.at<cv::Vec3b>(0, 0));
  EXPECT_EQ(cv::norm(img, blank, cv::NORM_L1), 0.0);
}

TEST(AnimationRenderer, RenderIntoAPanelDrawsTheSamePicture) {
  const Trajectories3D t = testing::MakeWalk(30);
  AnimationRenderer renderer(t, MarkerSet::Default());
  const AnimationOptions o;
  // A panel of a larger frame (`run --layout side-by-side|overlay`): the
  // picture inside, the rest of the frame untouched.
  cv::Mat frame(o.height + 20, o.width + 40, CV_8UC3, cv::Scalar(1, 2, 3));
  const cv::Rect panel(30, 10, o.width, o.height);
  cv::Mat roi = frame(panel);
  renderer.RenderInto(15, &roi);
  EXPECT_EQ(cv::norm(frame(panel), renderer.Render(15), cv::NORM_INF), 0.0);
  cv::Mat outside = frame.clone();
  outside(panel).setTo(cv::Scalar(1, 2, 3));
  EXPECT_EQ(
      cv::norm(outside, cv::Mat(frame.size(), CV_8UC3, cv::Scalar(1, 2, 3)),
               cv::NORM_INF),
      0.0);
  cv::Mat small(o.height / 2, o.width / 2, CV_8UC3);
  EXPECT_THROW(renderer.RenderInto(15, &small), std::invalid_argument);
}

TEST(AnimationRenderer, DefaultIs360pAndTheLegsFillTheFrame) {
  const Trajectories3D t = testing::MakeWalk(60);
  AnimationOptions options;
  EXPECT_EQ(options.width, 640);
  EXPECT_EQ(options.height, 360);
  AnimationRenderer renderer(t, MarkerSet::Default(), options);
  // Over the clip the joints span most of the picture's height.
  double lo = 1e9, hi = -1e9;
  for (int row = 0; row < t.num_frames(); ++row) {
    for (const JointTrajectory& j : t.joints) {
      const Eigen::Vector2d p = renderer.Project(j.camera[row], row);
      lo = std::min(lo, p.y());
      hi = std::max(hi, p.y());
    }
  }
  EXPECT_GT(hi - lo, 0.6 * options.height);
  EXPECT_LT(hi - lo, options.height);
}

TEST(AnimationRenderer, ScaleBarIsARoundLengthOfTheUnitDrawnToScale) {
  Trajectories3D t = testing::MakeWalk(30);
  AnimationOptions options;
  options.azimuth_deg = 0;  // the view's x is the camera's x
  options.elevation_deg = 0;
  const AnimationRenderer metres(t, MarkerSet::Default(), options);
  const ScaleBar& bar = metres.scale_bar();
  EXPECT_GT(bar.pixels, options.width / 15.0);
  EXPECT_LE(bar.pixels, options.width / 6.0 + 1e-9);
  const Eigen::Vector3d p = t.joints[0].camera[10];
  const double px = (metres.Project(p + Eigen::Vector3d(bar.length, 0, 0), 10) -
                     metres.Project(p, 10))
                        .norm();
  EXPECT_NEAR(px, bar.pixels, 1e-6);
  EXPECT_TRUE(bar.label.find(" m") != std::string::npos ||
              bar.label.find(" cm") != std::string::npos)
      << bar.label;
  t.unit = "thigh";
  const AnimationRenderer thighs(t, MarkerSet::Default(), options);
  EXPECT_NE(thighs.scale_bar().label.find("thigh"), std::string::npos);
}

TEST(AnimationRenderer, WorldFloorSetsTheVertical) {
  const Trajectories3D t = testing::MakeWalk(20);
  WorldFloor floor;
  floor.origin = Eigen::Vector3d(0, 0.9, 3);
  floor.up = Eigen::Vector3d(0, -1, -0.2).normalized();  // camera pitched
  const AnimationRenderer with(t, MarkerSet::Default(), {}, floor);
  EXPECT_NEAR(with.up().dot(floor.up), 1.0, 1e-12);
  const AnimationRenderer without(t, MarkerSet::Default());
  EXPECT_NEAR(without.up().y(), -1.0, 1e-12);
  EXPECT_GT(cv::norm(with.Render(10), without.Render(10), cv::NORM_L1), 1000);
}

TEST(AnimateCommand, RerendersAResultFolderFrameForFrame) {
  testing::TempDir dir("animate");
  const Trajectories3D t = testing::MakeWalk(24);
  WriteTrajectoriesCsv(dir / "trajectories.csv", t);
  MarkerSet::Default().Save(dir / "markers.yml");
  testing::WriteText(dir / "summary.json",
                     "{\"input\": {\"fps\": 24}, \"units\": \"m\"}\n");
  const std::string out = dir / "side.mp4";
  const testing::CommandResult r = testing::RunCoplanar(
      "animate " + dir.str() + " --view-azimuth 90 --view-elevation 10 --out " +
      out + " --width 640 --height 360");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  VideoReader reader(out);
  EXPECT_EQ(reader.width(), 640);
  EXPECT_EQ(reader.height(), 360);
  EXPECT_NEAR(reader.fps(), 24, 1e-6);
  VideoFrame frame;
  int frames = 0;
  while (reader.Read(&frame)) ++frames;
  EXPECT_EQ(frames, 24);
  const testing::CommandResult bad =
      testing::RunCoplanar("animate " + (dir / "absent"));
  EXPECT_EQ(bad.exit_code, 2) << bad.output;
}

TEST(AnimateCommand, DrawsTheFloorOfTheRunsWorldFrame) {
  // summary.json's world frame of a camera pitched down by 20 degrees: the
  // re-render stands the legs on that floor, as `coplanar run` draws them.
  testing::TempDir dir("animate-floor");
  const Trajectories3D t = testing::MakeWalk(12);
  WriteTrajectoriesCsv(dir / "trajectories.csv", t);
  MarkerSet::Default().Save(dir / "markers.yml");
  const double c = std::cos(20 * M_PI / 180), s = std::sin(20 * M_PI / 180);
  Eigen::Matrix3d rotation;  // world = rotation * camera + translation
  rotation << 1, 0, 0, 0, -c, s, 0, -s, -c;
  const Eigen::Vector3d translation(0, 0.9, 3);
  testing::WriteText(
      dir / "summary.json",
      "{\"input\": {\"fps\": 12}, \"units\": \"m\", \"world_frame\": "
      "{\"valid\": true, \"world_from_camera\": [[1, 0, 0], [0, " +
          std::to_string(-c) + ", " + std::to_string(s) + "], [0, " +
          std::to_string(-s) + ", " + std::to_string(-c) +
          "]], \"translation\": [0, 0.9, 3]}}\n");
  const std::string out = dir / "floor.mp4";
  const testing::CommandResult r = testing::RunCoplanar(
      "animate " + dir.str() + " --out " + out + " --crf 0");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  VideoReader reader(out);
  VideoFrame frame;
  ASSERT_TRUE(reader.Read(&frame));
  const cv::Mat with =
      AnimationRenderer(t, MarkerSet::Default(), {},
                        WorldFloor::FromWorldFrame(rotation, translation))
          .Render(0);
  const cv::Mat without = AnimationRenderer(t, MarkerSet::Default()).Render(0);
  // 8x8 blocks whose mean luma differs by more than the colour
  // conversion's rounding (yuv420p halves the colour resolution of the thin
  // coloured lines).
  auto differing = [](const cv::Mat& a, const cv::Mat& b) {
    cv::Mat ga, gb, diff;
    cv::cvtColor(a, ga, cv::COLOR_BGR2GRAY);
    cv::cvtColor(b, gb, cv::COLOR_BGR2GRAY);
    cv::resize(ga, ga, cv::Size(), 0.125, 0.125, cv::INTER_AREA);
    cv::resize(gb, gb, cv::Size(), 0.125, 0.125, cv::INTER_AREA);
    cv::absdiff(ga, gb, diff);
    return cv::countNonZero(diff > 12);
  };
  const int to_with = differing(frame.bgr, with);
  const int to_without = differing(frame.bgr, without);
  EXPECT_LT(to_with * 5, to_without) << to_with << " vs " << to_without;
}

TEST(AnimationOptions, OddSizeIsRejected) {
  AnimationOptions o;
  o.width = 641;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace coplanar
