// Issue 12's must-shows on synthetic clips, end to end through the video:
// gait events and parameters of `coplanar run` against the same method
// applied to the synth's true 3D, and the world frame of a recorded walk.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "coplanar/analysis/exports.h"
#include "pipeline/pipeline_test_util.h"

namespace coplanar {
namespace {

// Acceptance thresholds of the issue.
constexpr int kEventToleranceFrames = 2;
constexpr double kMinEventsMatchedPct = 90.0;
constexpr double kCadenceRelTol = 0.02;
constexpr double kStrideRelTol = 0.03;
constexpr double kStanceHeightSdM = 0.02;

// 4 s at 30 fps (3.5 strides per leg), the walker 5 m away so that the
// whole walk stays in the image (at 3.5 m it leaves after 3.6 s).
constexpr int kFrames = 120;
constexpr double kDistanceM = 5.0;

struct GaitComparison {
  ExportResult estimate, truth;
  int matched = 0, truth_events = 0, extra = 0;
};

GaitComparison RunAndCompare(const std::string& name,
                             const SynthOptions& synth) {
  const testing::Clip& clip = testing::MakeClip(name, synth);
  testing::TempDir out("run");
  RunOptions options = testing::RunOptionsFor(clip, out.str());
  options.thigh_length_m = synth.thigh_length_m;  // metres as the truth's
  options.write_animation = false;
  RunResult run = Run(options);
  GaitComparison c;
  const double fps = run.summary.fps;
  ExportOptions o;
  o.world.ankle_height =
      kAnkleHeightPerBodyHeight * synth.thigh_length_m / kThighPerBodyHeight;
  c.estimate = AnalyseForExport(&run.solve.trajectories, fps, o);
  Trajectories3D truth = ReadTrajectoriesCsv(clip.truth());
  truth.unit = "m";
  c.truth = AnalyseForExport(&truth, fps, o);
  auto near = [](const GaitEvent& a, const std::vector<GaitEvent>& others) {
    for (const GaitEvent& b : others) {
      if (a.leg == b.leg && a.event == b.event &&
          std::abs(a.frame - b.frame) <= kEventToleranceFrames) {
        return true;
      }
    }
    return false;
  };
  for (const GaitEvent& e : c.truth.gait.events) {
    ++c.truth_events;
    c.matched += near(e, c.estimate.gait.events);
  }
  for (const GaitEvent& e : c.estimate.gait.events) {
    c.extra += !near(e, c.truth.gait.events);
  }
  const GaitParameters& pe = c.estimate.gait.parameters;
  const GaitParameters& pt = c.truth.gait.parameters;
  std::printf(
      "[gait] %s: events %d/%d matched within %d frames, %d extra; cadence "
      "%.2f vs %.2f steps/min, stride %.3f vs %.3f m, stance %.1f vs %.1f "
      "%%, speed %.3f vs %.3f m/s, cycles %d vs %d; floor rms %.4f m, "
      "camera height %.3f m tilt %.2f deg\n",
      name.c_str(), c.matched, c.truth_events, kEventToleranceFrames, c.extra,
      pe.cadence_steps_per_min, pt.cadence_steps_per_min, pe.stride_length,
      pt.stride_length, pe.stance_pct, pt.stance_pct, pe.speed, pt.speed,
      pe.cycles, pt.cycles, c.estimate.frame.floor_rms,
      c.estimate.frame.camera_height, c.estimate.frame.camera_tilt_deg);
  return c;
}

void ExpectGaitLikeTheTruth(const GaitComparison& c) {
  ASSERT_GE(c.truth_events, 8);
  EXPECT_GE(100.0 * c.matched / c.truth_events, kMinEventsMatchedPct);
  EXPECT_EQ(c.extra, 0);
  const GaitParameters& pe = c.estimate.gait.parameters;
  const GaitParameters& pt = c.truth.gait.parameters;
  EXPECT_NEAR(pe.cadence_steps_per_min, pt.cadence_steps_per_min,
              kCadenceRelTol * pt.cadence_steps_per_min);
  EXPECT_NEAR(pe.stride_length, pt.stride_length,
              kStrideRelTol * pt.stride_length);
}

TEST(GaitOnClips, ParametricWalkEventsCadenceAndStride) {
  SynthOptions synth = testing::DefaultScenario(0, kFrames);
  synth.distance_m = kDistanceM;
  const GaitComparison c = RunAndCompare("gait-param", synth);
  ExpectGaitLikeTheTruth(c);
  // The camera as synth placed it: 0.55 m above the floor, level.
  // Measured: 0.545 m, -0.05 deg.
  EXPECT_NEAR(c.estimate.frame.camera_height, synth.camera_height_m, 0.02);
  EXPECT_NEAR(c.estimate.frame.camera_tilt_deg, synth.camera_pitch_deg, 0.5);
}

TEST(GaitOnClips, RecordedWalkAt20DegEventsAndWorldFrame) {
  SynthOptions synth = testing::MocapScenario(20, kFrames);
  synth.distance_m = kDistanceM;
  const GaitComparison c = RunAndCompare("gait-mocap-20", synth);
  ExpectGaitLikeTheTruth(c);
  // The world frame: waists above ankles in every frame, stance ankles at
  // one height.
  const Trajectories3D& t = c.estimate.filtered;
  int frames = 0;
  for (const std::string& leg : t.Legs()) {
    const JointTrajectory* w = t.Find(leg, "waist");
    const JointTrajectory* a = t.Find(leg, "ankle");
    ASSERT_TRUE(w && a);
    for (int i = 0; i < t.num_frames(); ++i) {
      if (!w->world[i].allFinite() || !a->world[i].allFinite()) continue;
      ++frames;
      EXPECT_GT(w->world[i].y(), a->world[i].y()) << leg << " " << i;
    }
  }
  EXPECT_GT(frames, t.num_frames());  // both legs, most frames
  EXPECT_LT(c.estimate.frame.floor_rms, kStanceHeightSdM);
}

}  // namespace
}  // namespace coplanar
