#include "coplanar/detect/detector.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <sstream>

#include "coplanar/core/error.h"
#include "coplanar/detect/circle_fit.h"
#include "coplanar/detect/disc_fit.h"

namespace coplanar {
namespace {

constexpr int kLutBits = 5;  // 32 KiB table: stays in the L1 cache
constexpr int kLutShift = 8 - kLutBits;
constexpr int kMaxLegs = 8;

inline int LutIndex(int b, int g, int r) {
  return ((b >> kLutShift) << (2 * kLutBits)) | ((g >> kLutShift) << kLutBits) |
         (r >> kLutShift);
}

// Hue test only, with the range widened by `margin` (wrap-around aware).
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

[[noreturn]] void BadOption(const std::string& field, double value,
                            const std::string& need) {
  ThrowBadOption("DetectOptions." + field, value, need);
}

// Sectors of the outline test (22.5 deg each) and the windows compared.
constexpr int kSectors = 16;
constexpr int kMinWindow = 3;  // 67.5 deg
constexpr int kMaxWindow = 6;  // 135 deg

// tan(22.5 deg), and cos / sin of 22.5 deg and 45 deg.
constexpr double kTan22 = 0.41421356237309503;
constexpr double kCos22 = 0.92387953251128674;
constexpr double kSin22 = 0.38268343236508978;
constexpr double kCos45 = 0.70710678118654757;

// Sector of direction (dx, dy) as floor((atan2(dy, dx) + pi) / 22.5 deg),
// without atan2: the bin q of the direction folded into the first quadrant
// (0..3), then the quadrant.
inline int SectorOf(double dx, double dy) {
  const double ax = std::abs(dx), ay = std::abs(dy);
  const int q = ay < kTan22 * ax ? 0 : ay < ax ? 1 : ax > kTan22 * ay ? 2 : 3;
  if (dy >= 0) return dx >= 0 ? 8 + q : 15 - q;
  return dx < 0 ? q : 7 - q;
}

// Distance of folded (ax, ay) to the nearer of the two rays bounding its
// bin q (at 22.5 q and 22.5 (q + 1) deg).
inline double BoundaryDistance(double ax, double ay) {
  const double d0 = ay;                                   // 0 deg
  const double d1 = std::abs(ax * kSin22 - ay * kCos22);  // 22.5 deg
  const double d2 = std::abs(ax - ay) * kCos45;           // 45 deg
  const double d3 = std::abs(ax * kCos22 - ay * kSin22);  // 67.5 deg
  const double d4 = ax;                                   // 90 deg
  return std::min(std::min(std::min(d0, d1), std::min(d2, d3)), d4);
}

}  // namespace

double PositionSd(double weight_noise, double free_moment, double m0,
                  double radius) {
  if (!(m0 > 0) || !(radius > 0)) return NAN;
  // Per-axis sd of the weighted centroid sum(w x) / m0 when each free
  // weight has sd `weight_noise`: sqrt(sum over free samples of dx^2 (or
  // dy^2, half of dx^2 + dy^2 on average)) * noise / m0. (The interior's
  // chroma spread in H.264 clips also holds slow variation -- light
  // gradient, ringing -- that moves the centroid less; taken as
  // independent noise, the sd is about right: sd_px against the errors of
  // the track_video_test clips.)
  const double noise =
      weight_noise * std::sqrt(std::max(0.0, 0.5 * free_moment)) / m0;
  // What noise does not explain: the edge's quantisation and the codec's
  // chroma rounding, about kEdgeNoisePx of edge displacement per pixel of
  // outline, independent along its 2 pi r pixels: sd = e / sqrt(pi r)
  // (the first moment of the displaced outline over the disc's area).
  // Calibrated on the track_video_test H.264 clips (radii 6-10 px).
  constexpr double kEdgeNoisePx = 0.2;
  const double edge = kEdgeNoisePx / std::sqrt(M_PI * radius);
  return std::sqrt(noise * noise + edge * edge);
}

double EdgeDeficit(const std::vector<std::array<double, 3>>& samples, double cx,
                   double cy, double m0, double radius) {
  if (!(m0 > 0) || !(radius > 0)) return 0.0;
  // Weight per angular sector around the centroid. A pixel within 0.75 px
  // of a sector boundary is split into 4x4 sub-pixels: whole-pixel binning
  // alone would add ~0.3 px of noise along each boundary ray. (No atan2:
  // the sector comes from comparisons, see SectorOf.)
  std::array<double, kSectors> weight{};
  for (const auto& p : samples) {
    const double dx = p[0] - cx, dy = p[1] - cy, w = p[2];
    if (BoundaryDistance(std::abs(dx), std::abs(dy)) >= 0.75) {
      weight[SectorOf(dx, dy)] += w;
      continue;
    }
    for (int sy = 0; sy < 4; ++sy) {
      for (int sx = 0; sx < 4; ++sx) {
        weight[SectorOf(dx + (sx - 1.5) / 4, dy + (sy - 1.5) / 4)] += w / 16;
      }
    }
  }
  // Worst window of adjacent sectors: the weight it lacks against an even
  // share, as a mean depth in pixels along its arc (area / arc length).
  double worst = 0;
  for (int n = kMinWindow; n <= kMaxWindow; ++n) {
    const double share = m0 * n / kSectors;
    const double arc = radius * 2 * M_PI * n / kSectors;
    for (int k = 0; k < kSectors; ++k) {
      double sum = 0;
      for (int i = 0; i < n; ++i) sum += weight[(k + i) % kSectors];
      worst = std::max(worst, (share - sum) / arc);
    }
  }
  return worst;
}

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

struct MarkerDetector::Impl {
  MarkerSet markers;
  DetectOptions options;
  int step = 1;
  double min_area = 0, max_area = 0;
  std::vector<std::uint8_t> lut;  // bit l set: inside leg l's HSV range

