#include "coplanar/synth/synth.h"

#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>

#include "coplanar/core/error.h"
#include "coplanar/video/video_reader.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kExactTol = 1e-9;        // metres / pixels, exact geometry
constexpr double kPlanarTolM = 1e-9;      // planar gait: points on one plane
constexpr double kNonPlanarMinM = 0.005;  // non-planar gait leaves the plane

// Largest distance of a leg's waist/knee/ankle points from their best plane.
double PlaneResidual(const Trajectories3D& t, const std::string& leg) {
  std::vector<Eigen::Vector3d> pts;
  for (const char* joint : {"waist", "knee", "ankle"}) {
    for (const auto& p : t.Find(leg, joint)->camera) pts.push_back(p);
  }
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& p : pts) mean += p;
  mean /= pts.size();
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const auto& p : pts) cov += (p - mean) * (p - mean).transpose();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  const Eigen::Vector3d n = eig.eigenvectors().col(0);
  double worst = 0;
  for (const auto& p : pts)
    worst = std::max(worst, std::abs((p - mean).dot(n)));
  return worst;
}

int CountVisible(const SynthTruth& t, const std::string& leg,
                 const std::string& joint) {
  for (size_t m = 0; m < t.truth2d.markers.size(); ++m) {
    const MarkerTrack& track = t.truth2d.markers[m];
    if (track.leg != leg || track.joint != joint) continue;
    int n = 0;
    for (int f = 0; f < t.truth2d.num_frames(); ++f) n += t.Visible(m, f);
    return n;
  }
  return -1;
}

TEST(GenerateTruth, DefaultHasSixMarkersFramesAndExactLinkLengths) {
  SynthOptions options;
  const SynthTruth t = GenerateTruth(options);
  EXPECT_EQ(t.truth2d.num_frames(), options.NumFrames());
  EXPECT_EQ(t.truth.num_frames(), options.NumFrames());
  ASSERT_EQ(t.truth2d.markers.size(), 6u);
  EXPECT_EQ(t.truth.unit, "m");
  EXPECT_NEAR(t.thigh_length_m, 0.44, kExactTol);
  EXPECT_NEAR(t.shank_length_m, 0.43, kExactTol);
  for (const char* leg : {"right", "left"}) {
    const auto* hip = t.truth.Find(leg, "waist");
    const auto* knee = t.truth.Find(leg, "knee");
    ASSERT_TRUE(hip && knee);
    for (int f = 0; f < t.truth.num_frames(); ++f) {
      EXPECT_NEAR((knee->camera[f] - hip->camera[f]).norm(), 0.44, kExactTol);
    }
  }
  EXPECT_NEAR(t.truth2d.time_s[30], 1.0, kExactTol);
  EXPECT_EQ(t.camera.width, 1280);
  EXPECT_EQ(t.camera.height, 720);
}

TEST(GenerateTruth, ThighLengthIsAnOption) {
  SynthOptions options;
  options.thigh_length_m = 0.5;
  const SynthTruth t = GenerateTruth(options);
  EXPECT_NEAR(t.thigh_length_m, 0.5, kExactTol);
}

TEST(GenerateTruth, Truth2dIsTheDistortedProjectionOfTruth3d) {
  SynthOptions options;
  options.distortion = {-0.12, 0.02, 0.001, -0.001, 0};
  const SynthTruth t = GenerateTruth(options);
  for (size_t m = 0; m < t.truth2d.markers.size(); ++m) {
    for (int f = 0; f < t.truth2d.num_frames(); f += 7) {
      const Eigen::Vector2d p =
          t.camera.PixelFromCamera(t.truth.joints[m].camera[f]);
      EXPECT_NEAR((p - t.truth2d.markers[m].pixel[f]).norm(), 0.0, kExactTol);
      EXPECT_TRUE(t.truth2d.markers[m].pixel[f].allFinite());  // hidden too
    }
  }
}

TEST(GenerateTruth, PlanarGaitKeepsEachLegInOnePlane) {
  SynthOptions options;
  options.walk_direction_deg = 20;
  const SynthTruth t = GenerateTruth(options);
  EXPECT_LT(PlaneResidual(t.truth, "right"), kPlanarTolM);
  EXPECT_LT(PlaneResidual(t.truth, "left"), kPlanarTolM);
}

TEST(GenerateTruth, PelvisRotationObliquityAndAdductionLeaveThePlane) {
  SynthOptions options;
  options.gait.pelvis_rotation_deg = 5;
  options.gait.pelvis_obliquity_deg = 3;
  options.gait.hip_adduction_deg = 3;
  const SynthTruth t = GenerateTruth(options);
  EXPECT_GT(PlaneResidual(t.truth, "right"), kNonPlanarMinM);
  EXPECT_NEAR(t.thigh_length_m, 0.44, kExactTol);  // still rigid
}

