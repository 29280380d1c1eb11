#include "coplanar/render/overlay.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "coplanar/core/error.h"
#include "io/io_test_util.h"

namespace coplanar {
namespace {

// Tracks made by projecting the hand-made walk: what tracking would give.
Tracks2D Project(const Trajectories3D& t, const Camera& camera) {
  Tracks2D tracks;
  tracks.fps = 30;
  tracks.image_width = camera.width;
  tracks.image_height = camera.height;
  for (int i = 0; i < t.num_frames(); ++i)
    tracks.AddFrame(t.frame[i], t.time_s[i]);
  for (const auto& j : t.joints) {
    MarkerTrack& m = tracks.AddMarker(j.leg, j.joint);
    for (int i = 0; i < t.num_frames(); ++i) {
      m.pixel[i] = camera.PixelFromCamera(j.camera[i]);
      m.status[i] = MarkerStatus::kDetected;
    }
  }
  return tracks;
}

struct Scene {
  Camera camera = Camera::FromFocal(1280, 720, 1000);
  Trajectories3D truth = testing::MakeWalk(60);
  Tracks2D tracks;
  AnglesResult angles;
  MarkerSet markers = MarkerSet::Default();
  Scene() {
    // Lift the walk so it sits in the middle of the image.
    for (auto& j : truth.joints) {
      for (auto& p : j.camera) p += Eigen::Vector3d(0, -0.4, 0);
    }
    tracks = Project(truth, camera);
    angles = ComputeAngles(truth);
  }
  cv::Scalar Colour(const std::string& leg) const {
    const LegMarkers* l = markers.FindLeg(leg);
    return cv::Scalar(l->paint_b, l->paint_g, l->paint_r);
  }
};

cv::Vec3b At(const cv::Mat& img, const Eigen::Vector2d& p) {
  return img.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())),
                           static_cast<int>(std::lround(p.x())));
}

bool Near(const cv::Vec3b& a, const cv::Scalar& b, int tol = 40) {
  for (int c = 0; c < 3; ++c) {
    if (std::abs(a[c] - static_cast<int>(b[c])) > tol) return false;
  }
  return true;
}

// Whether any pixel within `r` of `p` has colour `c`.
bool AnyNear(const cv::Mat& img, const Eigen::Vector2d& p, int r,
             const cv::Scalar& c) {
  for (int dy = -r; dy <= r; ++dy) {
    for (int dx = -r; dx <= r; ++dx) {
      const int x = static_cast<int>(std::lround(p.x())) + dx;
      const int y = static_cast<int>(std::lround(p.y())) + dy;
      if (x < 0 || y < 0 || x >= img.cols || y >= img.rows) continue;
      if (Near(img.at<cv::Vec3b>(y, x), c, 30)) return true;
    }
  }
  return false;
}

TEST(OverlayRenderer, DetectedMarkersAreFilledDiscsInTheLegColour) {
  Scene s;
  OverlayOptions options;
  options.draw_reprojection = false;  // keep the disc centres clean
  OverlayRenderer renderer(s.tracks, &s.truth, &s.angles, s.camera, s.markers,
                           options);
  cv::Mat img(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  ASSERT_TRUE(renderer.Draw(10, &img));
  for (const MarkerTrack& m : s.tracks.markers) {
    EXPECT_TRUE(Near(At(img, m.pixel[10]), s.Colour(m.leg)))
        << m.leg << " " << m.joint;
  }
}

TEST(OverlayRenderer, PredictedIsARingAndLostIsACrossAtTheModel) {
  Scene s;
  MarkerTrack* knee = s.tracks.Find("right", "knee");
  MarkerTrack* ankle = s.tracks.Find("left", "ankle");
  const int f = 20;
  knee->status[f] = MarkerStatus::kPredicted;
  const Eigen::Vector2d lost_at = ankle->pixel[f];
  ankle->status[f] = MarkerStatus::kLost;
  ankle->pixel[f] = Eigen::Vector2d::Constant(NAN);
  OverlayOptions options;
  options.draw_reprojection = false;
  options.draw_links = false;  // links pass through the knee's centre
  OverlayRenderer renderer(s.tracks, &s.truth, &s.angles, s.camera, s.markers,
                           options);
  cv::Mat img(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  ASSERT_TRUE(renderer.Draw(f, &img));
  if (const char* dump = std::getenv("COPLANAR_TEST_DUMP")) {
    cv::Mat full(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
    OverlayRenderer(s.tracks, &s.truth, &s.angles, s.camera, s.markers)
        .Draw(f, &full);
    cv::imwrite(dump, full);
  }
  // Ring: the centre keeps the background, the rim has the leg colour.
  EXPECT_FALSE(Near(At(img, knee->pixel[f]), s.Colour("right")));
  EXPECT_TRUE(AnyNear(img, knee->pixel[f], 8, s.Colour("right")));
  // Cross at the model's (here: the true) position: the centre is coloured.
  EXPECT_TRUE(AnyNear(img, lost_at, 1, s.Colour("left")));
}

TEST(OverlayRenderer, ReprojectionTextAndPlotChangeTheirRegions) {
  Scene s;
  OverlayRenderer renderer(s.tracks, &s.truth, &s.angles, s.camera, s.markers);
  const cv::Mat blank(720, 1280, CV_8UC3, cv::Scalar(128, 128, 128));
  cv::Mat early = blank.clone(), late = blank.clone();
  ASSERT_TRUE(renderer.Draw(5, &early));
  ASSERT_TRUE(renderer.Draw(55, &late));
  // Text panel top left and plot bottom right are drawn.
  const cv::Rect text(0, 0, 300, 60), plot(1280 - 380, 720 - 150, 370, 140);
  EXPECT_GT(cv::norm(early(text), blank(text), cv::NORM_L1), 1000.0);
  EXPECT_GT(cv::norm(early(plot), blank(plot), cv::NORM_L1), 1000.0);
  // The live plot grows: more of it differs later in the clip.
  cv::Mat d_early, d_late;
  cv::absdiff(early(plot), late(plot), d_early);
  EXPECT_GT(cv::norm(d_early, cv::NORM_L1), 1000.0);
  // Reprojected crosses sit on the disc centres in white.
  const Eigen::Vector2d p = s.tracks.Find("left", "knee")->pixel[5];
  EXPECT_TRUE(AnyNear(early, p, 1, cv::Scalar(255, 255, 255)));
}

TEST(OverlayRenderer, UnknownFrameIsLeftUntouched) {
  Scene s;
  OverlayRenderer renderer(s.tracks, nullptr, nullptr, s.camera, s.markers);
  cv::Mat img(720, 1280, CV_8UC3, cv::Scalar(10, 20, 30));
  const cv::Mat before = img.clone();
  EXPECT_FALSE(renderer.Draw(999, &img));
  EXPECT_EQ(cv::norm(img, before, cv::NORM_L1), 0.0);
  // Tracks only (no 3D yet): still draws the markers.
  EXPECT_TRUE(renderer.Draw(0, &img));
  EXPECT_GT(cv::norm(img, before, cv::NORM_L1), 0.0);
}

TEST(OverlayOptions, BadSizesAreRejected) {
  OverlayOptions o;
  o.plot_width_frac = 0;
  EXPECT_THROW(o.Check(), InputError);
  o = {};
  o.marker_radius_px = -1;
  EXPECT_THROW(o.Check(), InputError);
}

}  // namespace
}  // namespace coplanar