  // Whole-looking blobs within `radius` of `centre` get their disc fit
  // too (see SearchWindow::fit_whole_px).
  struct FitZone {
    Eigen::Vector2d centre{0, 0};
    double radius = 0;
  };
  // Full-resolution analysis of the blobs of `leg` around `seed`.
  void Refine(const cv::Mat& bgr, int leg, const cv::Rect& seed,
              double prior_radius, const FitZone& fit_whole,
              std::vector<Detection>* out, DetectStats* stats) const;
  void CoarseScan(const cv::Mat& bgr, const cv::Rect& rect, unsigned leg_bits,
                  double prior_radius, const FitZone& fit_whole,
                  std::vector<Detection>* out, DetectStats* stats) const;
  // Circle of the blob's visible outline: the contour of its weights
  // (samples x, y, w in a width x height box) at the half-coverage level.
  OutlineFit FitOutline(const std::vector<std::array<double, 3>>& samples,
                        int width, int height, double ox, double oy, double m0,
                        double prior_radius) const;
};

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

namespace {

// A horizontal run of set samples in one coarse row, with union-find.
struct Run {
  int row, x0, x1;  // samples x0..x1 inclusive
  int parent;
};

int FindRoot(std::vector<Run>& runs, int i) {
  while (runs[i].parent != i) {
    runs[i].parent = runs[runs[i].parent].parent;
    i = runs[i].parent;
  }
  return i;
}

}  // namespace

void MarkerDetector::Impl::CoarseScan(const cv::Mat& bgr, const cv::Rect& rect,
                                      unsigned leg_bits, double prior_radius,
                                      const FitZone& fit_whole,
                                      std::vector<Detection>* out,
                                      DetectStats* stats) const {
  const int cols = (rect.width + step - 1) / step;
  const int rows = (rect.height + step - 1) / step;
  if (cols <= 0 || rows <= 0) return;
  const int num_legs = static_cast<int>(markers.legs.size());
  // Classify the samples row by row and collect runs per leg; the marker
  // colours are rare in a frame, so labelling runs (union-find with 8-
  // connectivity to the previous row) costs far less than labelling the
  // whole grid.
  std::vector<std::vector<Run>> runs(num_legs);
  std::vector<int> prev_begin(num_legs, 0), prev_end(num_legs, 0);
  std::vector<std::uint8_t> row_bits(static_cast<size_t>(cols) + 8, 0);
  const std::uint8_t* table = lut.data();
  const int stride = 3 * step;
  for (int j = 0; j < rows; ++j) {
    const std::uint8_t* src =
        bgr.ptr<std::uint8_t>(rect.y + j * step) + 3 * rect.x;
    std::uint8_t any = 0;
    for (int i = 0; i < cols; ++i, src += stride) {
      const std::uint8_t b = table[LutIndex(src[0], src[1], src[2])] & leg_bits;
      row_bits[i] = b;
      any |= b;
    }
    for (int l = 0; l < num_legs; ++l) {
      std::vector<Run>& r = runs[l];
      const int begin = static_cast<int>(r.size());
      const std::uint8_t bit = static_cast<std::uint8_t>(1u << l);
      if (any & bit) {
        for (int i = 0; i < cols;) {
          if (!(row_bits[i] & bit)) {
            ++i;
            continue;
          }
          int k = i;
          while (k + 1 < cols && (row_bits[k + 1] & bit)) ++k;
          const int index = static_cast<int>(r.size());
          r.push_back({j, i, k, index});
          // Union with the runs of the previous row that touch it.
          for (int q = prev_begin[l]; q < prev_end[l]; ++q) {
            if (r[q].x1 < i - 1) continue;
            if (r[q].x0 > k + 1) break;
            const int a = FindRoot(r, q), c = FindRoot(r, index);
            if (a != c) r[std::max(a, c)].parent = std::min(a, c);
          }
          i = k + 1;
        }
      }
      prev_begin[l] = begin;
      prev_end[l] = static_cast<int>(r.size());
    }
  }
  if (stats) stats->pixels_scanned += static_cast<long>(rows) * cols;
  const double sample_area = static_cast<double>(step) * step;
  const double max_extent = 2.5 * markers.max_radius_px + 2 * step;
  struct Box {
    int x0, y0, x1, y1;
    long count;
  };
  for (int l = 0; l < num_legs; ++l) {
    std::vector<Run>& r = runs[l];
    if (r.empty()) continue;
    std::vector<int> box_of(r.size(), -1);
    std::vector<Box> boxes;
    for (size_t i = 0; i < r.size(); ++i) {
      const int root = FindRoot(r, static_cast<int>(i));
      if (box_of[root] < 0) {
        box_of[root] = static_cast<int>(boxes.size());
        boxes.push_back({r[i].x0, r[i].row, r[i].x1, r[i].row, 0});
      }
      Box& b = boxes[box_of[root]];
      b.x0 = std::min(b.x0, r[i].x0);
      b.x1 = std::max(b.x1, r[i].x1);
      b.y0 = std::min(b.y0, r[i].row);
      b.y1 = std::max(b.y1, r[i].row);
      b.count += r[i].x1 - r[i].x0 + 1;
    }
    if (stats) stats->coarse_components += static_cast<long>(boxes.size());
    for (const Box& b : boxes) {
      const double area = b.count * sample_area;
      if (area < 0.3 * min_area || area > 2.0 * max_area) continue;
      if ((b.x1 - b.x0 + 1) * step > max_extent ||
          (b.y1 - b.y0 + 1) * step > max_extent) {
        continue;
      }
      const int x0 = rect.x + b.x0 * step - step;
      const int y0 = rect.y + b.y0 * step - step;
      const int x1 = rect.x + (b.x1 + 1) * step + step;
      const int y1 = rect.y + (b.y1 + 1) * step + step;
      Refine(bgr, l, cv::Rect(x0, y0, x1 - x0, y1 - y0), prior_radius,
             fit_whole, out, stats);
    }
  }
}

OutlineFit MarkerDetector::Impl::FitOutline(
    const std::vector<std::array<double, 3>>& samples, int width, int height,
    double ox, double oy, double m0, double prior_radius) const {
  OutlineFit out;
  std::vector<float> weight(static_cast<size_t>(width) * height, 0.f);
  for (const auto& p : samples) {
    weight[static_cast<size_t>(p[1]) * width + static_cast<size_t>(p[0])] =
        static_cast<float>(p[2]);
  }
  // Half coverage: weights are (chroma - floor) / (core - floor), so a
  // pixel half covered by the marker weighs (0.5 - f) / (1 - f).
  const double f = options.weighting == CentroidWeighting::kIntensity
                       ? options.weight_floor
                       : 0.0;
  const double level = (0.5 - f) / (1 - f);
  const std::vector<Eigen::Vector2d> points =
      WeightContour(weight, width, height, level);
  const CircleFit fit =
      FitCircle(points, prior_radius, 0.7 * markers.min_radius_px,
                1.3 * markers.max_radius_px);
  if (!fit.ok || fit.visible_arc_deg < options.min_visible_arc_deg) return out;
  // The circle must hold the blob (a clutter piece larger than it does
  // not) and its arc be drawn densely (contour points along rows and
  // columns: ~4 / pi per pixel of outline).
  const double expected_points =
      4 / M_PI * fit.radius * fit.visible_arc_deg * M_PI / 180;
  if (fit.inliers < 0.5 * expected_points) return out;
  double outside = 0;
  const double reach2 = (fit.radius + 1.5) * (fit.radius + 1.5);
  for (const auto& p : samples) {
    if ((Eigen::Vector2d(p[0], p[1]) - fit.centre).squaredNorm() > reach2) {
      outside += p[2];
    }
  }
  const double disc = M_PI * fit.radius * fit.radius;
  if (outside > 0.1 * m0 || m0 > 1.2 * disc) return out;
  out.ok = true;
  out.pixel = fit.centre + Eigen::Vector2d(ox, oy);
  out.radius_px = fit.radius;
  out.sd_px = fit.sd_px;
  out.visible_arc_deg = fit.visible_arc_deg;
  out.covered = std::clamp(1 - m0 / disc, 0.0, 1.0);
  // The outline's circle finds the disc; the disc model fitted to every
  // weight of the box measures it (see disc_fit.h).
  const DiscFit model =
      FitDisc(weight, width, height, static_cast<int>(ox), static_cast<int>(oy),
              f, fit.centre, fit.radius, prior_radius);
  if (model.ok && (model.centre - fit.centre).norm() < 0.5 * fit.radius) {
    out.pixel = model.centre + Eigen::Vector2d(ox, oy);
    out.radius_px = model.area_radius;
    out.sd_px = model.sd_px;
    out.covered = model.covered;
  }
  // Beyond about half hidden the fit's centre rests on too little of the
  // disc (0.1-9 px off on H.264 clips at 55-90 % covered).
  if (out.covered > options.max_partial_cover ||
      out.sd_px > options.max_partial_sd_fraction * out.radius_px) {
    out.ok = false;
  }
  return out;
}

void MarkerDetector::Impl::Refine(const cv::Mat& bgr, int leg,
                                  const cv::Rect& seed, double prior_radius,
                                  const FitZone& fit_whole,
                                  std::vector<Detection>* out,
                                  DetectStats* stats) const {
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  const HsvRange& range = markers.legs[leg].colour;
  const int margin = options.refine_margin_px;
  cv::Rect roi = cv::Rect(seed.x - margin, seed.y - margin,
                          seed.width + 2 * margin, seed.height + 2 * margin) &
                 image;
  const int max_side = static_cast<int>(4 * markers.max_radius_px) + 4 * margin;
  cv::Mat mask, labels, comp_stats, centroids;
  int n = 0;
  for (int attempt = 0;; ++attempt) {
    mask.create(roi.height, roi.width, CV_8U);
    for (int y = 0; y < roi.height; ++y) {
      const std::uint8_t* p = bgr.ptr<std::uint8_t>(roi.y + y) + 3 * roi.x;
      std::uint8_t* q = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < roi.width; ++x, p += 3) {
        int h, s, v;
        BgrToHsv(p[0], p[1], p[2], &h, &s, &v);
        q[x] = range.Contains(h, s, v) ? 255 : 0;
      }
    }
    n = cv::connectedComponentsWithStats(mask, labels, comp_stats, centroids, 8,
                                         CV_32S);
    // A blob that touches a side of the ROI that is not the image border
    // may continue outside it: grow the ROI and look again.
    bool grow = false;
    for (int c = 1; c < n && !grow; ++c) {
      const int* st = comp_stats.ptr<int>(c);
      const cv::Rect box(roi.x + st[cv::CC_STAT_LEFT],
                         roi.y + st[cv::CC_STAT_TOP], st[cv::CC_STAT_WIDTH],
                         st[cv::CC_STAT_HEIGHT]);
      if ((box & seed).empty()) continue;
      grow = (box.x == roi.x && roi.x > 0) || (box.y == roi.y && roi.y > 0) ||
             (box.br().x == roi.br().x && roi.br().x < image.width) ||
             (box.br().y == roi.br().y && roi.br().y < image.height);
    }
    if (!grow || attempt >= 3 || roi.width > max_side ||
        roi.height > max_side) {
      break;
    }
    const int dx = roi.width / 2 + margin, dy = roi.height / 2 + margin;
    roi = cv::Rect(roi.x - dx, roi.y - dy, roi.width + 2 * dx,
                   roi.height + 2 * dy) &
          image;
  }

