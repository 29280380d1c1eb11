#pragma once
// Private to src/detect: the state of MarkerDetector (detector.h) and the
// pieces its files share.
//  - detector.cc: the options, the colour look-up table, Detect();
//  - coarse_scan.cc: the coarse colour scan and its components;
//  - refine.cc: a component at full resolution (threshold, weights,
//    shape measures, the whole-marker gates, the partial marker's fit);
//  - blob_measures.cc: the outline deficit and the centroid's sd.
#include <array>
#include <cstdint>
#include <map>
#include <mutex>
#include <opencv2/core.hpp>
#include <vector>

#include "coplanar/detect/detector.h"

namespace coplanar {
namespace detection {

constexpr int kLutBits = 5;  // 32 KiB table: stays in the L1 cache
constexpr int kLutShift = 8 - kLutBits;
constexpr int kMaxLegs = 8;

inline int LutIndex(int b, int g, int r) {
  return ((b >> kLutShift) << (2 * kLutBits)) | ((g >> kLutShift) << kLutBits) |
         (r >> kLutShift);
}

// Hue test only, with the range widened by `margin` (wrap-around aware).
bool HueInRange(const HsvRange& range, int margin, int h);

// A component's pixels at full resolution, in the box `local` of the ROI
// (image pixel (ox, oy) = its origin): weighted samples {x, y, w} and
// their moments.
struct BlobWeights {
  cv::Rect local;
  double ox = 0, oy = 0;
  std::vector<std::array<double, 3>> samples;
  double m0 = 0, cx = 0, cy = 0;  // total weight, centroid (box coords)
  // Samples whose weight is not clamped (0 < w < 1): only theirs moves
  // with the noise (see PositionSd): count, sums of x, y, x^2 + y^2.
  double n_free = 0, s1x = 0, s1y = 0, s2 = 0;
  // Interior chroma (pixels whose 4 neighbours are all in the blob): sum,
  // sum of squares, count; `span` = core - floor (1 weight unit).
  double core_sum = 0, core_sum2 = 0;
  int core_n = 0;
  double span = 1;
};

}  // namespace detection

struct MarkerDetector::Impl {
  MarkerSet markers;
  DetectOptions options;
  int step = 1;
  double min_area = 0, max_area = 0;
  std::vector<std::uint8_t> lut;  // bit l set: inside leg l's HSV range
  // Per colour conversion (FramePixels::colour_key): for each chroma pair
  // (u << 8 | v), the legs whose table bit some luma sets (the OR of lut
  // over the 256 BGR colours of that pair). A sample whose chroma has no
  // bit is outside every leg's colour at any brightness: the coarse scan
  // skips it without converting it; the others are converted and looked
  // up in `lut` as before, so the scan finds the same samples.
  // `grey_reach[y >> 4]`: every colour with a bit at that luma lies at
  // least this far from grey (128, 128) in u or in v (saturation is
  // relative to brightness: bright colours need more chroma), so a run of
  // samples all nearer is skipped at once.
  struct ChromaTable {
    std::vector<std::uint8_t> bits;  // by u << 8 | v
    std::array<std::uint8_t, 16> grey_reach{};
  };
  mutable std::mutex chroma_mutex;
  mutable std::map<long, ChromaTable> chroma_tables;
  const ChromaTable& ChromaTableFor(const FramePixels& pixels) const;

  // Whole-looking blobs within `radius` of `centre` get their disc fit
  // too (see SearchWindow::fit_whole_px).
  struct FitZone {
    Eigen::Vector2d centre{0, 0};
    double radius = 0;
  };
  // The frame's pixels are converted where read (FramePixels::Bgr(rect)):
  // the scanned rectangle, then each blob's threshold ROI.
  void CoarseScan(FramePixels* pixels, const cv::Rect& rect, unsigned leg_bits,
                  double prior_radius, const FitZone& fit_whole,
                  std::vector<Detection>* out, DetectStats* stats) const;
  // Full-resolution analysis of the blobs of `leg` around `seed`.
  void Refine(FramePixels* pixels, int leg, const cv::Rect& seed,
              double prior_radius, const FitZone& fit_whole,
              std::vector<Detection>* out, DetectStats* stats) const;
  // Refine's steps. Threshold: the leg's exact HSV mask around `seed`,
  // grown while a blob touching the seed runs into the ROI's side; its
  // components (OpenCV's labels and stats); returns their count + 1.
  int Threshold(FramePixels* pixels, int leg, const cv::Rect& seed,
                cv::Rect* roi, cv::Mat* labels, cv::Mat* comp_stats) const;
  // The weights of component c (box `box`, image pixels) of the ROI.
  void Weigh(const cv::Mat& bgr, int leg, const cv::Rect& roi,
             const cv::Mat& labels, int c, const cv::Rect& box,
             detection::BlobWeights* w) const;
  // Position, size, shape and sd of the weights as a whole marker.
  Detection Measure(int leg, const detection::BlobWeights& w) const;
  // The whole-marker gates, and the disc fit of a blob that fails them
  // (or is asked for, see FitZone); false = rejected (counted in stats).
  bool Gate(const cv::Mat& bgr, const detection::BlobWeights& w, bool at_border,
            double prior_radius, const FitZone& fit_whole, Detection* d,
            DetectStats* stats) const;
  // Circle of the blob's visible outline: the contour of its weights
  // (samples x, y, w in a width x height box) at the half-coverage level.
  OutlineFit FitOutline(const std::vector<std::array<double, 3>>& samples,
                        int width, int height, double ox, double oy, double m0,
                        double prior_radius) const;
};

}  // namespace coplanar
