// The detector alone on markers rendered by other means than `coplanar
// synth` (issue 11): Blender's shaded 3D spheres (tests/data/blender, see
// PROVENANCE.md there), each visible marker searched in a window around
// its true projection. Their centres differ from camera.yml's projections
// by a similarity common to every marker of the three clips (about 0.6 px
// towards the top left at the principal point and 0.13 % magnification,
// whichever centre is measured: the weighted centroid and a circle fitted
// to the outline at the chroma's local half level share it within
// 0.05 px). It is the studio light's (view-space light: the lit side's
// pull grows off-axis), not the camera's: unshaded, the same spheres sit
// on their projections (OtherRenderer.BlendersCameraIsTheOpenCvPinhole...).
// It is fitted per clip and removed; what is left is the detector's error
// on shaded spheres.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "coplanar/core/camera.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/detect/detector.h"
#include "coplanar/video/video_reader.h"
#include "test_util.h"

namespace coplanar {
namespace {

// Whole markers on other renders: the coverage tests' target
// (coverage_test.cc kMaxWholeRmsePx, the 0-10 % covered bin).
constexpr double kWholeRmsePx = 0.3;
// The studio light's pull is one for the three clips: their fitted
// similarities agree within these (magnification, fraction; offset at
// the principal point, pixels). Measured spread 0.0004 and 0.1 px.
constexpr double kSameScale = 0.001;
constexpr double kSameOffsetPx = 0.25;
// Markers nearer the image border than this are skipped: their window
// would be clipped (pixels).
constexpr int kBorderPx = 12;

struct Pair {
  Eigen::Vector2d truth, found;
};

// Whole (not partial) detections nearest each visible marker's truth.
std::vector<Pair> Measure(const std::string& dir, Camera* camera,
                          int* visible) {
  *camera = Camera::Load(dir + "/camera.yml");
  const MarkerSet markers = MarkerSet::Load(dir + "/markers.yml");
  const Trajectories3D truth = ReadTrajectoriesCsv(dir + "/truth.csv");
  const auto seen = testing::ReadVisibleCsv(dir + "/visible.csv");
  DetectOptions options;
  options.fit_partial = true;
  MarkerDetector detector(markers, options);
  VideoReader reader(dir + "/clip.mp4");
  VideoFrame frame;
  std::vector<Pair> out;
  *visible = 0;
  for (int row = 0; row < truth.num_frames() && reader.Read(&frame); ++row) {
    for (int leg = 0; leg < static_cast<int>(markers.legs.size()); ++leg) {
      for (const JointTrajectory& t : truth.joints) {
        if (t.leg != markers.legs[leg].name) continue;
        const auto it = seen.find({truth.frame[row], t.leg, t.joint});
        if (it == seen.end() || !it->second) continue;
        const Eigen::Vector2d want = camera->PixelFromCamera(t.camera[row]);
        if (want.x() < kBorderPx || want.y() < kBorderPx ||
            want.x() > camera->width - kBorderPx ||
            want.y() > camera->height - kBorderPx) {
          continue;
        }
        ++*visible;
        const int half = kBorderPx;
        const std::vector<SearchWindow> window = {
            {leg,
             cv::Rect(static_cast<int>(want.x()) - half,
                      static_cast<int>(want.y()) - half, 2 * half, 2 * half)}};
        const Detection* best = nullptr;
        const std::vector<Detection> found =
            detector.Detect(frame.bgr, &window);
        for (const Detection& d : found) {
          if (!best || (d.pixel - want).norm() < (best->pixel - want).norm()) {
            best = &d;
          }
        }
        if (best && !best->partial) out.push_back({want, best->pixel});
      }
    }
  }
  return out;
}

// found - truth = t + (s I + a J) (truth - principal point): least squares.
struct Similarity {
  double scale = 0, angle = 0;
  Eigen::Vector2d offset{0, 0};
};

Similarity FitSimilarity(const std::vector<Pair>& pairs, const Camera& c) {
  Eigen::MatrixXd a(2 * pairs.size(), 4);
  Eigen::VectorXd b(2 * pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    const Eigen::Vector2d p = pairs[i].truth - Eigen::Vector2d(c.cx, c.cy);
    const Eigen::Vector2d e = pairs[i].found - pairs[i].truth;
    a.row(2 * i) << 1, 0, p.x(), -p.y();
    a.row(2 * i + 1) << 0, 1, p.y(), p.x();
    b.segment<2>(2 * i) = e;
  }
  const Eigen::Vector4d x = a.colPivHouseholderQr().solve(b);
  return {x[2], x[3], x.head<2>()};
}

struct ClipScore {
  Similarity camera;
  int visible = 0, whole = 0;
  double raw_rmse = 0, rmse = 0, worst = 0;
};

ClipScore Score(const std::string& name) {
  ClipScore s;
  Camera camera;
  const std::vector<Pair> pairs =
      Measure(std::string(COPLANAR_TEST_DATA_DIR) + "/blender/" + name, &camera,
              &s.visible);
  s.whole = static_cast<int>(pairs.size());
  if (pairs.empty()) return s;
  s.camera = FitSimilarity(pairs, camera);
  double raw2 = 0, sum2 = 0;
  for (const Pair& p : pairs) {
    const Eigen::Vector2d q = p.truth - Eigen::Vector2d(camera.cx, camera.cy);
    const Eigen::Vector2d model =
        s.camera.offset + s.camera.scale * q +
        s.camera.angle * Eigen::Vector2d(-q.y(), q.x());
    const Eigen::Vector2d e = p.found - p.truth;
    raw2 += e.squaredNorm();
    sum2 += (e - model).squaredNorm();
    s.worst = std::max(s.worst, (e - model).norm());
  }
  s.raw_rmse = std::sqrt(raw2 / pairs.size());
  s.rmse = std::sqrt(sum2 / pairs.size());
  std::printf(
      "[shaded] %s: %d visible, %d whole; rmse %.3f px against camera.yml, "
      "%.3f px (max %.2f) once the light's similarity is fitted: offset "
      "(%.2f, %.2f) px, magnification %.5f, rotation %.5f\n",
      name.c_str(), s.visible, s.whole, s.raw_rmse, s.rmse, s.worst,
      s.camera.offset.x(), s.camera.offset.y(), 1 + s.camera.scale,
      s.camera.angle);
  return s;
}

TEST(ShadedSphere, BlenderSpheresAreMeasuredWithinTheWholeMarkerTarget) {
  std::vector<ClipScore> clips;
  for (const char* name : {"walk", "run20", "mocap30"}) {
    clips.push_back(Score(name));
    const ClipScore& s = clips.back();
    EXPECT_GT(s.whole, 0.9 * s.visible) << name;
    EXPECT_LE(s.rmse, kWholeRmsePx) << name;
  }
  for (const ClipScore& s : clips) {
    EXPECT_NEAR(s.camera.scale, clips[0].camera.scale, kSameScale);
    EXPECT_LE((s.camera.offset - clips[0].camera.offset).norm(), kSameOffsetPx);
  }
}

}  // namespace
}  // namespace coplanar
