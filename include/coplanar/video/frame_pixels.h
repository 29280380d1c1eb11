#pragma once
// A decoded frame's BGR pixels made on demand: the decoder's YUV planes are
// converted only in the regions a reader asks for (the detector's search
// windows), not the whole frame. The pixels are those VideoReader::Read()
// gives (the same libswscale conversion).
#include <cstdint>
#include <functional>
#include <memory>
#include <opencv2/core.hpp>

namespace coplanar {

class FramePixels {
 public:
  FramePixels() = default;
  // Wraps a BGR image (CV_8UC3), all of it valid; shares its buffer.
  explicit FramePixels(cv::Mat bgr);

  bool empty() const { return width() == 0; }
  int width() const;   // pixels
  int height() const;  // pixels
  // The frame's BGR image (its full size, CV_8UC3) with every pixel of
  // `rect` (clipped to the frame) valid. Pixels outside the rectangles
  // asked for so far hold stale values. The Mat stays the same object for
  // the frame; later calls only convert more of it.
  const cv::Mat& Bgr(const cv::Rect& rect);
  // The whole frame.
  const cv::Mat& Bgr();
  // Fraction of the frame's pixels converted so far, 0..1 (1 for a
  // wrapped image).
  double converted_fraction() const;

  // The decoder's planes of a frame converted by regions (planar 4:2:0:
  // luma, then chroma at half the width and height); false otherwise (a
  // wrapped image, or a format converted whole).
  struct Yuv420 {
    const std::uint8_t* y = nullptr;
    const std::uint8_t* u = nullptr;
    const std::uint8_t* v = nullptr;
    int y_stride = 0, u_stride = 0, v_stride = 0;  // bytes per row
  };
  bool Planes(Yuv420* planes) const;
  // With Planes(): identifies the frame's YUV -> BGR conversion (pixel
  // format, colour matrix, range); frames with the same key give the
  // same BGR for the same (Y, U, V).
  long colour_key() const;
  // With Planes(): every colour of the conversion, as libswscale gives
  // it for this frame: visit(u, v, bgr, luma) for each chroma pair, `bgr`
  // the 256 BGR triplets of luma 0..255 in the order luma[0..255] gives
  // (16.7 M pixels converted: ~10 ms).
  void ForEachColour(
      const std::function<void(int u, int v, const std::uint8_t* bgr,
                               const std::uint8_t* luma)>& visit) const;

  // The decoded frame behind it (private to the video module).
  struct Source;

 private:
  friend class VideoReader;
  std::shared_ptr<Source> source_;
  cv::Mat bgr_;
  long converted_px_ = 0;
};

}  // namespace coplanar
