#include "coplanar/synth/mocap.h"

#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/error.h"
#include "coplanar/synth/synth.h"
#include "test_util.h"

namespace coplanar {
namespace {

constexpr double kExactTol = 1e-9;

std::string Mocap(const std::string& name) {
  return std::string(COPLANAR_TEST_DATA_DIR) + "/mocap/" + name;
}

// Median distance between two markers over the frames where both exist.
double MedianDistance(const MocapData& d, const std::string& a,
                      const std::string& b) {
  const int ia = d.Find(a), ib = d.Find(b);
  std::vector<double> v;
  for (const auto& frame : d.points) {
    if (frame[ia].allFinite() && frame[ib].allFinite())
      v.push_back((frame[ia] - frame[ib]).norm());
  }
  if (v.empty()) return std::nan("");
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

TEST(ReadTrc, MalformedHeaderGaitFileReadsTheNamedMarkersAndData) {
  const MocapData d = ReadTrc(Mocap("btk_Gait.trc"));
  EXPECT_EQ(d.labels.size(), 33u);  // header claims 66
  EXPECT_EQ(d.num_frames(), 487);
  EXPECT_DOUBLE_EQ(d.rate_hz, 100.0);
  EXPECT_EQ(d.units, "mm");
  ASSERT_GE(d.Find("R.Knee"), 0);
  EXPECT_EQ(d.CountValid(d.Find("R.Knee")), 280);  // rows 159..438 hold it
  // Metres: a shank is about 0.4 m.
  EXPECT_NEAR(MedianDistance(d, "R.Knee", "R.Ankle"), 0.41, 0.05);
  EXPECT_EQ(d.Find("rknee"), d.Find("R.Knee"));  // tolerant matching
  EXPECT_EQ(d.Find("NoSuchMarker"), -1);
}

TEST(ReadC3d, IntelFloatPlugInGaitFile) {
  const MocapData d = ReadC3d(Mocap("btk_PiG_Motion3_FF.c3d"));
  EXPECT_EQ(d.num_frames(), 293);
  EXPECT_DOUBLE_EQ(d.rate_hz, 100.0);
  EXPECT_EQ(d.labels[0], "LASI");
  ASSERT_GE(d.Find("RKNE"), 0);
  EXPECT_NEAR(MedianDistance(d, "RKNE", "RANK"), 0.43, 0.05);
  EXPECT_NEAR(MedianDistance(d, "LASI", "RASI"), 0.23, 0.06);
}

TEST(ReadC3d, DecIntegerFileWithGaps) {
  const MocapData d = ReadC3d(Mocap("btk_c3dorg_sample09_PlugInC3D.c3d"));
  EXPECT_EQ(d.num_frames(), 281);
  EXPECT_NEAR(d.rate_hz, 60.0, 1e-6);
  ASSERT_GE(d.Find("RKNE"), 0);
  const int valid = d.CountValid(d.Find("RKNE"));
  EXPECT_LT(valid, 281);  // gaps are NaN
  EXPECT_GT(valid, 200);
  EXPECT_NEAR(MedianDistance(d, "RKNE", "RANK"), 0.5, 0.1);
}

TEST(ReadMocap, BadFilesAreInputErrorsNamingTheFile) {
  testing::TempDir dir("mocap");
  testing::WriteText(dir / "a.trc", "hello\n");
  testing::WriteText(dir / "a.c3d", "short");
  testing::WriteText(dir / "a.bvh", "x");
  for (const std::string& p :
       {dir / "a.trc", dir / "a.c3d", dir / "a.bvh", dir / "missing.trc"}) {
    try {
      ReadMocap(p);
      FAIL() << p;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind(p + ": ", 0), 0u) << e.what();
    }
  }
}

TEST(MocapSynth, GaitTrcAt20DegreesScalesToTheThighLength) {
  SynthOptions options;
  options.motion = MotionSource::kMocap;
  options.mocap.path = Mocap("btk_Gait.trc");
  options.walk_direction_deg = 20;
  options.frames = 0;  // all of it
  const SynthTruth t = GenerateTruth(options);
  // 280 rows at 100 Hz = 2.79 s -> 84 frames at 30 fps.
  EXPECT_EQ(t.truth2d.num_frames(), 84);
  EXPECT_NEAR(t.thigh_length_m, 0.44, 1e-6);
  EXPECT_GT(t.shank_length_m, 0.3);
  EXPECT_LT(t.shank_length_m, 0.6);
  // Recorded legs are not rigid: lengths vary a little, not a lot.
  const auto* hip = t.truth.Find("right", "waist");
  const auto* knee = t.truth.Find("right", "knee");
  double lo = 1e9, hi = 0;
  for (int f = 0; f < t.truth.num_frames(); ++f) {
    const double l = (knee->camera[f] - hip->camera[f]).norm();
    lo = std::min(lo, l), hi = std::max(hi, l);
  }
  EXPECT_LT(hi - lo, 0.06);
  // The walker stands on the floor in front of the camera.
  for (int f = 0; f < t.truth.num_frames(); ++f) {
    EXPECT_GT(hip->camera[f].z(), 2.0);
    EXPECT_LT(hip->camera[f].y(), 0.0);  // hips above the camera's height
  }
}

TEST(MocapSynth, C3dFilesGiveClips) {
  for (const char* name :
       {"btk_PiG_Motion3_FF.c3d", "btk_c3dorg_sample09_PlugInC3D.c3d"}) {
    SynthOptions options;
    options.motion = MotionSource::kMocap;
    options.mocap.path = Mocap(name);
    options.frames = 30;
    const SynthTruth t = GenerateTruth(options);
    EXPECT_EQ(t.truth2d.num_frames(), 30) << name;
    EXPECT_NEAR(t.thigh_length_m, 0.44, 1e-6) << name;
  }
}

TEST(MocapSynth, ExplicitMarkerNamesAndUnknownNames) {
  SynthOptions options;
  options.motion = MotionSource::kMocap;
  options.mocap.path = Mocap("btk_Gait.trc");
  options.mocap.right_waist = "R.ASIS";
  options.mocap.left_waist = "L.ASIS";
  options.mocap.scale_to_thigh = false;
  options.frames = 10;
  const SynthTruth t = GenerateTruth(options);
  EXPECT_GT(t.thigh_length_m, 0.3);  // ASIS to knee, recorded size
  options.mocap.right_knee = "R.Nope";
  try {
    GenerateTruth(options);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("R.Nope"), std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace coplanar
