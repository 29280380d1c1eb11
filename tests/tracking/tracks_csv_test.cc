// tracks2d.csv's sd_px column: written last, read back, and NaN for older
// files without it.
#include <gtest/gtest.h>

#include <cmath>

#include "coplanar/core/error.h"
#include "coplanar/core/tracks.h"
#include "test_util.h"

namespace coplanar {
namespace {

TEST(TracksCsv, SdPxIsTheLastColumnAndRoundTrips) {
  testing::TempDir dir("tracks_sd");
  Tracks2D tracks;
  tracks.AddMarker("right", "waist");
  for (int i = 0; i < 3; ++i) tracks.AddFrame(i, i / 30.0);
  tracks.markers[0].pixel[1] = {10.25, 20.5};
  tracks.markers[0].status[1] = MarkerStatus::kDetected;
  tracks.markers[0].SetSd(1, 0.125);
  WriteTracksCsv(dir / "t.csv", tracks);
  const std::string text = testing::ReadText(dir / "t.csv");
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "frame,time_s,leg,joint,u,v,status,sd_px");
  const Tracks2D back = ReadTracksCsv(dir / "t.csv");
  EXPECT_DOUBLE_EQ(back.markers[0].Sd(1), 0.125);
  EXPECT_TRUE(std::isnan(back.markers[0].Sd(0)));
  EXPECT_TRUE(std::isnan(back.markers[0].Sd(7)));  // beyond the rows
}

TEST(TracksCsv, OlderFileWithoutSdPxReadsNaN) {
  testing::TempDir dir("tracks_old");
  testing::WriteText(dir / "old.csv",
                     "frame,time_s,leg,joint,u,v,status\n"
                     "0,0,right,knee,5,6,detected\n"
                     "1,0.04,right,knee,5.5,6,detected\n");
  const Tracks2D t = ReadTracksCsv(dir / "old.csv");
  ASSERT_EQ(t.num_frames(), 2);
  EXPECT_EQ(t.markers[0].status[1], MarkerStatus::kDetected);
  EXPECT_TRUE(std::isnan(t.markers[0].Sd(0)));
  EXPECT_TRUE(std::isnan(t.markers[0].Sd(1)));
}

TEST(TracksCsv, NegativeSdPxNamesTheFile) {
  testing::TempDir dir("tracks_bad");
  testing::WriteText(dir / "bad.csv",
                     "frame,time_s,leg,joint,u,v,status,sd_px\n"
                     "0,0,right,knee,5,6,detected,-1\n");
  try {
    ReadTracksCsv(dir / "bad.csv");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("sd_px"), std::string::npos);
  }
}

}  // namespace
}  // namespace coplanar
