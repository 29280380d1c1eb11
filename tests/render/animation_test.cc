#include "coplanar/render/animation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/error.h"
#include "io/io_test_util.h"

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
  EXPECT_EQ(img.cols, 640);
  const cv::Mat blank(img.size(), img.type(), img.at<cv::Vec3b>(0, 0));
  EXPECT_EQ(cv::norm(img, blank, cv::NORM_L1), 0.0);
}

TEST(AnimationOptions, OddSizeIsRejected) {
  AnimationOptions o;
  o.width = 641;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace coplanar
