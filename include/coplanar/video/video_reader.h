#pragma once
// Streaming video decoding on libavformat/libavcodec/libswscale: any
// container and codec the system's FFmpeg decodes, one BGR frame at a time
// (memory does not grow with the clip's length).
#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "coplanar/video/frame_pixels.h"

namespace coplanar {

struct VideoReaderOptions {
  // Decoder threads; 0 = automatic: FFmpeg's choice (cores + 1), or one per
  // core when prefetching (the prefetch thread takes the extra one's place).
  int threads = 0;
  bool apply_rotation = true;  // honour the display-matrix (rotation) metadata
  // Frames a background thread decodes ahead of Read() (bounded memory:
  // this many YUV frames); the caller's BGR conversion then overlaps
  // decoding. 0 = decode on the caller's thread. Same frames either way.
  int prefetch_frames = 4;
  // A file whose container promises more frames than decode (a cut or
  // damaged file) is an InputError when more than truncated_tolerance_frames
  // are missing; with allow_truncated it is read with a warning instead
  // (the warning `coplanar probe --count` prints).
  bool allow_truncated = false;
  int truncated_tolerance_frames = 3;  // frames; a few edit-list frames
  // Read() leaves VideoFrame::bgr empty and hands the decoded frame to
  // VideoFrame::pixels, which converts only the regions asked for (same
  // pixels). What the detector's pass reads: it looks at a few windows.
  bool bgr_on_demand = false;
};

struct VideoFrame {
  cv::Mat bgr;  // 8-bit BGR, width() x height() (rotated when applied)
  // With VideoReaderOptions::bgr_on_demand: the frame, converted to BGR
  // where asked (empty otherwise).
  FramePixels pixels;
  int index = -1;     // 0-based decode order index of the frame
  double time_s = 0;  // presentation time, seconds from the stream's start
};

class VideoReader {
 public:
  // Opens the first (best) video stream of `path`. Throws InputError
  // "PATH: problem" when the file is missing, empty, not a video, or has no
  // decoder.
  explicit VideoReader(const std::string& path,
                       const VideoReaderOptions& options = {});
  ~VideoReader();
  VideoReader(const VideoReader&) = delete;
  VideoReader& operator=(const VideoReader&) = delete;
  VideoReader(VideoReader&&) noexcept;
  VideoReader& operator=(VideoReader&&) noexcept;

  // Decodes the next frame into `frame`; false at the end of the stream.
  // frame->bgr's buffer is reused when it is not shared with another Mat.
  // Corrupt packets are skipped with a warning; a read error, a file that
  // ends before any frame decodes, or one that ends more than a few frames
  // before the container's count (unless allow_truncated), throws
  // InputError naming the file.
  bool Read(VideoFrame* frame);

  int width() const;          // pixels, after rotation
  int height() const;         // pixels, after rotation
  double fps() const;         // average frame rate; 0 when unknown
  long frame_count() const;   // from the container; estimate, -1 if unknown
  double duration_s() const;  // container duration; 0 when unknown
  int rotation_deg() const;   // clockwise rotation applied (0/90/180/270)
  std::string codec_name() const;  // e.g. "h264", "vp9"
  int frames_read() const;         // frames returned by Read() so far
  int decode_errors() const;       // packets the decoder rejected so far
  // After the last frame: the container's exact count exceeded the frames
  // decoded (the warning was given).
  bool truncated() const;
  const std::string& path() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coplanar
