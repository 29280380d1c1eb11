#include "coplanar/detect/detector.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "coplanar/core/error.h"
#include "detector_impl.h"

namespace coplanar {
namespace detection {

bool HueInRange(const HsvRange& range, int margin, int h) {
  int lo = range.hue_min - margin;
  int hi = range.hue_max + margin;
  if (range.hue_min <= range.hue_max) {
    if (hi - lo >= 180) return true;
    // Normalise h into [lo, lo + 180).
    int hh = h;
    while (hh < lo) hh += 180;
    while (hh >= lo + 180) hh -= 180;
    return hh <= hi;
  }
  // Wrapping range: [hue_min, 180] U [0, hue_max].
  return h >= lo || h <= hi;
}

}  // namespace detection

namespace {

using detection::kLutBits;
using detection::kLutShift;
using detection::kMaxLegs;

[[noreturn]] void BadOption(const std::string& field, double value,
                            const std::string& need) {
  ThrowBadOption("DetectOptions." + field, value, need);
}

}  // namespace

const char* ToString(CentroidWeighting weighting) {
  return weighting == CentroidWeighting::kMask ? "mask" : "intensity";
}

CentroidWeighting CentroidWeightingFromString(const std::string& name,
                                              const std::string& what) {
  if (name == "intensity") return CentroidWeighting::kIntensity;
  if (name == "mask") return CentroidWeighting::kMask;
  throw InputError(what + ": unknown centroid weighting '" + name +
                   "' (intensity|mask)");
}

void DetectOptions::Check() const {
  if (coarse_step < 0 || coarse_step > 16) {
    BadOption("coarse_step", coarse_step, "need 0 (auto) .. 16");
  }
  if (!(min_area_fraction > 0) || min_area_fraction > 1) {
    BadOption("min_area_fraction", min_area_fraction, "need 0 < f <= 1");
  }
  if (!(max_area_fraction >= 1) || max_area_fraction > 10) {
    BadOption("max_area_fraction", max_area_fraction, "need 1 <= f <= 10");
  }
  if (!(min_circularity >= 0) || min_circularity >= 1) {
    BadOption("min_circularity", min_circularity, "need 0 <= c < 1");
  }
  if (!(max_asymmetry <= 10) || std::isnan(max_asymmetry)) {
    BadOption("max_asymmetry", max_asymmetry, "need <= 10 (<= 0 disables)");
  }
  if (!(max_edge_deficit_px <= 10) || std::isnan(max_edge_deficit_px)) {
    BadOption("max_edge_deficit_px", max_edge_deficit_px,
              "need <= 10 px (<= 0 disables)");
  }
  if (hue_margin < 0 || hue_margin > 45) {
    BadOption("hue_margin", hue_margin, "need 0 .. 45");
  }
  if (!(weight_floor >= 0) || weight_floor >= 1) {
    BadOption("weight_floor", weight_floor, "need 0 <= f < 1");
  }
  if (!(min_visible_arc_deg >= 30) || min_visible_arc_deg > 360) {
    BadOption("min_visible_arc_deg", min_visible_arc_deg, "need 30 .. 360");
  }
  if (!(max_partial_sd_fraction > 0)) {
    BadOption("max_partial_sd_fraction", max_partial_sd_fraction, "need > 0");
  }
  if (!(max_partial_cover > 0) || max_partial_cover > 1) {
    BadOption("max_partial_cover", max_partial_cover, "need 0 < c <= 1");
  }
  if (!(fit_edge_deficit_px >= 0) || fit_edge_deficit_px > 10) {
    BadOption("fit_edge_deficit_px", fit_edge_deficit_px, "need 0 .. 10 px");
  }
  if (refine_margin_px < 1 || refine_margin_px > 50) {
    BadOption("refine_margin_px", refine_margin_px, "need 1 .. 50");
  }
}

void BgrToHsv(int b, int g, int r, int* h, int* s, int* v) {
  const int vmax = std::max(b, std::max(g, r));
  const int vmin = std::min(b, std::min(g, r));
  const int diff = vmax - vmin;
  *v = vmax;
  *s = vmax == 0 ? 0 : (255 * diff + vmax / 2) / vmax;
  if (diff == 0) {
    *h = 0;
    return;
  }
  double hue;
  if (vmax == r) {
    hue = 60.0 * (g - b) / diff;
  } else if (vmax == g) {
    hue = 120.0 + 60.0 * (b - r) / diff;
  } else {
    hue = 240.0 + 60.0 * (r - g) / diff;
  }
  if (hue < 0) hue += 360.0;
  int hh = static_cast<int>(hue * 0.5 + 0.5);
  if (hh >= 180) hh -= 180;
  *h = hh;
}

MarkerDetector::MarkerDetector(const MarkerSet& markers,
                               const DetectOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  markers.Check("marker set");
  if (markers.legs.size() > static_cast<size_t>(kMaxLegs)) {
    throw InputError("marker set: at most 8 legs are supported");
  }
  Impl& m = *impl_;
  m.markers = markers;
  m.options = options;
  m.step =
      options.coarse_step > 0
          ? options.coarse_step
          : std::clamp(static_cast<int>(0.7 * markers.min_radius_px), 1, 4);
  m.min_area = options.min_area_fraction * M_PI * markers.min_radius_px *
               markers.min_radius_px;
  m.max_area = options.max_area_fraction * M_PI * markers.max_radius_px *
               markers.max_radius_px;
  m.lut.assign(size_t{1} << (3 * kLutBits), 0);
  // A bin is in a leg's range when its centre or any corner is: the coarse
  // scan finds a superset that the exact full-resolution test then trims.
  const int width = 1 << kLutShift;
  for (int bi = 0; bi < (1 << kLutBits); ++bi) {
    for (int gi = 0; gi < (1 << kLutBits); ++gi) {
      for (int ri = 0; ri < (1 << kLutBits); ++ri) {
        std::uint8_t bits = 0;
        for (int k = 0; k < 9; ++k) {
          const int b =
              (bi << kLutShift) + (k == 8 ? width / 2 : (k & 1) * (width - 1));
          const int g = (gi << kLutShift) +
                        (k == 8 ? width / 2 : ((k >> 1) & 1) * (width - 1));
          const int r = (ri << kLutShift) +
                        (k == 8 ? width / 2 : ((k >> 2) & 1) * (width - 1));
          int h, s, v;
          BgrToHsv(b, g, r, &h, &s, &v);
          for (size_t l = 0; l < markers.legs.size(); ++l) {
            if (markers.legs[l].colour.Contains(h, s, v)) bits |= 1u << l;
          }
        }
        m.lut[(bi << (2 * kLutBits)) | (gi << kLutBits) | ri] = bits;
      }
    }
  }
}

MarkerDetector::~MarkerDetector() = default;
const MarkerSet& MarkerDetector::markers() const { return impl_->markers; }
const DetectOptions& MarkerDetector::options() const { return impl_->options; }
int MarkerDetector::coarse_step() const { return impl_->step; }

std::vector<Detection> MarkerDetector::Detect(
    const cv::Mat& bgr, const std::vector<SearchWindow>* windows,
    DetectStats* stats) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("MarkerDetector::Detect: need a CV_8UC3 image");
  }
  FramePixels pixels(bgr);
  return Detect(&pixels, windows, stats);
}

