// The situations issue 11 tracks (synth): arms over the waist, running
// with the ankle above the knee in swing, the covered fraction per marker.
#include <gtest/gtest.h>

#include <algorithm>

#include "coplanar/core/error.h"
#include "coplanar/synth/synth.h"
#include "test_util.h"

namespace coplanar {
namespace {

int MarkerIndex(const SynthTruth& t, const std::string& leg,
                const std::string& joint) {
  for (size_t m = 0; m < t.truth2d.markers.size(); ++m) {
    if (t.truth2d.markers[m].leg == leg &&
        t.truth2d.markers[m].joint == joint) {
      return static_cast<int>(m);
    }
  }
  return -1;
}

TEST(SynthScenes, ArmSwingCoversTheNearWaistInPart) {
  SynthOptions o;
  o.frames = 60;
  const SynthTruth without = GenerateTruth(o);
  o.arm_swing_deg = 30;
  const SynthTruth with = GenerateTruth(o);
  const int waist = MarkerIndex(with, "right", "waist");  // near leg at 0 deg
  ASSERT_GE(waist, 0);
  int partial = 0, more = 0;
  for (int f = 0; f < o.frames; ++f) {
    const double c = 1 - with.visible_fraction[waist][f];
    partial += c > 0.05 && c < 0.5;
    more += c > 1 - without.visible_fraction[waist][f] + 0.05;
    ASSERT_EQ(with.poses[f].arms.size(), 2u);
  }
  EXPECT_GE(partial, 2);
  EXPECT_GT(more, 6);
  EXPECT_TRUE(without.poses[0].arms.empty());
  o.arm_swing_deg = 90;
  EXPECT_THROW(o.Check(), InputError);
}

TEST(SynthScenes, RunningSwingLiftsTheAnkleAboveTheKnee) {
  SynthOptions o;
  o.gait.running = true;
  o.gait.cadence_steps_per_min = 170;
  o.gait.speed_m_s = 3.5;
  o.gait.knee_flexion_peak_deg = 115;
  o.gait.hip_flexion_range_deg = 55;
  o.fps = 60;
  o.frames = 60;  // more than a stride (0.7 s)
  const SynthTruth t = GenerateTruth(o);
  int above = 0;
  double knee_max = 0;
  for (const SynthPose& p : t.poses) {
    for (const SynthPose::Leg& l : p.legs) {
      above += l.ankle.y() < l.knee.y();  // camera y is down
      const Eigen::Vector3d a = l.hip - l.knee, b = l.ankle - l.knee;
      knee_max =
          std::max(knee_max, 180 - std::acos(a.dot(b) / a.norm() / b.norm()) *
                                       180 / M_PI);
    }
  }
  EXPECT_GT(above, 2);
  EXPECT_NEAR(knee_max, 115, 10);
  // Walking keeps the ankle below the knee.
  o.gait.running = false;
  o.gait.knee_flexion_peak_deg = 60;
  for (const SynthPose& p : GenerateTruth(o).poses) {
    for (const SynthPose::Leg& l : p.legs) EXPECT_GT(l.ankle.y(), l.knee.y());
  }
}

TEST(SynthScenes, Truth2dCsvHasTheCoveredFraction) {
  SynthOptions o;
  o.frames = 30;
  o.arm_swing_deg = 30;
  const SynthTruth t = GenerateTruth(o);
  testing::TempDir dir("scenes");
  WriteTruth2dCsv(dir / "truth2d.csv", t);
  const std::string text = testing::ReadText(dir / "truth2d.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "frame,time_s,leg,joint,u,v,visible,covered");
  // Still readable as before.
  const Tracks2D back = ReadTruth2dCsv(dir / "truth2d.csv");
  EXPECT_EQ(back.num_frames(), 30);
  // A visible marker is at most kHiddenCoverFraction covered, and the
  // centre of a visible marker is visible.
  for (size_t m = 0; m < t.truth2d.markers.size(); ++m) {
    for (int f = 0; f < 30; ++f) {
      if (!t.Visible(static_cast<int>(m), f)) continue;
      EXPECT_LE(1 - t.visible_fraction[m][f], kHiddenCoverFraction + 1e-9);
      EXPECT_TRUE(t.centre_visible[m][f]);
    }
  }
}

}  // namespace
}  // namespace coplanar