TEST(GenerateTruth, SideViewHidesTheFarLegAtTimesAndTruthSaysSo) {
  SynthOptions options;  // walking left to right: right leg is near
  const SynthTruth t = GenerateTruth(options);
  const int n = t.truth2d.num_frames();
  // Near leg: visible nearly always; far knee and ankle: hidden at times.
  EXPECT_GT(CountVisible(t, "right", "knee"), n * 9 / 10);
  for (const char* joint : {"knee", "ankle"}) {
    const int v = CountVisible(t, "left", joint);
    EXPECT_LT(v, n) << joint;
    EXPECT_GT(v, n / 2) << joint;
  }
  // Hidden <=> kLost in 2D and kModel in 3D; discs covered by
  // kHiddenCoverFraction or more count as hidden.
  for (size_t m = 0; m < t.truth2d.markers.size(); ++m) {
    for (int f = 0; f < n; ++f) {
      const bool visible = t.Visible(m, f);
      EXPECT_EQ(t.truth.joints[m].source[f],
                visible ? PointSource::kMeasured : PointSource::kModel);
      if (visible) {
        EXPECT_GT(t.visible_fraction[m][f], 1.0 - kHiddenCoverFraction);
      }
    }
  }
}

TEST(GenerateTruth, WalkingRightToLeftMakesTheLeftLegNear) {
  SynthOptions options;
  options.walk_direction_deg = 180;
  const SynthTruth t = GenerateTruth(options);
  const int n = t.truth2d.num_frames();
  EXPECT_GT(CountVisible(t, "left", "knee"), n * 9 / 10);
  EXPECT_LT(CountVisible(t, "right", "knee"), n);
  EXPECT_LT(t.truth.Find("left", "waist")->camera[0].z(),
            t.truth.Find("right", "waist")->camera[0].z());
}

TEST(GenerateTruth, WholeLegsStayInViewForMostOfTheDefaultClip) {
  const SynthTruth t = GenerateTruth(SynthOptions());
  const int n = t.truth2d.num_frames();
  int inside = 0;
  for (int f = 0; f < n; ++f) {
    bool all = true;
    for (const MarkerTrack& m : t.truth2d.markers) {
      const Eigen::Vector2d p = m.pixel[f];
      all = all && p.x() > 0 && p.x() < 1279 && p.y() > 0 && p.y() < 719;
    }
    inside += all;
  }
  EXPECT_GT(inside, n * 8 / 10);
}

TEST(SynthOptions, CheckNamesTheBadField) {
  SynthOptions options;
  options.width = 641;
  try {
    options.Check();
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("width"), std::string::npos)
        << e.what();
  }
  SynthOptions o2;
  o2.clutter = "poster,unicorn";
  EXPECT_THROW(o2.Check(), InputError);
  SynthOptions o3;
  o3.gait.cadence_steps_per_min = -1;
  EXPECT_THROW(o3.Check(), InputError);
  SynthOptions o4;
  o4.fps = 0;
  EXPECT_THROW(GenerateTruth(o4), InputError);
}

TEST(RenderFrame, SameSeedSameFrameInAnyOrderAndOtherSeedDiffers) {
  SynthOptions options;
  options.clutter = "all";
  options.flicker = 0.05;
  const SynthTruth t = GenerateTruth(options);
  SynthRenderer renderer(t, options);
  const cv::Mat f40 = renderer.Render(40);
  const cv::Mat f10 = renderer.Render(10);
  EXPECT_EQ(cv::norm(f40, renderer.Render(40), cv::NORM_INF), 0.0);
  EXPECT_EQ(cv::norm(f40, RenderFrame(t, 40, options), cv::NORM_INF), 0.0);
  EXPECT_GT(cv::norm(f40, f10, cv::NORM_L1), 0.0);
  SynthOptions other = options;
  other.seed = 2;
  EXPECT_GT(
      cv::norm(f40, RenderFrame(GenerateTruth(other), 40, other), cv::NORM_L1),
      0.0);
  EXPECT_EQ(f40.cols, 1280);
  EXPECT_EQ(f40.rows, 720);
  EXPECT_EQ(f40.type(), CV_8UC3);
}

TEST(RenderFrame, MarkersArePaintedInTheirLegColourAtTheTruthPixel) {
  SynthOptions options;
  options.noise_sigma = 0;
  options.blur_sigma_px = 0;
  options.light_gradient = 0;
  const SynthTruth t = GenerateTruth(options);
  const cv::Mat img = RenderFrame(t, 50, options);
  for (size_t m = 0; m < t.truth2d.markers.size(); ++m) {
    if (!t.Visible(m, 50)) continue;
    const Eigen::Vector2d p = t.truth2d.markers[m].pixel[50];
    const cv::Vec3b c = img.at<cv::Vec3b>(static_cast<int>(std::lround(p.y())),
                                          static_cast<int>(std::lround(p.x())));
    const LegMarkers* leg = options.markers.FindLeg(t.truth2d.markers[m].leg);
    EXPECT_EQ(c, cv::Vec3b(leg->paint_b, leg->paint_g, leg->paint_r));
  }
}

