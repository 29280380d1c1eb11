#pragma once
// H.264 (libx264, yuv420p) into MP4 (other encoders and containers on
// request, e.g. for tests: mpeg4, mjpeg, ffv1 into .avi/.mkv). The file is
// written under a temporary name beside `path` and renamed to `path` only by
// Close(), so a failed or abandoned encode never leaves a half-written file
// under the final name.
#include <memory>
#include <opencv2/core.hpp>
#include <string>

namespace coplanar {

struct VideoWriterOptions {
  int crf = 18;  // x264 constant rate factor, 0..51 (0 = lossless)
  std::string preset = "veryfast";  // x264 preset (ultrafast .. placebo)
  // Encoder name. When it is missing, the writer falls back (with a
  // warning) to another H.264 encoder, then to MPEG-4 part 2.
  std::string codec = "libx264";
  // Encoder threads; 0 = automatic. A fixed count makes x264's output
  // byte-identical across machines with different core counts.
  int threads = 0;
  bool faststart = false;  // move the index (moov) to the front on Close()
  // Container: "" = from the file name's extension (.mp4 .mov .mkv .avi),
  // MP4 when unknown. Any FFmpeg muxer name works ("matroska", "avi", ...).
  std::string container;
  // Display-matrix metadata: clockwise rotation a player applies (0, 90,
  // 180, 270). The pixels are stored as given.
  int rotation_deg = 0;
  void Check() const;  // throws InputError naming the bad field
};

class VideoWriter {
 public:
  // Throws InputError naming `path` when it cannot be created, or when the
  // size is not even (yuv420p) or fps <= 0.
  VideoWriter(const std::string& path, int width, int height, double fps,
              const VideoWriterOptions& options = {});
  // Without Close(): the temporary file is removed, `path` is untouched.
  ~VideoWriter();
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // `bgr` must be CV_8UC3 of the writer's size (throws std::invalid_argument).
  void Write(const cv::Mat& bgr);
  // Flushes the encoder, writes the trailer, renames the temporary file to
  // `path`. Idempotent.
  void Close();

  const std::string& path() const;
  std::string encoder_name() const;  // the encoder actually used
  long frames_written() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coplanar