  const double chroma_margin_px = 2.0;  // blur reach around the mask
  const int dil = static_cast<int>(chroma_margin_px);
  for (int c = 1; c < n; ++c) {
    const int* st = comp_stats.ptr<int>(c);
    const cv::Rect box(roi.x + st[cv::CC_STAT_LEFT],
                       roi.y + st[cv::CC_STAT_TOP], st[cv::CC_STAT_WIDTH],
                       st[cv::CC_STAT_HEIGHT]);
    if ((box & seed).empty()) continue;
    const int count = st[cv::CC_STAT_AREA];
    if (count < 0.3 * min_area || count > 2.0 * max_area) {
      continue;  // specks and large areas: not worth a candidate
    }
    if (stats) ++stats->candidates;
    const bool at_border = box.x == 0 || box.y == 0 ||
                           box.br().x == image.width ||
                           box.br().y == image.height;
    if (options.reject_border && at_border && !options.fit_partial) {
      if (stats) ++stats->rejected_border;
      continue;
    }
    // Region for the weights: the blob's box grown by the blur reach.
    const cv::Rect local = cv::Rect(box.x - roi.x - dil, box.y - roi.y - dil,
                                    box.width + 2 * dil, box.height + 2 * dil) &
                           cv::Rect(0, 0, roi.width, roi.height);
    cv::Mat own = (labels(local) == c);
    cv::Mat region;
    if (options.weighting == CentroidWeighting::kIntensity) {
      cv::dilate(own, region,
                 cv::getStructuringElement(cv::MORPH_RECT,
                                           cv::Size(2 * dil + 1, 2 * dil + 1)));
      // Exclude pixels of other blobs of the same colour.
      cv::Mat others = (labels(local) != c) & (labels(local) != 0);
      region.setTo(0, others);
    } else {
      region = own;
    }
    // Interior chroma: pixels whose 4 neighbours are all in the blob.
    double core_sum = 0, core_sum2 = 0;
    int core_n = 0;
    int chroma_max = 0;
    for (int y = 0; y < own.rows; ++y) {
      const std::uint8_t* o = own.ptr<std::uint8_t>(y);
      const std::uint8_t* p =
          bgr.ptr<std::uint8_t>(roi.y + local.y + y) + 3 * (roi.x + local.x);
      for (int x = 0; x < own.cols; ++x) {
        if (!o[x]) continue;
        const std::uint8_t* q = p + 3 * x;
        const int chroma = std::max(q[0], std::max(q[1], q[2])) -
                           std::min(q[0], std::min(q[1], q[2]));
        chroma_max = std::max(chroma_max, chroma);
        const bool interior = x > 0 && y > 0 && x + 1 < own.cols &&
                              y + 1 < own.rows && o[x - 1] && o[x + 1] &&
                              own.ptr<std::uint8_t>(y - 1)[x] &&
                              own.ptr<std::uint8_t>(y + 1)[x];
        if (interior) {
          core_sum += chroma;
          core_sum2 += static_cast<double>(chroma) * chroma;
          ++core_n;
        }
      }
    }
    const double core = core_n > 0 ? core_sum / core_n : chroma_max;
    const double floor = options.weight_floor * core;
    const double span = std::max(1.0, core - floor);
    // Weighted moments about the box origin (numerically stable).
    const double ox = roi.x + local.x, oy = roi.y + local.y;
    double m0 = 0, m1x = 0, m1y = 0;
    // Samples whose weight is not clamped (0 < w < 1): only theirs moves
    // with the noise (see PositionSd).
    double n_free = 0, s1x = 0, s1y = 0, s2 = 0;
    std::vector<std::array<double, 3>> samples;  // x, y, weight
    samples.reserve(static_cast<size_t>(region.rows) * region.cols);
    for (int y = 0; y < region.rows; ++y) {
      const std::uint8_t* r = region.ptr<std::uint8_t>(y);
      const std::uint8_t* p =
          bgr.ptr<std::uint8_t>(roi.y + local.y + y) + 3 * (roi.x + local.x);
      for (int x = 0; x < region.cols; ++x) {
        if (!r[x]) continue;
        double w = 1.0;
        if (options.weighting == CentroidWeighting::kIntensity) {
          const std::uint8_t* q = p + 3 * x;
          int h, s, v;
          BgrToHsv(q[0], q[1], q[2], &h, &s, &v);
          if (!HueInRange(range, options.hue_margin, h)) continue;
          const int chroma = std::max(q[0], std::max(q[1], q[2])) -
                             std::min(q[0], std::min(q[1], q[2]));
          w = std::clamp((chroma - floor) / span, 0.0, 1.0);
          if (w <= 0) continue;
          if (w < 1) {
            n_free += 1;
            s1x += x, s1y += y;
            s2 += static_cast<double>(x) * x + static_cast<double>(y) * y;
          }
        }
        samples.push_back({static_cast<double>(x), static_cast<double>(y), w});
        m0 += w;
        m1x += w * x;
        m1y += w * y;
      }
    }
    if (m0 <= 0) continue;
    const double cx = m1x / m0, cy = m1y / m0;
    double mu20 = 0, mu02 = 0, mu11 = 0, mu30 = 0, mu21 = 0, mu12 = 0, mu03 = 0;
    for (const auto& s : samples) {
      const double dx = s[0] - cx, dy = s[1] - cy, w = s[2];
      mu20 += w * dx * dx;
      mu02 += w * dy * dy;
      mu11 += w * dx * dy;
      mu30 += w * dx * dx * dx;
      mu21 += w * dx * dx * dy;
      mu12 += w * dx * dy * dy;
      mu03 += w * dy * dy * dy;
    }
    Detection d;
    d.leg = leg;
    d.pixel = Eigen::Vector2d(ox + cx, oy + cy);
    d.area_px = m0;
    d.radius_px = std::sqrt(m0 / M_PI);
    const double a = mu20 / m0, b = mu02 / m0, cc = mu11 / m0;
    const double tr = 0.5 * (a + b);
    const double disc = std::sqrt(0.25 * (a - b) * (a - b) + cc * cc);
    const double lambda_max = tr + disc;
    d.circularity =
        lambda_max > 0 ? std::min(1.0, m0 / (M_PI * 4.0 * lambda_max)) : 0.0;
    // Largest third moment over directions, normalised by m0 * sigma^3.
    double skew = 0;
    for (int k = 0; k < 32; ++k) {
      const double t = M_PI * k / 32.0;
      const double u = std::cos(t), v = std::sin(t);
      const double m3 = mu30 * u * u * u + 3 * mu21 * u * u * v +
                        3 * mu12 * u * v * v + mu03 * v * v * v;
      skew = std::max(skew, std::abs(m3));
    }
    const double sigma = std::sqrt(std::max(tr, 1e-9));
    // Scaled by the radius so that one threshold fits all sizes (the
    // noise of the normalised moment falls about as 1/radius).
    d.asymmetry = skew / (m0 * sigma * sigma * sigma) * d.radius_px;
    // Spread of the free samples about the centroid: sum of dx^2 + dy^2.
    const double free_moment =
        s2 - 2 * (cx * s1x + cy * s1y) + n_free * (cx * cx + cy * cy);
    const double core_var =
        core_n > 1 ? std::max(0.0, (core_sum2 - core_sum * core_sum / core_n) /
                                       (core_n - 1))
                   : 0.0;
    d.contrast = span;
    d.sd_px = PositionSd(options.weighting == CentroidWeighting::kIntensity
                             ? std::sqrt(core_var) / span
                             : 0.0,
                         free_moment, m0, d.radius_px);

    // Whole-marker gates; the first that fails names the rejection.
    long* rejected = nullptr;
    if (d.area_px > max_area) {
      rejected = stats ? &stats->rejected_area : nullptr;
      if (stats) ++*rejected;
      continue;  // merged with something: no circle to fit
    }
    bool whole = true;
    auto fail = [&](long DetectStats::*counter) {
      if (whole && stats) rejected = &(stats->*counter);
      whole = false;
    };
    if (d.area_px < min_area) fail(&DetectStats::rejected_area);
    if (options.reject_border && at_border) {
      fail(&DetectStats::rejected_border);
    }
    if (d.circularity < options.min_circularity) {
      fail(&DetectStats::rejected_shape);
    }
    if (options.max_asymmetry > 0 && d.asymmetry > options.max_asymmetry) {
      fail(&DetectStats::rejected_asymmetry);
    }
    // The outline measure last: it costs more than the other gates.
    if (whole || options.fit_partial) {
      d.edge_deficit_px = EdgeDeficit(samples, cx, cy, m0, d.radius_px);
      if (options.max_edge_deficit_px > 0 &&
          d.edge_deficit_px > options.max_edge_deficit_px) {
        fail(&DetectStats::rejected_edge);
      }
    }
    const bool want_fit =
        options.fit_partial &&
        (!whole || d.edge_deficit_px > options.fit_edge_deficit_px ||
         (d.pixel - fit_whole.centre).norm() < fit_whole.radius);
    if (want_fit && d.area_px >= 0.3 * min_area) {
      d.fit = FitOutline(samples, region.cols, region.rows, ox, oy, m0,
                         prior_radius);
      // A centre outside the image is extrapolated, not measured.
      if (d.fit.ok && !(d.fit.pixel.x() >= 0 && d.fit.pixel.y() >= 0 &&
                        d.fit.pixel.x() <= bgr.cols - 1 &&
                        d.fit.pixel.y() <= bgr.rows - 1)) {
        d.fit.ok = false;
      }
    }
    if (!whole) {
      if (!d.fit.ok) {
        if (rejected) ++*rejected;
        if (stats && options.fit_partial) ++stats->rejected_partial;
        continue;
      }
      d.partial = true;
      d.pixel = d.fit.pixel;
      d.radius_px = d.fit.radius_px;
      d.sd_px = d.fit.sd_px;
      if (stats) ++stats->partial;
    }
    bool duplicate = false;
    for (Detection& e : *out) {
      // The same blob found from two overlapping search windows (a partial
      // one's circle may differ with the window's radius): two markers of
      // a leg are never within half a radius.
      const double near =
          e.partial || d.partial
              ? std::max(0.5, 0.5 * std::min(e.radius_px, d.radius_px))
              : 0.5;
      const bool same =
          e.leg == leg && (e.pixel - d.pixel).squaredNorm() < near * near;
      // Found whole from a window that did not ask for its fit: keep the
      // fit this one has.
      if (same && !e.partial && !d.partial && !e.fit.ok) e.fit = d.fit;
      duplicate = duplicate || same;
    }
    if (!duplicate) out->push_back(d);
  }
}

std::vector<Detection> MarkerDetector::Detect(
    const cv::Mat& bgr, const std::vector<SearchWindow>* windows,
    DetectStats* stats) const {
  if (bgr.empty() || bgr.type() != CV_8UC3) {
    throw std::invalid_argument("MarkerDetector::Detect: need a CV_8UC3 image");
  }
  std::vector<Detection> out;
  const cv::Rect image(0, 0, bgr.cols, bgr.rows);
  if (!windows) {
    const unsigned all = (1u << impl_->markers.legs.size()) - 1;
    impl_->CoarseScan(bgr, image, all, 0.0, {}, &out, stats);
  } else {
    for (const SearchWindow& w : *windows) {
      if (w.leg < 0 || w.leg >= static_cast<int>(impl_->markers.legs.size())) {
        throw std::invalid_argument("SearchWindow: leg out of range");
      }
      const cv::Rect r = w.rect & image;
      if (r.empty()) continue;
      const Impl::FitZone zone{w.fit_centre, w.fit_whole_px};
      impl_->CoarseScan(bgr, r, 1u << w.leg, w.radius_px, zone, &out, stats);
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
