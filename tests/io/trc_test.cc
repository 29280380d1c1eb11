#include "coplanar/io/trc.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "coplanar/core/error.h"
#include "io/io_test_util.h"
#include "io/opensim_rules.h"
#include "test_util.h"

namespace coplanar {
namespace {

TEST(TrcMarkerName, LegInitialAndCapitalisedJoint) {
  EXPECT_EQ(TrcMarkerName("right", "waist"), "R.Waist");
  EXPECT_EQ(TrcMarkerName("left", "knee"), "L.Knee");
  EXPECT_EQ(TrcMarkerName("third", "toe"), "Third.Toe");
}

TEST(WriteTrc, HeaderRoundTripsAndGapsAreEmptyFields) {
  Trajectories3D t = testing::MakeWalk(10, 50.0);
  t.Find("left", "ankle")->camera[3] = Eigen::Vector3d::Constant(NAN);
  testing::TempDir dir("trc");
  const std::string path = dir / "trajectories.trc";
  WriteTrc(path, t);

  TrcFile trc = ReadTrcFile(path);
  EXPECT_EQ(trc.path_file_type, 4);
  EXPECT_NEAR(trc.data_rate, 50.0, 1e-9);
  EXPECT_NEAR(trc.camera_rate, 50.0, 1e-9);
  EXPECT_EQ(trc.num_frames, 10);
  EXPECT_EQ(trc.num_markers, 6);
  EXPECT_EQ(trc.units, "m");
  EXPECT_EQ(trc.orig_data_start_frame, 1);
  EXPECT_EQ(trc.orig_num_frames, 10);
  ASSERT_EQ(trc.markers.size(), 6u);
  EXPECT_EQ(trc.markers[0], "R.Waist");
  EXPECT_EQ(trc.markers[5], "L.Ankle");
  ASSERT_EQ(trc.rows.size(), 10u);
  EXPECT_EQ(trc.frame[0], 1);
  EXPECT_NEAR(trc.time_s[9], 9 / 50.0, 1e-6);

  // Y up: the camera frame turned 180° about x.
  const Eigen::Vector3d knee = t.Find("right", "knee")->camera[2];
  EXPECT_NEAR(trc.rows[2][3], knee.x(), 1e-5);
  EXPECT_NEAR(trc.rows[2][4], -knee.y(), 1e-5);
  EXPECT_NEAR(trc.rows[2][5], -knee.z(), 1e-5);
  EXPECT_TRUE(std::isnan(trc.rows[3][15]));

  // The raw text: tab separated, empty fields for the gap, no "NaN".
  const std::string text = testing::ReadText(path);
  EXPECT_EQ(text.find("NaN"), std::string::npos);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  EXPECT_NE(text.find("Frame#\tTime\tR.Waist\t\t\tR.Knee"), std::string::npos);
  EXPECT_NE(text.find("\t\tX1\tY1\tZ1\tX2"), std::string::npos);
}

// Issue 12: a gap in the last marker used to leave its row one field short
// for OpenSim's TRCFileAdapter (it drops an empty field at the end of a
// line), which rejects the whole file.
TEST(WriteTrc, OpenSimReadersAcceptGapsInTheLastAndFirstMarker) {
  Trajectories3D t = testing::MakeWalk(12, 60.0);
  t.Find("left", "ankle")->camera[0] = Eigen::Vector3d::Constant(NAN);
  t.Find("left", "ankle")->camera[5] = Eigen::Vector3d::Constant(NAN);
  t.Find("right", "waist")->camera[5] = Eigen::Vector3d::Constant(NAN);
  t.Find("right", "knee")->camera[7] = Eigen::Vector3d::Constant(NAN);
  testing::TempDir dir("trc");
  for (TrcUnits units : {TrcUnits::kMetres, TrcUnits::kMillimetres}) {
    TrcOptions options;
    options.units = units;
    const std::string path = dir / "gaps.trc";
    WriteTrc(path, t, options);
    const double scale = units == TrcUnits::kMillimetres ? 1000.0 : 1.0;
    for (const auto& r : {testing::ReadTrcAsTrcFileAdapter(path),
                          testing::ReadTrcAsMarkerData(path)}) {
      ASSERT_EQ(r.error, "") << testing::ReadText(path);
      EXPECT_EQ(r.units, units == TrcUnits::kMillimetres ? "mm" : "m");
      EXPECT_EQ(r.num_markers, 6);
      EXPECT_EQ(r.num_frames, 12);
      ASSERT_EQ(r.points.size(), 12u);  // NumFrames agrees with the data
      ASSERT_EQ(r.labels.size(), 6u);
      EXPECT_EQ(r.labels[5], "L.Ankle");
      EXPECT_NEAR(r.time[11], 11 / 60.0, 1e-6);
      for (int i = 0; i < 12; ++i) {
        for (int m = 0; m < 6; ++m) {
          const Eigen::Vector3d p = t.joints[m].camera[i];
          for (int c = 0; c < 3; ++c) {
            const double got = r.points[i][3 * m + c];
            if (!p.allFinite()) {
              EXPECT_TRUE(std::isnan(got)) << "row " << i << " marker " << m;
              continue;
            }
            const double want = scale * (c == 0 ? p.x() : -p[c]);  // y up
            EXPECT_NEAR(got, want, 1e-5 * scale) << i << " " << m << " " << c;
          }
        }
      }
    }
  }
  // Every data row has 2 + 3 * markers fields, each followed by a tab.
  const std::string text = testing::ReadText(dir / "gaps.trc");
  size_t rows = 0, pos = text.find("\n\n") + 2;
  while (pos < text.size()) {
    const size_t end = text.find('\n', pos);
    const std::string row = text.substr(pos, end - pos);
    EXPECT_EQ(std::count(row.begin(), row.end(), '\t'), 2 + 3 * 6) << row;
    EXPECT_EQ(row.back(), '\t');
    ++rows;
    pos = end + 1;
  }
  EXPECT_EQ(rows, 12u);
}

TEST(WriteTrc, RelativeUnitIsStatedAndCameraAxesKept) {
  Trajectories3D t = testing::MakeWalk(4);
  t.unit = "thigh";
  testing::TempDir dir("trc");
  TrcOptions options;
  options.axes = TrcAxes::kCamera;
  options.rate_hz = 25;
  WriteTrc(dir / "a.trc", t, options);
  TrcFile trc = ReadTrcFile(dir / "a.trc");
  EXPECT_EQ(trc.units, "thigh");
  EXPECT_NEAR(trc.data_rate, 25.0, 1e-9);
  EXPECT_NEAR(trc.rows[1][2], t.Find("right", "waist")->camera[1].z(), 1e-5);
}

TEST(ReadTrcFile, ReadsTheRealMalformedBtkFile) {
  // Header claims 66 markers but names 33; CRLF line ends; mm.
  TrcFile trc =
      ReadTrcFile(std::string(COPLANAR_TEST_DATA_DIR) + "/mocap/btk_Gait.trc");
  EXPECT_EQ(trc.units, "mm");
  EXPECT_NEAR(trc.data_rate, 100.0, 1e-9);
  EXPECT_EQ(trc.markers.size(), 33u);
  EXPECT_EQ(trc.markers[7], "R.ASIS");
  EXPECT_GT(trc.rows.size(), 200u);
}

TEST(ReadTrcFile, NotATrcFileIsInputError) {
  testing::TempDir dir("trc");
  testing::WriteText(dir / "x.trc", "hello\n");
  EXPECT_THROW(ReadTrcFile(dir / "x.trc"), InputError);
  EXPECT_THROW(ReadTrcFile(dir / "absent.trc"), InputError);
}

}  // namespace
}  // namespace coplanar
