#include "bgr_converter.h"

#include <algorithm>
#include <opencv2/core/utility.hpp>

#include "coplanar/core/error.h"

extern "C" {
#include <libavutil/pixdesc.h>
}

namespace coplanar {
namespace {

// Pixels libswscale's converter may write past a row's end (a 16-pixel
// block less one), with a margin.
constexpr int kSparePixels = 32;

int ColourRange(const AVFrame* frame) {
  return frame->color_range == AVCOL_RANGE_JPEG ||
                 frame->format == AV_PIX_FMT_YUVJ420P ||
                 frame->format == AV_PIX_FMT_YUVJ422P ||
                 frame->format == AV_PIX_FMT_YUVJ444P
             ? 1
             : 0;
}

}  // namespace

SwsContext* BgrConverter::MakeContext(const AVFrame* frame, int width,
                                      int rows) const {
  const AVPixelFormat format = static_cast<AVPixelFormat>(frame->format);
  SwsContext* ctx =
      sws_getContext(width, rows, format, width, rows, AV_PIX_FMT_BGR24,
                     SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (!ctx) {
    const char* name = av_get_pix_fmt_name(format);
    ThrowInputError(path_, std::string("cannot convert pixel format ") +
                               (name ? name : "unknown") + " to BGR");
  }
  int* inv_table = nullptr;
  int* table = nullptr;
  int src_range = 0, dst_range = 0, brightness = 0, contrast = 0,
      saturation = 0;
  if (sws_getColorspaceDetails(ctx, &inv_table, &src_range, &table, &dst_range,
                               &brightness, &contrast, &saturation) >= 0) {
    sws_setColorspaceDetails(ctx, sws_getCoefficients(frame->colorspace),
                             ColourRange(frame), table, dst_range, brightness,
                             contrast, saturation);
  }
  return ctx;
}

void BgrConverter::Prepare(const AVFrame* frame) {
  const int w = frame->width, h = frame->height;
  const int space = frame->colorspace;
  const int range = ColourRange(frame);
  if (!sws_.empty() && w == w_ && h == h_ && frame->format == format_ &&
      space == space_ && range == range_) {
    return;
  }
  const AVPixFmtDescriptor* desc =
      av_pix_fmt_desc_get(static_cast<AVPixelFormat>(frame->format));
  const int align = desc ? 1 << desc->log2_chroma_h : 2;
  // Bands of >= 96 rows, at most 16; a single band for odd layouts.
  int bands = std::clamp(h / 96, 1, 16);
  if (!desc ||
      (desc->flags & (AV_PIX_FMT_FLAG_BITSTREAM | AV_PIX_FMT_FLAG_PAL)) ||
      (desc->flags & AV_PIX_FMT_FLAG_HWACCEL)) {
    bands = 1;
  }
  band_rows_.assign(1, 0);
  for (int b = 1; b < bands; ++b) {
    band_rows_.push_back((h * b / bands) / align * align);
  }
  band_rows_.push_back(h);
  sws_.clear();
  region_sws_.clear();
  for (int b = 0; b < bands; ++b) {
    sws_.emplace_back(MakeContext(frame, w, band_rows_[b + 1] - band_rows_[b]));
  }
  w_ = w, h_ = h, format_ = frame->format;
  space_ = space, range_ = range;
  chroma_shift_h_ = desc ? desc->log2_chroma_h : 1;
  planes_ =
      desc ? av_pix_fmt_count_planes(static_cast<AVPixelFormat>(frame->format))
           : 1;
}

void BgrConverter::Convert(const AVFrame* frame, cv::Mat* out) {
  Prepare(frame);
  const int w = frame->width, h = frame->height;
  cv::Mat* target = rotation_ ? &unrotated_ : out;
  if (target->u && target->u->refcount > 1) target->release();
  if (target->rows != h || target->cols != w || target->type() != CV_8UC3 ||
      !target->isContinuous()) {
    // libswscale's SIMD converter writes whole blocks of 16 pixels: at a
    // width that is not a multiple of 16 it writes up to 15 pixels past
    // each row's end, past the buffer's end on the last row (a heap
    // corruption seen at 170 pixels wide). Spare rows after the image
    // take them.
    const int spare = 1 + kSparePixels / std::max(1, w);
    *target = cv::Mat(h + spare, w, CV_8UC3).rowRange(0, h);
  }
  auto convert_band = [&](int b) {
    const int y0 = band_rows_[b], rows = band_rows_[b + 1] - y0;
    const uint8_t* src[4] = {nullptr, nullptr, nullptr, nullptr};
    for (int p = 0; p < 4 && p < planes_; ++p) {
      const int shift = (p == 1 || p == 2) ? chroma_shift_h_ : 0;
      src[p] = frame->data[p] +
               static_cast<ptrdiff_t>(y0 >> shift) * frame->linesize[p];
    }
    if (planes_ == 1 && frame->data[1]) src[1] = frame->data[1];  // palette
    uint8_t* dst[4] = {target->ptr<uint8_t>(y0), nullptr, nullptr, nullptr};
    int dst_stride[4] = {static_cast<int>(target->step[0]), 0, 0, 0};
    sws_scale(sws_[b].get(), src, frame->linesize, 0, rows, dst, dst_stride);
  };
  const int bands = static_cast<int>(sws_.size());
  if (bands == 1) {
    convert_band(0);
  } else {
    cv::parallel_for_(cv::Range(0, bands), [&](const cv::Range& r) {
      for (int b = r.start; b < r.end; ++b) convert_band(b);
    });
  }
  if (rotation_) {
    if (out->u && out->u->refcount > 1) out->release();
    const int code = rotation_ == 90    ? cv::ROTATE_90_CLOCKWISE
                     : rotation_ == 180 ? cv::ROTATE_180
                                        : cv::ROTATE_90_COUNTERCLOCKWISE;
    cv::rotate(unrotated_, *out, code);
  }
}

bool BgrConverter::CanConvertRegions(const AVFrame* frame) {
  // libswscale converts yuv420p (and its full-range twin) to BGR24 with its
  // unscaled converter (yuv2rgb: nearest chroma, per-pixel arithmetic) when
  // the slice height is even; other formats go through its filters.
  return rotation_ == 0 &&
         (frame->format == AV_PIX_FMT_YUV420P ||
          frame->format == AV_PIX_FMT_YUVJ420P) &&
         frame->width % kRegionAlign == 0 && frame->height % 2 == 0 &&
         frame->width > 0 && frame->height > 0;
}

SwsContext* BgrConverter::RegionContext(const AVFrame* frame, int width) {
  Prepare(frame);
  ffmpeg::SwsPtr& ctx = region_sws_[width];
  if (!ctx) ctx.reset(MakeContext(frame, width, frame->height));
  return ctx.get();
}

void BgrConverter::ConvertRegion(const AVFrame* frame, int x, int y, int width,
                                 int rows, cv::Mat* out) {
  SwsContext* ctx = RegionContext(frame, width);
  const uint8_t* src[4] = {
      frame->data[0] + static_cast<ptrdiff_t>(y) * frame->linesize[0] + x,
      frame->data[1] + static_cast<ptrdiff_t>(y / 2) * frame->linesize[1] +
          x / 2,
      frame->data[2] + static_cast<ptrdiff_t>(y / 2) * frame->linesize[2] +
          x / 2,
      nullptr};
  uint8_t* dst[4] = {out->ptr<uint8_t>(y) + 3 * x, nullptr, nullptr, nullptr};
  int dst_stride[4] = {static_cast<int>(out->step[0]), 0, 0, 0};
  // A slice from the context's first row: the unscaled converter writes
  // rows 0 .. rows - 1 of dst.
  sws_scale(ctx, src, frame->linesize, 0, rows, dst, dst_stride);
}

void BgrConverter::ForEachColour(
    const AVFrame* frame,
    const std::function<void(int u, int v, const std::uint8_t* bgr,
                             const std::uint8_t* luma)>& visit) {
  // One chroma value of U per image: a chroma row per V, 64 samples along
  // it whose 2x2 luma blocks hold Y = 4 cx + 2 dy + dx, so that each row
  // pair carries all 256 lumas of (U, V). 128 x 512 pixels: the region
  // converter's arithmetic (width a multiple of kRegionAlign, even height).
  constexpr int kChromaW = 64, kChromaH = 256;
  constexpr int kW = 2 * kChromaW, kH = 2 * kChromaH;
  static_assert(kW % kRegionAlign == 0);
  ffmpeg::SwsPtr ctx(MakeContext(frame, kW, kH));
  std::vector<std::uint8_t> y(kW * kH), u(kChromaW * kChromaH),
      v(kChromaW * kChromaH);
  for (int ly = 0; ly < kH; ++ly) {
    for (int lx = 0; lx < kW; ++lx) {
      y[ly * kW + lx] =
          static_cast<std::uint8_t>(4 * (lx / 2) + 2 * (ly % 2) + lx % 2);
    }
  }
  for (int cy = 0; cy < kChromaH; ++cy) {
    std::fill(v.begin() + cy * kChromaW, v.begin() + (cy + 1) * kChromaW,
              static_cast<std::uint8_t>(cy));
  }
  cv::Mat bgr(kH, kW, CV_8UC3);  // continuous: rows 2 V, 2 V + 1 adjoin
  std::uint8_t luma[256];        // of each pixel of such a row pair
  for (int k = 0; k < 256; ++k) luma[k] = y[(k / kW) * kW + k % kW];
  for (int uu = 0; uu < 256; ++uu) {
    std::fill(u.begin(), u.end(), static_cast<std::uint8_t>(uu));
    const uint8_t* src[4] = {y.data(), u.data(), v.data(), nullptr};
    const int src_stride[4] = {kW, kChromaW, kChromaW, 0};
    uint8_t* dst[4] = {bgr.data, nullptr, nullptr, nullptr};
    int dst_stride[4] = {static_cast<int>(bgr.step[0]), 0, 0, 0};
    sws_scale(ctx.get(), src, src_stride, 0, kH, dst, dst_stride);
    for (int vv = 0; vv < 256; ++vv) {
      visit(uu, vv, bgr.ptr<std::uint8_t>(2 * vv), luma);
    }
  }
}

}  // namespace coplanar
