// EncodeQueue: encoding on a thread of its own changes nothing in the file,
// and an encoder error reaches the caller.
#include "coplanar/pipeline/encode_queue.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

cv::Mat Frame(int i) {
  cv::Mat img(120, 160, CV_8UC3, cv::Scalar(30, 60, 90));
  cv::circle(img, {20 + 5 * i, 60}, 12, cv::Scalar(0, 220, 0), cv::FILLED);
  return img;
}

VideoWriterOptions Deterministic() {
  VideoWriterOptions o;
  o.threads = 1;  // x264 byte-identical from run to run
  o.preset = "ultrafast";
  return o;
}

TEST(EncodeQueue, WritesTheSameFileAsWritingFrameByFrame) {
  testing::TempDir dir("encode-queue");
  {
    VideoWriter direct(dir / "direct.mp4", 160, 120, 30, Deterministic());
    for (int i = 0; i < 25; ++i) direct.Write(Frame(i));
    direct.Close();
  }
  {
    EncodeQueue queued(std::make_unique<VideoWriter>(dir / "queued.mp4", 160,
                                                     120, 30, Deterministic()),
                       2);
    for (int i = 0; i < 25; ++i) queued.Push(Frame(i));
    queued.Close();
    EXPECT_EQ(queued.writer().frames_written(), 25);
  }
  EXPECT_EQ(testing::ReadText(dir / "direct.mp4"),
            testing::ReadText(dir / "queued.mp4"));
}

TEST(EncodeQueue, AnEncoderErrorReachesTheCallerAndNoFileIsLeft) {
  testing::TempDir dir("encode-queue-error");
  EncodeQueue queued(
      std::make_unique<VideoWriter>(dir / "bad.mp4", 160, 120, 30));
  queued.Push(Frame(0));
  bool thrown = false;
  try {
    for (int i = 0; i < 10; ++i) queued.Push(cv::Mat(10, 10, CV_8UC3));
    queued.Close();
  } catch (const std::invalid_argument&) {
    thrown = true;
  }
  EXPECT_TRUE(thrown);
  EXPECT_FALSE(fs::exists(dir / "bad.mp4"));
}

TEST(EncodeQueue, AbandonedWithoutCloseLeavesNoFile) {
  testing::TempDir dir("encode-queue-abandon");
  {
    EncodeQueue queued(
        std::make_unique<VideoWriter>(dir / "gone.mp4", 160, 120, 30));
    for (int i = 0; i < 5; ++i) queued.Push(Frame(i));
  }
  EXPECT_EQ(testing::CountEntries(dir.str()), 0);
}

}  // namespace
}  // namespace coplanar
