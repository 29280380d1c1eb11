#include "coplanar/video/frame_pixels.h"

#include <algorithm>

#include "frame_pixels_source.h"

namespace coplanar {

FramePixels::FramePixels(cv::Mat bgr) : bgr_(std::move(bgr)) {
  converted_px_ = static_cast<long>(bgr_.total());
}

int FramePixels::width() const {
  return source_ ? source_->frame->width : bgr_.cols;
}
int FramePixels::height() const {
  return source_ ? source_->frame->height : bgr_.rows;
}

double FramePixels::converted_fraction() const {
  const long total = static_cast<long>(width()) * height();
  return total > 0 ? static_cast<double>(converted_px_) / total : 0.0;
}

bool FramePixels::Planes(Yuv420* planes) const {
  if (!source_ || !source_->tiles) return false;
  const AVFrame* f = source_->frame.get();
  planes->y = f->data[0];
  planes->u = f->data[1];
  planes->v = f->data[2];
  planes->y_stride = f->linesize[0];
  planes->u_stride = f->linesize[1];
  planes->v_stride = f->linesize[2];
  return true;
}

long FramePixels::colour_key() const {
  if (!source_) return -1;
  const AVFrame* f = source_->frame.get();
  const bool full =
      f->color_range == AVCOL_RANGE_JPEG || f->format == AV_PIX_FMT_YUVJ420P;
  return (static_cast<long>(f->format) << 16) |
         (static_cast<long>(f->colorspace) << 1) | (full ? 1 : 0);
}

void FramePixels::ForEachColour(
    const std::function<void(int u, int v, const std::uint8_t* bgr,
                             const std::uint8_t* luma)>& visit) const {
  if (!source_ || !source_->tiles) return;
  source_->converter->ForEachColour(source_->frame.get(), visit);
}

const cv::Mat& FramePixels::Bgr() {
  return Bgr(cv::Rect(0, 0, width(), height()));
}

const cv::Mat& FramePixels::Bgr(const cv::Rect& asked) {
  if (!source_ || source_->all_done) return bgr_;
  Source& s = *source_;
  const int w = s.frame->width, h = s.frame->height;
  const cv::Rect rect = asked & cv::Rect(0, 0, w, h);
  if (rect.empty()) return bgr_;
  if (!s.tiles) {
    // Not convertible by regions: the whole frame at the first request.
    s.converter->Convert(s.frame.get(), &bgr_);
    s.all_done = true;
    converted_px_ = static_cast<long>(w) * h;
    return bgr_;
  }
  if (rect.width == w && rect.height == h && s.done_tiles == 0) {
    // All of it at once: in bands on the cores.
    s.converter->Convert(s.frame.get(), &bgr_);
    s.all_done = true;
    converted_px_ = static_cast<long>(w) * h;
    return bgr_;
  }
  const int tx0 = rect.x / Source::kTileWidth;
  const int tx1 = (rect.br().x - 1) / Source::kTileWidth;
  const int ty0 = rect.y / Source::kTileHeight;
  const int ty1 = (rect.br().y - 1) / Source::kTileHeight;
  for (int ty = ty0; ty <= ty1; ++ty) {
    std::uint8_t* done = &s.done[static_cast<size_t>(ty) * s.tiles_x];
    const int y = ty * Source::kTileHeight;
    const int rows = std::min(Source::kTileHeight, h - y);
    // Runs of tiles not yet converted, one libswscale call each.
    for (int tx = tx0; tx <= tx1;) {
      if (done[tx]) {
        ++tx;
        continue;
      }
      int end = tx;
      while (end + 1 <= tx1 && !done[end + 1]) ++end;
      const int x = tx * Source::kTileWidth;
      const int cols = std::min((end + 1) * Source::kTileWidth, w) - x;
      s.converter->ConvertRegion(s.frame.get(), x, y, cols, rows, &bgr_);
      converted_px_ += static_cast<long>(cols) * rows;
      for (int k = tx; k <= end; ++k) done[k] = 1;
      s.done_tiles += end - tx + 1;
      tx = end + 1;
    }
  }
  if (s.done_tiles == s.tiles) s.all_done = true;
  return bgr_;
}

}  // namespace coplanar
