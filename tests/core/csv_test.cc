#include "coplanar/core/csv.h"

#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/error.h"
#include "coplanar/core/tracks.h"
#include "test_util.h"

namespace coplanar {
namespace {

TEST(Csv, ReadsNumbersNaNAndReportsBadFields) {
  testing::TempDir dir("csv");
  testing::WriteText(dir / "a.csv", "frame,u\r\n0,1.5\r\n1,NaN\r\n2,abc\r\n");
  CsvReader csv(dir / "a.csv", {"frame", "u"});
  ASSERT_TRUE(csv.Next());
  EXPECT_EQ(csv.Integer("frame"), 0);
  EXPECT_DOUBLE_EQ(csv.Number("u"), 1.5);
  ASSERT_TRUE(csv.Next());
  EXPECT_TRUE(std::isnan(csv.Number("u")));
  EXPECT_THROW(csv.FiniteNumber("u"), InputError);
  ASSERT_TRUE(csv.Next());
  try {
    csv.Number("u");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("line 4"), std::string::npos);
  }
  EXPECT_FALSE(csv.Next());
}

TEST(Csv, MissingColumnNamesFileAndColumn) {
  testing::TempDir dir("csv");
  testing::WriteText(dir / "b.csv", "frame,leg,joint,u\n0,r,a,1\n");
  try {
    ReadTracksCsv(dir / "b.csv");
    FAIL();
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("b.csv"), std::string::npos);
    EXPECT_NE(m.find("'v'"), std::string::npos);
  }
}

TEST(Tracks, CsvRoundTripKeepsStatusAndNaN) {
  testing::TempDir dir("tracks");
  Tracks2D tracks;
  tracks.AddMarker("right", "waist");
  tracks.AddMarker("right", "knee");
  for (int i = 0; i < 3; ++i) tracks.AddFrame(i, i / 30.0);
  tracks.markers[0].pixel[1] = {10.25, 20.5};
  tracks.markers[0].status[1] = MarkerStatus::kDetected;
  tracks.markers[1].pixel[2] = {11, 21};
  tracks.markers[1].status[2] = MarkerStatus::kPredicted;
  WriteTracksCsv(dir / "t.csv", tracks);
  Tracks2D back = ReadTracksCsv(dir / "t.csv");
  ASSERT_EQ(back.num_frames(), 3);
  ASSERT_EQ(back.markers.size(), 2u);
  EXPECT_EQ(back.markers[0].status[0], MarkerStatus::kLost);
  EXPECT_TRUE(std::isnan(back.markers[0].pixel[0].x()));
  EXPECT_DOUBLE_EQ(back.markers[0].pixel[1].x(), 10.25);
  EXPECT_EQ(back.markers[1].status[2], MarkerStatus::kPredicted);
  EXPECT_NEAR(back.time_s[2], 2 / 30.0, 1e-9);
}

}  // namespace
}  // namespace coplanar
