#pragma once
// Private to src/video: a decoded frame's YUV -> BGR conversion with
// libswscale, either whole (in horizontal bands on the cores) or a region
// at a time (FramePixels, what the detector reads). Both give the same
// pixels: the region path is used only where libswscale's unscaled 4:2:0
// converter computes each pixel from its own luma and chroma samples (no
// filter across the region's sides), see CanConvertRegions().
#include <cstdint>
#include <functional>
#include <map>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "ffmpeg_util.h"

namespace coplanar {

class BgrConverter {
 public:
  // `path` names the file in error messages; `rotation` (0/90/180/270,
  // clockwise) is applied to whole frames.
  BgrConverter(std::string path, int rotation)
      : path_(std::move(path)), rotation_(rotation) {}

  // The whole frame into `out` (not shared with other Mats), rotated.
  void Convert(const AVFrame* frame, cv::Mat* out);

  // Regions of `frame` can be converted one by one into an unrotated
  // frame-sized image with the pixels Convert() gives: planar 4:2:0 (as
  // H.264 decodes), no rotation, width a multiple of kRegionAlign and
  // even height.
  bool CanConvertRegions(const AVFrame* frame);
  // Converts the columns [x, x + width) of rows [y, y + rows) of `frame`
  // into the same pixels of `out` (frame-sized CV_8UC3). x and width are
  // multiples of kRegionAlign, y and rows even.
  void ConvertRegion(const AVFrame* frame, int x, int y, int width, int rows,
                     cv::Mat* out);

  // Every (Y, U, V) converted as `frame` would be (its format, colour
  // matrix and range; CanConvertRegions(frame)): visit(u, v, bgr, luma)
  // with the 256 BGR triplets of luma 0..255 (in the order of luma[]) for
  // each chroma pair.
  void ForEachColour(
      const AVFrame* frame,
      const std::function<void(int u, int v, const std::uint8_t* bgr,
                               const std::uint8_t* luma)>& visit);

  // Region columns: a multiple of the converter's 8- and 16-pixel SIMD
  // blocks, so that no block straddles a region's side.
  static constexpr int kRegionAlign = 16;

 private:
  // (Re)makes the band contexts when the frame's geometry or colour
  // description changed; the region contexts with them.
  void Prepare(const AVFrame* frame);
  SwsContext* MakeContext(const AVFrame* frame, int width, int rows) const;
  SwsContext* RegionContext(const AVFrame* frame, int width);

  std::string path_;
  int rotation_ = 0;
  // One converter per horizontal band (fixed by the frame height, not the
  // thread count, so the pixels are the same on every machine).
  std::vector<ffmpeg::SwsPtr> sws_;
  std::vector<int> band_rows_;  // first row of each band, plus the end
  // Region contexts by width (frame height: a region is a slice from its
  // first row).
  std::map<int, ffmpeg::SwsPtr> region_sws_;
  int w_ = 0, h_ = 0, format_ = -1, space_ = -1, range_ = -1;
  int chroma_shift_h_ = 1, planes_ = 3;
  cv::Mat unrotated_;  // conversion target when a rotation is applied
};

}  // namespace coplanar
