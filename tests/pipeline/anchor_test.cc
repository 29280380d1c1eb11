#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/error.h"
#include "coplanar/pipeline/run.h"

namespace coplanar {
namespace {

// Two legs, three joints, 4 frames; every point finite and measured, every
// marker detected, until a test changes it.
struct Scene {
  Tracks2D tracks;
  Trajectories3D t;
  const std::vector<std::string> joints = {"waist", "knee", "ankle"};
  Scene() {
    for (int i = 0; i < 4; ++i) {
      tracks.AddFrame(i, i / 30.0);
      t.frame.push_back(i);
      t.time_s.push_back(i / 30.0);
    }
    for (const char* leg : {"right", "left"}) {
      for (const std::string& j : joints) {
        MarkerTrack& m = tracks.AddMarker(leg, j);
        JointTrajectory& p = t.Add(leg, j);
        for (int i = 0; i < 4; ++i) {
          m.pixel[i] = {100.0 + i, 200.0};
          m.status[i] = MarkerStatus::kDetected;
          p.camera[i] = {0.1 * i, 0.5, 3.0};
          p.source[i] = PointSource::kMeasured;
          p.window[i] = 0;
        }
      }
    }
  }
  void Hide(const std::string& leg, const std::string& joint, int row,
            MarkerStatus status) {
    tracks.Find(leg, joint)->status[row] = status;
    t.Find(leg, joint)->source[row] = PointSource::kModel;
  }
};

TEST(DropUnanchoredModelPoints, ModelPointsNeedTwoAnchoredJoints) {
  Scene s;
  // Frame 1: right knee and ankle predicted, only the waist seen: dropped.
  s.Hide("right", "knee", 1, MarkerStatus::kPredicted);
  s.Hide("right", "ankle", 1, MarkerStatus::kPredicted);
  // Frame 2: right ankle predicted, waist and knee seen: kept.
  s.Hide("right", "ankle", 2, MarkerStatus::kPredicted);
  const AnchorReport r =
      DropUnanchoredModelPoints(s.tracks, s.joints, {}, &s.t);
  EXPECT_EQ(r.dropped, 2);
  EXPECT_EQ(s.t.Find("right", "knee")->source[1], PointSource::kMissing);
  EXPECT_FALSE(s.t.Find("right", "ankle")->camera[1].allFinite());
  EXPECT_EQ(s.t.Find("right", "ankle")->window[1], -1);
  EXPECT_EQ(s.t.Find("right", "waist")->source[1], PointSource::kMeasured);
  EXPECT_EQ(s.t.Find("right", "ankle")->source[2], PointSource::kModel);
  EXPECT_TRUE(s.t.Find("right", "ankle")->camera[2].allFinite());
}

TEST(DropUnanchoredModelPoints, HiddenWaistIsAnchoredByTheOtherLegsWaist) {
  Scene s;
  // Left waist and knee hidden, ankle seen; the right waist is seen: the
  // pelvis anchors the left waist, so the frame has two anchors.
  s.Hide("left", "waist", 0, MarkerStatus::kLost);
  s.Hide("left", "knee", 0, MarkerStatus::kPredicted);
  // Frame 3: the same, but the right waist is hidden too: dropped.
  s.Hide("left", "waist", 3, MarkerStatus::kLost);
  s.Hide("left", "knee", 3, MarkerStatus::kPredicted);
  s.Hide("right", "waist", 3, MarkerStatus::kLost);
  const AnchorReport r =
      DropUnanchoredModelPoints(s.tracks, s.joints, {}, &s.t);
  EXPECT_EQ(s.t.Find("left", "waist")->source[0], PointSource::kModel);
  EXPECT_EQ(s.t.Find("left", "knee")->source[0], PointSource::kModel);
  EXPECT_EQ(s.t.Find("left", "waist")->source[3], PointSource::kMissing);
  EXPECT_EQ(s.t.Find("left", "knee")->source[3], PointSource::kMissing);
  // The right leg keeps its model waist in frame 3 (knee, ankle seen).
  EXPECT_EQ(s.t.Find("right", "waist")->source[3], PointSource::kModel);
  EXPECT_EQ(r.dropped, 2);
}

TEST(DropUnanchoredModelPoints, DisabledOrBadOptions) {
  Scene s;
  s.Hide("right", "knee", 1, MarkerStatus::kPredicted);
  s.Hide("right", "ankle", 1, MarkerStatus::kPredicted);
  AnchorOptions off;
  off.enabled = false;
  EXPECT_EQ(DropUnanchoredModelPoints(s.tracks, s.joints, off, &s.t).dropped,
            0);
  AnchorOptions bad;
  bad.min_anchors = 0;
  EXPECT_THROW(DropUnanchoredModelPoints(s.tracks, s.joints, bad, &s.t),
               InputError);
}

}  // namespace
}  // namespace coplanar
