#include "coplanar/video/frame_pixels.h"

#include <gtest/gtest.h>

#include <random>

#include "coplanar/video/video_reader.h"
#include "coplanar/video/video_writer.h"
#include "test_util.h"
#include "video_test_util.h"

namespace coplanar {
namespace {

// Frames of a test pattern with noise at `w` x `h` (x264, yuv420p: what
// H.264 camera clips decode to): chroma that changes from pixel to pixel,
// so that a filter across a region's side would show.
std::string WriteClip(const std::string& path, int n, int w, int h) {
  VideoWriter writer(path, w, h, 30);
  cv::RNG rng(3);
  for (int i = 0; i < n; ++i) {
    cv::Mat frame = testing::TestFrame(w, h, i), noise(h, w, CV_8UC3);
    rng.fill(noise, cv::RNG::UNIFORM, 0, 96);
    writer.Write(frame / 2 + noise);
  }
  writer.Close();
  return path;
}

// Pixels of `rect` equal in a and b (0 differing channel values).
long DifferingValues(const cv::Mat& a, const cv::Mat& b, const cv::Rect& rect) {
  cv::Mat diff;
  cv::absdiff(a(rect), b(rect), diff);
  return cv::countNonZero(diff.reshape(1));
}

// Regions converted on demand hold exactly the pixels of the whole frame's
// conversion: random rectangles (odd sides and offsets too), one after
// another on the same frame, then the rest of the frame.
void ExpectRegionsEqualWholeFrames(int w, int h) {
  testing::TempDir dir("fp");
  const std::string path = WriteClip(dir / "a.mp4", 5, w, h);
  VideoReaderOptions lazy;
  lazy.bgr_on_demand = true;
  VideoReader whole(path), regions(path, lazy);
  VideoFrame a, b;
  std::mt19937 rng(7);
  int frames = 0;
  while (whole.Read(&a)) {
    ASSERT_TRUE(regions.Read(&b));
    EXPECT_TRUE(b.bgr.empty());
    ASSERT_EQ(b.pixels.width(), w);
    ASSERT_EQ(b.pixels.height(), h);
    EXPECT_EQ(b.pixels.converted_fraction(), 0.0);
    for (int k = 0; k < 12; ++k) {
      const int x = std::uniform_int_distribution<int>(-5, w - 1)(rng);
      const int y = std::uniform_int_distribution<int>(-5, h - 1)(rng);
      const int rw = std::uniform_int_distribution<int>(1, w / 3)(rng);
      const int rh = std::uniform_int_distribution<int>(1, h / 3)(rng);
      const cv::Rect rect = cv::Rect(x, y, rw, rh) & cv::Rect(0, 0, w, h);
      const cv::Mat& bgr = b.pixels.Bgr(rect);
      ASSERT_EQ(bgr.size(), a.bgr.size());
      EXPECT_EQ(DifferingValues(a.bgr, bgr, rect), 0)
          << w << "x" << h << " frame " << a.index << " rect " << rect;
    }
    const double part = b.pixels.converted_fraction();
    EXPECT_GT(part, 0.0);
    EXPECT_LT(part, 1.0);
    EXPECT_EQ(DifferingValues(a.bgr, b.pixels.Bgr(), cv::Rect(0, 0, w, h)), 0);
    EXPECT_EQ(b.pixels.converted_fraction(), 1.0);
    ++frames;
  }
  EXPECT_FALSE(regions.Read(&b));
  EXPECT_EQ(frames, 5);
}

TEST(FramePixels, RegionsEqualTheWholeFrameConversion) {
  ExpectRegionsEqualWholeFrames(320, 240);
  ExpectRegionsEqualWholeFrames(1280, 720);  // 20 tile columns, 45 rows
  ExpectRegionsEqualWholeFrames(400, 226);   // partial last tiles
}

TEST(FramePixels, UnalignedWidthIsConvertedWholeAtTheFirstRequest) {
  testing::TempDir dir("fp");
  const std::string path = WriteClip(dir / "a.mp4", 2, 170, 120);
  VideoReaderOptions lazy;
  lazy.bgr_on_demand = true;
  VideoReader whole(path), regions(path, lazy);
  VideoFrame a, b;
  ASSERT_TRUE(whole.Read(&a));
  ASSERT_TRUE(regions.Read(&b));
  b.pixels.Bgr(cv::Rect(10, 10, 4, 4));
  EXPECT_EQ(b.pixels.converted_fraction(), 1.0);
  EXPECT_EQ(DifferingValues(a.bgr, b.pixels.Bgr(), cv::Rect(0, 0, 170, 120)),
            0);
}

TEST(FramePixels, WrappedImageIsAllValid) {
  cv::Mat image(6, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  FramePixels pixels(image);
  EXPECT_EQ(pixels.width(), 8);
  EXPECT_EQ(pixels.height(), 6);
  EXPECT_EQ(pixels.converted_fraction(), 1.0);
  EXPECT_EQ(pixels.Bgr(cv::Rect(1, 1, 2, 2)).data, image.data);
  EXPECT_TRUE(FramePixels().empty());
}

}  // namespace
}  // namespace coplanar
