#include "coplanar/video/video_reader.h"

#include <gtest/gtest.h>
#include <sys/resource.h>

#include <filesystem>
#include <fstream>

#include "coplanar/core/error.h"
#include "coplanar/video/video_writer.h"
#include "test_util.h"
#include "video_test_util.h"

namespace coplanar {
namespace {

namespace fs = std::filesystem;

constexpr double kLossyMeanAbsError = 6.0;     // grey levels (MPEG-4, MJPEG)
constexpr double kLosslessMeanAbsError = 3.0;  // FFV1: only 4:2:0 + rounding
constexpr double kContainerTimeTol = 1e-3;     // Matroska stores milliseconds

constexpr long kStreamingGrowthKb = 64 * 1024;

long PeakRssKb() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return usage.ru_maxrss;
}

std::string WriteClip(const std::string& path, int n, int w, int h,
                      const VideoWriterOptions& options = {}) {
  VideoWriter writer(path, w, h, 30, options);
  for (int i = 0; i < n; ++i) writer.Write(testing::TestFrame(w, h, i));
  writer.Close();
  return path;
}

// Message must start with "PATH: " (the form of every file error).
void ExpectInputErrorNaming(const std::string& path,
                            const VideoReaderOptions& options = {}) {
  try {
    VideoReader reader(path, options);
    VideoFrame frame;
    while (reader.Read(&frame)) {
    }
    FAIL() << "expected InputError for " << path;
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.rfind(path + ": ", 0), 0u) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
}

TEST(VideoReader, RealVp9ClipHas230FramesOf1768x994At30Fps) {
  const std::string path =
      std::string(COPLANAR_TEST_DATA_DIR) + "/video/sports2d_demo.mp4";
  VideoReader reader(path);
  EXPECT_EQ(reader.codec_name(), "vp9");
  EXPECT_EQ(reader.width(), 1768);
  EXPECT_EQ(reader.height(), 994);
  EXPECT_NEAR(reader.fps(), 30.0, 1e-6);
  EXPECT_EQ(reader.frame_count(), 230);
  VideoFrame frame;
  int n = 0;
  double last_time = -1;
  long rss_after_warmup_kb = 0;
  while (reader.Read(&frame)) {
    if (n == 30) rss_after_warmup_kb = PeakRssKb();
    ASSERT_EQ(frame.bgr.cols, 1768);
    ASSERT_EQ(frame.bgr.rows, 994);
    EXPECT_EQ(frame.index, n);
    EXPECT_GT(frame.time_s, last_time);
    last_time = frame.time_s;
    ++n;
  }
  EXPECT_EQ(n, 230);
  EXPECT_NEAR(last_time, 229 / 30.0, 1e-3);
  EXPECT_EQ(reader.decode_errors(), 0);
  // Streaming: 200 more frames (5 MB each in BGR) do not grow the peak.
  EXPECT_LT(PeakRssKb() - rss_after_warmup_kb, kStreamingGrowthKb);
  // The picture is not blank: a real scene has contrast.
  cv::Scalar mean, sd;
  cv::meanStdDev(frame.bgr, mean, sd);
  EXPECT_GT(sd[1], 10.0);
}

struct CodecCase {
  const char* encoder;
  const char* file;
  double max_error;
  const char* decoder;
};
void PrintTo(const CodecCase& c, std::ostream* os) { *os << c.encoder; }

class VideoReaderCodec : public ::testing::TestWithParam<CodecCase> {};

TEST_P(VideoReaderCodec, DecodesWhatFfmpegEncodes) {
  const CodecCase c = GetParam();
  testing::TempDir dir("vr");
  VideoWriterOptions options;
  options.codec = c.encoder;
  options.crf = 10;
  const std::string path = WriteClip(dir / c.file, 8, 160, 120, options);
  VideoReader reader(path);
  EXPECT_EQ(reader.codec_name(), c.decoder);
  VideoFrame frame;
  int n = 0;
  while (reader.Read(&frame)) {
    EXPECT_LT(testing::MeanAbsDiff(frame.bgr, testing::TestFrame(160, 120, n)),
              c.max_error)
        << c.encoder << " frame " << n;
    EXPECT_NEAR(frame.time_s, n / 30.0, kContainerTimeTol);
    ++n;
  }
  EXPECT_EQ(n, 8);
}

INSTANTIATE_TEST_SUITE_P(
    Codecs, VideoReaderCodec,
    ::testing::Values(CodecCase{"libx264", "a.mp4", 3.0, "h264"},
                      CodecCase{"mpeg4", "a.avi", kLossyMeanAbsError, "mpeg4"},
                      CodecCase{"mjpeg", "a.avi", kLossyMeanAbsError, "mjpeg"},
                      CodecCase{"ffv1", "a.mkv", kLosslessMeanAbsError, "ffv1"},
                      CodecCase{"libvpx-vp9", "a.webm", kLossyMeanAbsError,
                                "vp9"}),
    [](const auto& info) {
      std::string name = info.param.encoder;
      for (char& ch : name) {
        if (!isalnum(static_cast<unsigned char>(ch))) ch = '_';
      }
      return name;
    });

TEST(VideoReader, HonoursRotationMetadata) {
  testing::TempDir dir("vr");
  VideoWriterOptions options;
  options.rotation_deg = 90;
  const std::string path = WriteClip(dir / "rot.mp4", 3, 160, 120, options);
  {
    VideoReader reader(path);
    EXPECT_EQ(reader.rotation_deg(), 90);
    EXPECT_EQ(reader.width(), 120);
    EXPECT_EQ(reader.height(), 160);
    VideoFrame frame;
    ASSERT_TRUE(reader.Read(&frame));
    ASSERT_EQ(frame.bgr.cols, 120);
    ASSERT_EQ(frame.bgr.rows, 160);
    cv::Mat expected;
    cv::rotate(testing::TestFrame(160, 120, 0), expected,
               cv::ROTATE_90_CLOCKWISE);
    EXPECT_LT(testing::MeanAbsDiff(frame.bgr, expected), 3.0);
  }
  VideoReaderOptions raw;
  raw.apply_rotation = false;
  VideoReader reader(path, raw);
  EXPECT_EQ(reader.rotation_deg(), 0);
  EXPECT_EQ(reader.width(), 160);
}

TEST(VideoReader, ReusesTheBufferUnlessTheCallerKeepsIt) {
  testing::TempDir dir("vr");
  const std::string path = WriteClip(dir / "a.mp4", 3, 160, 120);
  VideoReader reader(path);
  VideoFrame frame;
  ASSERT_TRUE(reader.Read(&frame));
  cv::Mat kept = frame.bgr;  // shares the buffer
  const cv::Mat copy = kept.clone();
  ASSERT_TRUE(reader.Read(&frame));
  EXPECT_NE(kept.data, frame.bgr.data);
  EXPECT_EQ(testing::MeanAbsDiff(kept, copy), 0.0);  // not overwritten
  const uchar* data = frame.bgr.data;
  ASSERT_TRUE(reader.Read(&frame));
  EXPECT_EQ(frame.bgr.data, data);  // unshared: reused
}

TEST(VideoReader, ThreadCountDoesNotChangeThePixels) {
  testing::TempDir dir("vr");
  const std::string path = WriteClip(dir / "a.mp4", 6, 160, 120);
  VideoReaderOptions one;
  one.threads = 1;
  VideoReaderOptions four;
  four.threads = 4;
  VideoReader a(path, one), b(path, four);
  VideoFrame fa, fb;
  int n = 0;
  while (a.Read(&fa)) {
    ASSERT_TRUE(b.Read(&fb));
    EXPECT_EQ(testing::MeanAbsDiff(fa.bgr, fb.bgr), 0.0);
    ++n;
  }
  EXPECT_FALSE(b.Read(&fb));
  EXPECT_EQ(n, 6);
}

TEST(VideoReader, PrefetchDoesNotChangeFramesOrTimes) {
  testing::TempDir dir("vr");
  const std::string path = WriteClip(dir / "a.mp4", 12, 160, 120);
  VideoReaderOptions inline_decode;
  inline_decode.prefetch_frames = 0;
  VideoReaderOptions deep;
  deep.prefetch_frames = 8;
  VideoReader a(path, inline_decode), b(path), c(path, deep);
  VideoFrame fa, fb, fc;
  int n = 0;
  while (a.Read(&fa)) {
    ASSERT_TRUE(b.Read(&fb));
    ASSERT_TRUE(c.Read(&fc));
    EXPECT_EQ(fb.index, fa.index);
    EXPECT_EQ(fc.index, fa.index);
    EXPECT_DOUBLE_EQ(fb.time_s, fa.time_s);
    EXPECT_DOUBLE_EQ(fc.time_s, fa.time_s);
    EXPECT_EQ(testing::MeanAbsDiff(fa.bgr, fb.bgr), 0.0);
    EXPECT_EQ(testing::MeanAbsDiff(fa.bgr, fc.bgr), 0.0);
    ++n;
  }
  EXPECT_FALSE(b.Read(&fb));
  EXPECT_FALSE(c.Read(&fc));
  EXPECT_EQ(n, 12);
  EXPECT_EQ(b.frames_read(), 12);
}

TEST(VideoReader, ClosingMidStreamStopsThePrefetchThread) {
  testing::TempDir dir("vr");
  const std::string path = WriteClip(dir / "a.mp4", 40, 160, 120);
  for (int i = 0; i < 3; ++i) {
    VideoReader reader(path);  // the decoder thread is blocked on a full queue
    VideoFrame frame;
    ASSERT_TRUE(reader.Read(&frame));
    EXPECT_EQ(frame.index, 0);
  }  // destruction joins it (a hang here fails the ctest timeout)
  VideoReader unread(path);  // no Read(): no thread was started
  EXPECT_EQ(unread.frames_read(), 0);
}

TEST(VideoReader, MissingFileIsInputErrorNamingIt) {
  testing::TempDir dir("vr");
  ExpectInputErrorNaming(dir / "missing.mp4");
}

TEST(VideoReader, TextFileNamedMp4IsInputError) {
  testing::TempDir dir("vr");
  testing::WriteText(dir / "notes.mp4", "this is not a video\n");
  ExpectInputErrorNaming(dir / "notes.mp4");
}

TEST(VideoReader, ZeroByteFileIsInputError) {
  testing::TempDir dir("vr");
  testing::WriteText(dir / "empty.mp4", "");
  ExpectInputErrorNaming(dir / "empty.mp4");
}

TEST(VideoReader, FolderIsInputError) {
  testing::TempDir dir("vr");
  fs::create_directories(dir / "clip.mp4");
  ExpectInputErrorNaming(dir / "clip.mp4");
}

TEST(VideoReader, TruncatedMp4IsInputError) {
  testing::TempDir dir("vr");
  const std::string path = WriteClip(dir / "a.mp4", 20, 160, 120);
  fs::resize_file(path, fs::file_size(path) / 2);  // index (moov) is lost
  ExpectInputErrorNaming(path);
}

TEST(VideoReader, TruncatedFaststartMp4EndsWithInputError) {
  testing::TempDir dir("vr");
  VideoWriterOptions options;
  options.faststart = true;  // index first: truncation cuts the frame data
  const std::string path = WriteClip(dir / "a.mp4", 20, 160, 120, options);
  fs::resize_file(path, fs::file_size(path) / 2);
  // The error is raised on the prefetch thread and must reach Read().
  for (int prefetch : {0, 2, 8}) {
    VideoReaderOptions reader_options;
    reader_options.prefetch_frames = prefetch;
    ExpectInputErrorNaming(path, reader_options);
  }
}

}  // namespace
}  // namespace coplanar