TEST(RenderFrame, ClutterAddsMarkerColouredPixelsOffTheWalker) {
  SynthOptions plain;
  plain.noise_sigma = 0;
  SynthOptions cluttered = plain;
  cluttered.clutter = "poster,floor,sticker";
  auto green_or_magenta = [](const cv::Mat& img) {
    int n = 0;
    for (int y = 0; y < img.rows; ++y) {
      for (int x = 0; x < img.cols; ++x) {
        const cv::Vec3b p = img.at<cv::Vec3b>(y, x);
        n += (p[1] > 120 && p[0] < 80 && p[2] < 80) ||
             (p[0] > 120 && p[2] > 120 && p[1] < 80);
      }
    }
    return n;
  };
  const int a = green_or_magenta(RenderFrame(GenerateTruth(plain), 0, plain));
  const int b =
      green_or_magenta(RenderFrame(GenerateTruth(cluttered), 0, cluttered));
  EXPECT_GT(b, a + 500);
}

TEST(WriteSynthClip, SameSeedGivesIdenticalTruthAndDecodedFrames) {
  testing::TempDir dir("det");
  SynthOptions options;
  options.frames = 20;
  options.clutter = "all";
  WriteSynthClip(options, dir / "a");
  WriteSynthClip(options, dir / "b");
  for (const char* name :
       {"truth.csv", "truth2d.csv", "camera.yml", "markers.yml"}) {
    const std::string a = testing::ReadText(dir / (std::string("a/") + name));
    EXPECT_FALSE(a.empty()) << name;
    EXPECT_EQ(a, testing::ReadText(dir / (std::string("b/") + name))) << name;
  }
  VideoReader ra(dir / "a/clip.mp4"), rb(dir / "b/clip.mp4");
  VideoFrame fa, fb;
  int n = 0;
  while (ra.Read(&fa)) {
    ASSERT_TRUE(rb.Read(&fb));
    EXPECT_EQ(cv::norm(fa.bgr, fb.bgr, cv::NORM_INF), 0.0) << "frame " << n;
    ++n;
  }
  EXPECT_EQ(n, 20);
  EXPECT_EQ(testing::ReadText(dir / "a/clip.mp4"),
            testing::ReadText(dir / "b/clip.mp4"));
}

TEST(WriteSynthClip, WritesTheFiveFilesAndTruthReadsBack) {
  testing::TempDir dir("files");
  SynthOptions options;
  options.frames = 10;
  options.width = 640;
  options.height = 360;
  WriteSynthClip(options, dir.str());
  // The five files and their list (.coplanar-output, docs/reliability.md).
  EXPECT_EQ(testing::CountEntries(dir.str()), 6);
  const Camera camera = Camera::Load(dir / "camera.yml");
  EXPECT_NEAR(camera.fx, 0.78 * 640, 1e-9);
  const MarkerSet markers = MarkerSet::Load(dir / "markers.yml");
  EXPECT_EQ(markers.legs.size(), 2u);
  const Trajectories3D truth = ReadTrajectoriesCsv(dir / "truth.csv");
  EXPECT_EQ(truth.num_frames(), 10);
  EXPECT_EQ(truth.joints.size(), 6u);
  const Tracks2D truth2d = ReadTruth2dCsv(dir / "truth2d.csv");
  EXPECT_EQ(truth2d.num_frames(), 10);
  EXPECT_NEAR(truth2d.fps, 30.0, 1e-6);
  const SynthTruth t = GenerateTruth(options);
  for (size_t m = 0; m < 6; ++m) {
    EXPECT_NEAR(
        (truth2d.markers[m].pixel[5] - t.truth2d.markers[m].pixel[5]).norm(), 0,
        1e-6);
    EXPECT_EQ(truth2d.markers[m].status[5], t.truth2d.markers[m].status[5]);
    EXPECT_NEAR(
        (truth.joints[m].camera[5] - t.truth.joints[m].camera[5]).norm(), 0,
        1e-8);
  }
  const std::string header = testing::ReadText(dir / "truth.csv").substr(0, 40);
  EXPECT_EQ(header.rfind("frame,time_s,leg,joint,x,y,z,visible\n", 0), 0u);
}

TEST(WriteSynthClip, UnwritableFolderIsInputErrorAndLeavesNothing) {
  testing::TempDir dir("bad");
  testing::WriteText(dir / "file", "x");
  SynthOptions options;
  options.frames = 2;
  EXPECT_THROW(WriteSynthClip(options, dir / "file"), InputError);
  EXPECT_THROW(WriteSynthClip(options, "/proc/coplanar-no"), InputError);
  EXPECT_EQ(testing::CountEntries(dir.str()), 1);
}

}  // namespace
}  // namespace coplanar
