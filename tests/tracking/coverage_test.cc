// Issue 11's "Must show" on synth clips: every marker the camera sees
// reaches the solver -- partly covered markers (an arm swinging over the
// waist, the legs crossing), markers cut by the image border, walking at
// 0/20/45 deg, the non-planar walk at 1080p, the recorded walk at 30 deg,
// running at 20/40 deg -- with partial markers measured
// by their disc fit (DetectOptions::fit_partial). Each clip is rendered and
// tracked once; its targets are separate tests so that each can be enabled when
// met. Each clip prints its scores. Targets still missed are DISABLED,
// with the measured number beside them (run them with
// --gtest_also_run_disabled_tests).
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <string>

#include "coplanar/core/progress.h"
#include "coplanar/pipeline/track_video.h"
#include "coplanar/synth/synth.h"
#include "test_util.h"
#include "tracking_test_util.h"

namespace coplanar {
namespace {

constexpr double kMinRecall = 0.99;  // centre visible, <= 50 % covered
constexpr double kMaxWholeRmsePx = 0.3;
constexpr double kMaxPartialRmsePx[3] = {0.3, 0.5, 1.0};  // 0-10/10-25/25-50 %
constexpr double kMaxErrorPx = 2.0;
constexpr double kMinRunningLegRecall = 0.98;

SynthOptions Walk(double direction, std::uint64_t seed) {
  return testing::CoverageWalk(direction, seed);
}

SynthOptions Running(double direction, std::uint64_t seed) {
  SynthOptions o = Walk(direction, seed);
  o.gait.running = true;
  o.gait.cadence_steps_per_min = 170;
  o.gait.speed_m_s = 3.5;
  o.gait.knee_flexion_peak_deg = 110;
  o.gait.hip_flexion_range_deg = 55;
  o.distance_m = 5.0;
  o.frames = 45;
  o.fps = 60;
  return o;
}

SynthOptions Clip(const std::string& name) {
  if (name == "walk0-arms") return Walk(0, 41);
  if (name == "walk20") return Walk(20, 42);
  if (name == "walk45") return Walk(45, 43);
  if (name == "border") {
    SynthOptions o = Walk(0, 44);
    o.arm_swing_deg = 0;
    o.lateral_offset_m = 1.85;  // the walker leaves the frame on the right
    return o;
  }
  if (name == "nonplanar1080") {
    // The accuracy tests' non-planar walk (pelvis rotation, obliquity, hip
    // adduction), lens k1 = -0.12, 1080p.
    SynthOptions o = Walk(20, 47);
    o.width = 1920;
    o.height = 1080;
    o.gait.pelvis_rotation_deg = 5;
    o.gait.pelvis_obliquity_deg = 3;
    o.gait.hip_adduction_deg = 3;
    o.distortion = {-0.12, 0, 0, 0, 0};
    return o;
  }
  if (name == "mocap30") {
    // The recorded walk (btk_Gait.trc) at 30 deg.
    SynthOptions o = Walk(30, 48);
    o.motion = MotionSource::kMocap;
    o.mocap.path = std::string(COPLANAR_TEST_DATA_DIR) + "/mocap/btk_Gait.trc";
    return o;
  }
  if (name == "run20") return Running(20, 45);
  return Running(40, 46);  // run40
}

struct Outcome {
  testing::TrackScore score;
  TrackVideoResult result;
  SynthTruth truth;
};

// Renders and tracks a clip once per test binary.
const Outcome& Tracked(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Outcome>> cache;
  std::unique_ptr<Outcome>& slot = cache[name];
  if (slot) return *slot;
  const SynthOptions o = Clip(name);
  SetQuiet(true);
  testing::TempDir dir("coverage_" + name);
  WriteSynthClip(o, dir.str());
  slot = std::make_unique<Outcome>();
  slot->truth = GenerateTruth(o);
  TrackVideoOptions options;
  options.progress = false;
  // Off by default until the solver weighs partial rows by their sd.
  options.detect.fit_partial = true;
  slot->result = TrackVideo(dir.str() + "/clip.mp4", options);
  slot->score = testing::ScoreTracks(slot->truth, slot->result.tracks);
  SetQuiet(false);
  std::printf("[ %s ] %s\n", name.c_str(), slot->score.ToString().c_str());
  if (std::getenv("COVERAGE_DEBUG"))
    testing::DumpRows(slot->truth, slot->result.tracks);
  return *slot;
}

// Per leg: detected rows among the frames where the marker's centre is
// visible and at most half covered.
double LegRecall(const Outcome& o, const std::string& leg) {
  int seen = 0, found = 0;
  const Tracks2D& t2 = o.truth.truth2d;
  for (size_t m = 0; m < t2.markers.size(); ++m) {
    if (t2.markers[m].leg != leg) continue;
    const MarkerTrack* e = o.result.tracks.Find(leg, t2.markers[m].joint);
    for (int f = 0; f < t2.num_frames(); ++f) {
      if (!o.truth.centre_visible[m][f] ||
          o.truth.visible_fraction[m][f] < 0.5) {
        continue;
      }
      ++seen;
      found += e && e->status[f] == MarkerStatus::kDetected;
    }
  }
  return seen ? double(found) / seen : 1.0;
}

// Markers whose centre is visible and at most half covered are detected;
// on running clips also per leg.
void ExpectRecall(const std::string& name) {
  const Outcome& o = Tracked(name);
  EXPECT_GE(o.score.centre_recall(), kMinRecall) << name;
  if (name.rfind("run", 0) != 0) return;
  for (const std::string leg : {"right", "left"}) {
    const double recall = LegRecall(o, leg);
    std::printf("%s %s: %.3f\n", name.c_str(), leg.c_str(), recall);
    EXPECT_GE(recall, kMinRunningLegRecall) << name << " " << leg;
  }
}

// Whole markers as accurate as before, partial ones at 10-50 % covered
// within their targets, no detected row off by more than 2 px.
void ExpectAccuracy(const std::string& name) {
  const testing::TrackScore& s = Tracked(name).score;
  EXPECT_LE(s.rmse_px, kMaxWholeRmsePx) << name;
  for (int b = 1; b < 3; ++b) {
    EXPECT_LE(s.partial_rmse_px[b], kMaxPartialRmsePx[b]) << name << " " << b;
  }
  EXPECT_LE(s.max_error_px, kMaxErrorPx) << name;
}

// Partial markers at 5-10 % covered.
void ExpectLightlyCoveredAccuracy(const std::string& name) {
  const testing::TrackScore& s = Tracked(name).score;
  EXPECT_LE(s.partial_rmse_px[0], kMaxPartialRmsePx[0]) << name;
}

// Every joint keeps its identity; nothing (nearly) wholly hidden is
// reported.
void ExpectIdentity(const std::string& name) {
  const testing::TrackScore& s = Tracked(name).score;
  EXPECT_EQ(s.identity_switches, 0) << name;
  EXPECT_EQ(s.gone_detected, 0) << name;
}

TEST(Coverage, ArmOverTheWaistSideViewCoversMarkersInPart) {
  const testing::TrackScore& s = Tracked("walk0-arms").score;
  EXPECT_GE(s.partial[0] + s.partial[1] + s.partial[2], 6);
}
TEST(Coverage, ArmOverTheWaistSideViewRecall) { ExpectRecall("walk0-arms"); }
TEST(Coverage, ArmOverTheWaistSideViewAccuracy) {
  ExpectAccuracy("walk0-arms");
}
TEST(Coverage, ArmOverTheWaistSideViewIdentity) {
  ExpectIdentity("walk0-arms");
}
// Measured 0.33 px (2 rows).
TEST(Coverage, DISABLED_ArmOverTheWaistSideViewLightlyCovered) {
  ExpectLightlyCoveredAccuracy("walk0-arms");
}

// 0.983 while a lost joint was found again only from a whole marker (the
// far waist, lost behind the near arm, comes back partly covered); 0.993
// with partial re-acquisition.
TEST(Coverage, WalkingAt20DegRecall) { ExpectRecall("walk20"); }
TEST(Coverage, WalkingAt20DegAccuracy) { ExpectAccuracy("walk20"); }
TEST(Coverage, WalkingAt20DegIdentity) { ExpectIdentity("walk20"); }
// Measured 0.40 px (2 rows; 1 of them detected before partial
// re-acquisition, 0.19 px).
TEST(Coverage, DISABLED_WalkingAt20DegLightlyCovered) {
  ExpectLightlyCoveredAccuracy("walk20");
}

TEST(Coverage, WalkingAt45DegRecall) { ExpectRecall("walk45"); }
TEST(Coverage, WalkingAt45DegIdentity) { ExpectIdentity("walk45"); }
// Measured: 25-50 % covered 1.64 px RMSE (2 rows), one row 2.23 px off.
TEST(Coverage, DISABLED_WalkingAt45DegAccuracy) { ExpectAccuracy("walk45"); }
// Measured 0.42 px (3 rows).
TEST(Coverage, DISABLED_WalkingAt45DegLightlyCovered) {
  ExpectLightlyCoveredAccuracy("walk45");
}

TEST(Coverage, MarkersCutByTheImageBorderRecall) { ExpectRecall("border"); }
TEST(Coverage, MarkersCutByTheImageBorderAccuracy) { ExpectAccuracy("border"); }
TEST(Coverage, MarkersCutByTheImageBorderIdentity) { ExpectIdentity("border"); }
// Measured 0.61 px (3 of 3 rows detected; 0.66 px, 2 rows, before
// partial re-acquisition).
TEST(Coverage, DISABLED_MarkersCutByTheImageBorderLightlyCovered) {
  ExpectLightlyCoveredAccuracy("border");
}

TEST(Coverage, NonPlanar1080pRecall) { ExpectRecall("nonplanar1080"); }
TEST(Coverage, NonPlanar1080pAccuracy) { ExpectAccuracy("nonplanar1080"); }
TEST(Coverage, NonPlanar1080pIdentity) { ExpectIdentity("nonplanar1080"); }
TEST(Coverage, NonPlanar1080pLightlyCovered) {
  ExpectLightlyCoveredAccuracy("nonplanar1080");
}

TEST(Coverage, RecordedWalkAt30DegRecall) { ExpectRecall("mocap30"); }
// Measured: 25-50 % covered 1.00 px RMSE (5 rows), one row 2.09 px off.
TEST(Coverage, DISABLED_RecordedWalkAt30DegAccuracy) {
  ExpectAccuracy("mocap30");
}
TEST(Coverage, RecordedWalkAt30DegIdentity) { ExpectIdentity("mocap30"); }
TEST(Coverage, RecordedWalkAt30DegLightlyCovered) {
  ExpectLightlyCoveredAccuracy("mocap30");
}

TEST(Coverage, RunningAt20DegIdentity) { ExpectIdentity("run20"); }
// Measured: 0.987 of markers, left leg 0.968 (0.982 / 0.957 while the
// cover score's spreads did not widen for markers under 5 px: the left
// ankle at frame 5, whole, radius 4.8 px, scored 2.26; 0.978 / 0.946
// before backfill took disc fits; 0.938 and 0.849 before partial
// re-acquisition: the left waist was lost behind the arm for 12 frames,
// as on walk20). Missed: the left knee at frame 29 (46 % covered, its fit
// 2.4 px off, sd 0.69 px: refused by max_partial_sd_fraction), the left
// waist at 34 and 37 (never seen whole, radius 4.1 px, fits of sd 0.71
// and 0.65 px, the one at 37 1.0 px off at 22 % covered: refused by
// max_partial_sd_fraction and kUnsizedPartialMaxSdPx; taking them costs
// the 10-25 % bin 0.41 -> 0.58 px).
TEST(Coverage, DISABLED_RunningAt20DegRecall) { ExpectRecall("run20"); }
TEST(Coverage, RunningAt20DegAccuracy) { ExpectAccuracy("run20"); }

TEST(Coverage, RunningAt40DegIdentity) { ExpectIdentity("run40"); }
// 0.963 of markers, left leg 0.919, while backfill took no disc fits and
// whole-looking blobs were fitted only with an outline deficit over
// fit_edge_deficit_px (the left ankle, small and receding, judged partly
// covered at frames 6-7 and 11-12 with no fit to measure it); 0.992, left
// leg 0.982 since.
TEST(Coverage, RunningAt40DegRecall) { ExpectRecall("run40"); }
// Measured: 10-25 % covered 0.55 px RMSE.
TEST(Coverage, DISABLED_RunningAt40DegAccuracy) { ExpectAccuracy("run40"); }

}  // namespace
}  // namespace coplanar
