// Must-show: the centre of every visible marker's colour blob in the decoded
// clip lies within 0.3 px of truth2d.csv.
#include <gtest/gtest.h>

#include <cmath>

#include "blob_centroid.h"
#include "coplanar/synth/synth.h"
#include "coplanar/video/video_reader.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kRoundTripTolPx = 0.3;

struct Stats {
  double max = 0, sum2 = 0;
  int n = 0;
};

Stats MeasureClip(const SynthOptions& options) {
  testing::TempDir dir("roundtrip");
  WriteSynthClip(options, dir.str());
  const Tracks2D truth2d = ReadTruth2dCsv(dir / "truth2d.csv");
  const SynthTruth truth = GenerateTruth(options);  // for the radii
  VideoReader reader(dir / "clip.mp4");
  VideoFrame frame;
  Stats s;
  while (reader.Read(&frame)) {
    const int f = frame.index;
    for (size_t m = 0; m < truth2d.markers.size(); ++m) {
      const MarkerTrack& track = truth2d.markers[m];
      if (track.status[f] != MarkerStatus::kDetected) continue;
      const LegMarkers* leg = options.markers.FindLeg(track.leg);
      const cv::Scalar paint(leg->paint_b, leg->paint_g, leg->paint_r);
      const Eigen::Vector2d c = testing::BlobCentroid(
          frame.bgr, track.pixel[f], truth.radius_px[m][f], paint);
      const double e = (c - track.pixel[f]).norm();
      EXPECT_LT(e, kRoundTripTolPx)
          << track.leg << " " << track.joint << " frame " << f << " at "
          << track.pixel[f].transpose() << " r=" << truth.radius_px[m][f];
      s.max = std::max(s.max, std::isfinite(e) ? e : 1e9);
      s.sum2 += e * e;
      ++s.n;
    }
  }
  EXPECT_EQ(reader.frames_read(), options.NumFrames());
  std::printf("round trip: %d visible markers, max %.3f px, RMS %.3f px\n", s.n,
              s.max, std::sqrt(s.sum2 / std::max(1, s.n)));
  return s;
}

TEST(SynthRoundTrip, DefaultClipBlobCentresMatchTruth2d) {
  SynthOptions options;  // 720p, side view, noise, blur, CRF 18
  const Stats s = MeasureClip(options);
  EXPECT_GT(s.n, 400);
}

TEST(SynthRoundTrip, DistortedObliqueNonPlanar1080pClipMatchesTruth2d) {
  SynthOptions options;
  options.width = 1920;
  options.height = 1080;
  options.distortion[0] = -0.12;
  options.walk_direction_deg = 45;
  options.gait.pelvis_rotation_deg = 5;
  options.gait.pelvis_obliquity_deg = 3;
  options.gait.hip_adduction_deg = 3;
  options.frames = 30;
  options.seed = 7;
  const Stats s = MeasureClip(options);
  EXPECT_GT(s.n, 100);
}

}  // namespace
}  // namespace coplanar