std::vector<Detection> MarkerDetector::Detect(
    FramePixels* pixels, const std::vector<SearchWindow>* windows,
    DetectStats* stats) const {
  if (!pixels || pixels->empty()) {
    throw std::invalid_argument("MarkerDetector::Detect: empty frame");
  }
  std::vector<Detection> out;
  const cv::Rect image(0, 0, pixels->width(), pixels->height());
  if (!windows) {
    const unsigned all = (1u << impl_->markers.legs.size()) - 1;
    impl_->CoarseScan(pixels, image, all, 0.0, {}, &out, stats);
  } else {
    for (const SearchWindow& w : *windows) {
      if (w.leg < 0 || w.leg >= static_cast<int>(impl_->markers.legs.size())) {
        throw std::invalid_argument("SearchWindow: leg out of range");
      }
      const cv::Rect r = w.rect & image;
      if (r.empty()) continue;
      const Impl::FitZone zone{w.fit_centre, w.fit_whole_px};
      impl_->CoarseScan(pixels, r, 1u << w.leg, w.radius_px, zone, &out, stats);
    }
  }
  std::sort(out.begin(), out.end(), [](const Detection& a, const Detection& b) {
    return a.leg != b.leg ? a.leg < b.leg : a.pixel.y() < b.pixel.y();
  });
  return out;
}

std::vector<Detection> DetectMarkers(const cv::Mat& bgr,
                                     const MarkerSet& markers,
                                     const DetectOptions& options,
                                     const std::vector<SearchWindow>* windows) {
  // Cache the last detector per thread: building the table costs a few ms.
  thread_local std::unique_ptr<MarkerDetector> cached;
  thread_local std::string cached_key;
  std::ostringstream key;
  key << markers.min_radius_px << ' ' << markers.max_radius_px;
  for (const LegMarkers& l : markers.legs) {
    const HsvRange& c = l.colour;
    key << ' ' << c.hue_min << ' ' << c.hue_max << ' ' << c.saturation_min
        << ' ' << c.saturation_max << ' ' << c.value_min << ' ' << c.value_max;
  }
  key << '|' << options.coarse_step << ' ' << options.min_area_fraction << ' '
      << options.max_area_fraction << ' ' << options.min_circularity << ' '
      << options.max_asymmetry << ' ' << options.max_edge_deficit_px << ' '
      << static_cast<int>(options.weighting) << ' ' << options.hue_margin << ' '
      << options.weight_floor << ' ' << options.reject_border << ' '
      << options.refine_margin_px << ' ' << options.fit_partial << ' '
      << options.min_visible_arc_deg << ' ' << options.fit_edge_deficit_px
      << ' ' << options.max_partial_cover << ' '
      << options.max_partial_sd_fraction;
  if (!cached || cached_key != key.str()) {
    cached = std::make_unique<MarkerDetector>(markers, options);
    cached_key = key.str();
  }
  return cached->Detect(bgr, windows);
}

}  // namespace coplanar
