#include "coplanar/io/summary.h"

#include <gtest/gtest.h>

#include <cmath>

#include "io/io_test_util.h"
#include "test_util.h"

namespace coplanar {
namespace {

TEST(SummariseLeg, CountsFramesWindowsAndRanges) {
  Trajectories3D t = testing::MakeWalk(50);
  t.Find("left", "knee")->camera[0] = Eigen::Vector3d::Constant(NAN);
  t.Find("left", "knee")->source[0] = PointSource::kMissing;
  t.Find("left", "ankle")->source[1] = PointSource::kModel;
  const AnglesResult angles = ComputeAngles(t);
  LegSummary s = SummariseLeg(t, angles, "left", {0.5, 0.2, 0.9});
  EXPECT_EQ(s.frames, 50);
  EXPECT_EQ(s.frames_reconstructed, 49);
  EXPECT_EQ(s.frames_model, 1);
  EXPECT_EQ(s.frames_measured, 48);
  EXPECT_EQ(s.windows, 3);
  EXPECT_DOUBLE_EQ(s.median_rms_px, 0.5);
  EXPECT_NEAR(s.thigh_length, 0.44, 1e-9);
  EXPECT_NEAR(s.shank_length, 0.42, 1e-9);
  EXPECT_GT(s.knee_min_deg, 0.0);
  EXPECT_LT(s.knee_min_deg, s.knee_max_deg);
  EXPECT_LE(s.knee_max_deg, 1.1 * 180 / M_PI + 1e-9);
}

TEST(WriteSummaryJson, HasTheContractKeys) {
  Trajectories3D t = testing::MakeWalk(10);
  RunSummary s;
  s.version = "0.1.0";
  s.input_path = "clip.mp4";
  s.width = 1280;
  s.height = 720;
  s.fps = 30;
  s.frames = 10;
  s.camera_source = "file";
  s.units = "m";
  s.legs.push_back(SummariseLeg(t, ComputeAngles(t), "right", {0.3}));
  s.timings.push_back({"solve", 2.0, 10});
  s.extra["tracking"]["identity_switches"] = 0;
  testing::TempDir dir("summary");
  WriteSummaryJson(dir / "summary.json", s);
  Json j = Json::Parse(testing::ReadText(dir / "summary.json"));
  for (const char* key :
       {"version", "input", "camera", "units", "legs", "timings", "tracking"}) {
    EXPECT_NE(j.Get(key), nullptr) << key;
  }
  EXPECT_EQ(j.Get("units")->string(), "m");
  EXPECT_EQ(j.Get("input")->Get("width")->number(), 1280);
  EXPECT_EQ(j.Get("legs")->at(0).Get("frames_reconstructed")->number(), 10);
  EXPECT_NEAR(j.Get("timings")->at(0).Get("frames_per_s")->number(), 5.0, 1e-9);
}

}  // namespace
}  // namespace coplanar
