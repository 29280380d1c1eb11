#include "coplanar/video/video_writer.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "coplanar/core/error.h"
#include "coplanar/video/video_reader.h"
#include "test_util.h"
#include "video_test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

constexpr double kCrf18MeanAbsError = 3.0;  // grey levels, smooth content

TEST(VideoWriter, EncodedFramesDecodeBackWithCountSizeTimesAndSmallError) {
  testing::TempDir dir("vw");
  const std::string path = dir / "clip.mp4";
  const int w = 320, h = 240, n = 24;
  const double fps = 25.0;
  {
    VideoWriter writer(path, w, h, fps);
    EXPECT_EQ(writer.encoder_name(), "libx264");
    for (int i = 0; i < n; ++i) writer.Write(testing::TestFrame(w, h, i));
    writer.Close();
    EXPECT_EQ(writer.frames_written(), n);
  }
  VideoReader reader(path);
  EXPECT_EQ(reader.width(), w);
  EXPECT_EQ(reader.height(), h);
  EXPECT_NEAR(reader.fps(), fps, 1e-9);
  EXPECT_EQ(reader.frame_count(), n);
  EXPECT_EQ(reader.codec_name(), "h264");
  VideoFrame frame;
  int count = 0;
  while (reader.Read(&frame)) {
    ASSERT_EQ(frame.bgr.cols, w);
    ASSERT_EQ(frame.bgr.rows, h);
    ASSERT_EQ(frame.bgr.type(), CV_8UC3);
    EXPECT_EQ(frame.index, count);
    EXPECT_NEAR(frame.time_s, count / fps, 1e-6);
    EXPECT_LT(testing::MeanAbsDiff(frame.bgr, testing::TestFrame(w, h, count)),
              kCrf18MeanAbsError)
        << "frame " << count;
    ++count;
  }
  EXPECT_EQ(count, n);
  EXPECT_FALSE(reader.Read(&frame));  // stays at the end
}

TEST(VideoWriter, NonIntegerFrameRateKeepsTimestamps) {
  testing::TempDir dir("vw");
  const std::string path = dir / "ntsc.mp4";
  const double fps = 30000.0 / 1001.0;
  {
    VideoWriter writer(path, 64, 48, fps);
    for (int i = 0; i < 10; ++i) writer.Write(testing::TestFrame(64, 48, i));
    writer.Close();
  }
  VideoReader reader(path);
  EXPECT_NEAR(reader.fps(), fps, 1e-6);
  VideoFrame frame;
  int i = 0;
  while (reader.Read(&frame)) {
    EXPECT_NEAR(frame.time_s, i / fps, 1e-4);
    ++i;
  }
  EXPECT_EQ(i, 10);
}

TEST(VideoWriter, WithoutCloseLeavesNothingUnderTheFinalNameOrTemp) {
  testing::TempDir dir("vw");
  const std::string path = dir / "clip.mp4";
  {
    VideoWriter writer(path, 64, 48, 30);
    writer.Write(testing::TestFrame(64, 48, 0));
    EXPECT_FALSE(fs::exists(path));  // only the temporary exists while open
    EXPECT_EQ(testing::CountEntries(dir.str()), 1);
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_EQ(testing::CountEntries(dir.str()), 0);
}

TEST(VideoWriter, UnwritableFolderIsInputErrorNamingTheFile) {
  const std::string path = "/proc/coplanar-no-such-dir/clip.mp4";
  try {
    VideoWriter writer(path, 64, 48, 30);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path, 0), 0u) << e.what();
  }
}

TEST(VideoWriter, OddSizeAndBadFrameRateAreInputErrors) {
  testing::TempDir dir("vw");
  EXPECT_THROW(VideoWriter(dir / "a.mp4", 63, 48, 30), InputError);
  EXPECT_THROW(VideoWriter(dir / "a.mp4", 64, 48, 0), InputError);
  VideoWriterOptions bad;
  bad.crf = 60;
  EXPECT_THROW(VideoWriter(dir / "a.mp4", 64, 48, 30, bad), InputError);
  EXPECT_EQ(testing::CountEntries(dir.str()), 0);
}

TEST(VideoWriter, WrongFrameSizeThrows) {
  testing::TempDir dir("vw");
  VideoWriter writer(dir / "a.mp4", 64, 48, 30);
  EXPECT_THROW(writer.Write(cv::Mat(48, 62, CV_8UC3)), std::invalid_argument);
  EXPECT_THROW(writer.Write(cv::Mat(48, 64, CV_8UC1)), std::invalid_argument);
}

TEST(VideoWriter, MissingEncoderFallsBackToAnother) {
  testing::TempDir dir("vw");
  VideoWriterOptions options;
  options.codec = "coplanar_no_such_encoder";
  VideoWriter writer(dir / "a.mp4", 64, 48, 30, options);
  EXPECT_NE(writer.encoder_name(), options.codec);
  for (int i = 0; i < 3; ++i) writer.Write(testing::TestFrame(64, 48, i));
  writer.Close();
  VideoReader reader(dir / "a.mp4");
  VideoFrame frame;
  int n = 0;
  while (reader.Read(&frame)) ++n;
  EXPECT_EQ(n, 3);
}

TEST(VideoWriter, SameFramesGiveByteIdenticalFiles) {
  testing::TempDir dir("vw");
  for (const char* name : {"a.mp4", "b.mp4"}) {
    VideoWriterOptions options;
    options.threads = 2;
    VideoWriter writer(dir / name, 160, 120, 30, options);
    for (int i = 0; i < 12; ++i) writer.Write(testing::TestFrame(160, 120, i));
    writer.Close();
  }
  const std::string a = testing::ReadText(dir / "a.mp4");
  EXPECT_GT(a.size(), 1000u);
  EXPECT_EQ(a, testing::ReadText(dir / "b.mp4"));
}

}  // namespace
}  // namespace coplanar
