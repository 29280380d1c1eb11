#pragma once
// Private to src/video: what a FramePixels made by VideoReader holds.
#include <cstdint>
#include <memory>
#include <vector>

#include "bgr_converter.h"
#include "coplanar/video/frame_pixels.h"
#include "ffmpeg_util.h"

namespace coplanar {

struct FramePixels::Source {
  // Tiles converted as a unit: 64 columns (a multiple of
  // BgrConverter::kRegionAlign) by 16 rows (even: a chroma row pair).
  static constexpr int kTileWidth = 64;
  static constexpr int kTileHeight = 16;
  static_assert(kTileWidth % BgrConverter::kRegionAlign == 0);
  static_assert(kTileHeight % 2 == 0);

  ffmpeg::FramePtr frame;                   // the decoded YUV frame
  std::shared_ptr<BgrConverter> converter;  // the reader's
  int tiles_x = 0, tiles = 0;      // 0 tiles: converted whole on demand
  std::vector<std::uint8_t> done;  // per tile, row-major
  int done_tiles = 0;
  bool all_done = false;
};

}  // namespace coplanar
