#pragma once
// Marker detection (docs/reference.md "Markers"): colour threshold, connected
// components, area / circularity / symmetry gates and a sub-pixel centroid,
// either over the whole frame or only inside search windows around the
// tracker's predictions.
//
// Two passes keep it fast: a coarse scan classifies every `coarse_step`-th
// pixel of each row and column through a 32x32x32 BGR look-up table built
// from the legs' HSV ranges (a superset of each range), and finds connected
// components on that small grid; each surviving component is then refined at
// full resolution in its bounding box (exact HSV test, components, moments,
// weighted centroid).
#include <Eigen/Core>
#include <array>
#include <cmath>
#include <cstdint>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "coplanar/core/markers.h"
#include "coplanar/video/frame_pixels.h"

namespace coplanar {

enum class CentroidWeighting {
  kIntensity,  // weight = colour coverage of each pixel (anti-aliased edges)
  kMask,       // every pixel of the thresholded blob weighs 1
};
const char* ToString(CentroidWeighting weighting);
// "intensity" | "mask"; throws InputError naming `what` otherwise.
CentroidWeighting CentroidWeightingFromString(const std::string& name,
                                              const std::string& what);

struct DetectOptions {
  // Pixel step of the coarse colour scan; 0 = automatic from
  // MarkerSet::min_radius_px (about 0.7 x radius, 1..4).
  int coarse_step = 0;
  // Blob area gates, as fractions of the disc areas of
  // MarkerSet::min_radius_px and max_radius_px (pixels^2).
  double min_area_fraction = 0.5;
  double max_area_fraction = 1.6;
  // Circularity = area / (pi R^2), R = radius of the disc with the blob's
  // largest second moment: 1 for a disc, ~0.95 for a square, small for a
  // stripe or a ring. Blobs below it are rejected.
  double min_circularity = 0.5;
  // Central-symmetry defect: the blob's largest normalised third moment
  // times its radius in pixels (0 for a disc or an ellipse; 0.05-0.15 for a
  // clean disc of 3-20 px with noise, up to ~1 after H.264 compression;
  // 1-3 when a marker is half covered by a body part, which biases its
  // centroid). Grossly lopsided blobs are rejected here; the tracker also
  // compares each blob with the marker's usual shape. <= 0 disables.
  double max_asymmetry = 1.5;
  // Outline test: a marker with a chord cut off by a nearer body part
  // lacks weight on one side. The blob's weight is binned in 16 sectors
  // around its centroid; for windows of 3..6 adjacent sectors (67-135 deg)
  // the weight missing against an even share, divided by the window's arc
  // length, is a mean depth in pixels (Detection::edge_deficit_px).
  // A whole marker measures 0.05-0.3 px (0.44 px at most over 3756 marker-
  // frames of synth H.264 clips, radii 6-10 px); a cover of 7-10 % of the
  // disc (a chord ~1.5-2 px deep) 0.7-0.9 px. Blobs above this are
  // rejected. <= 0 disables the gate (the measure is still reported; the
  // tracker uses it). Measured last, only on blobs that pass the other
  // gates.
  double max_edge_deficit_px = 0.6;
  CentroidWeighting weighting = CentroidWeighting::kIntensity;
  // Intensity weighting: pixels count with hue up to this much outside the
  // leg's range (OpenCV hue units, 0..180) so that blended edge pixels are
  // weighted too.
  int hue_margin = 10;
  // Intensity weighting: chroma below this fraction of the blob's interior
  // chroma weighs 0 (keeps background noise out of the centroid).
  double weight_floor = 0.2;
  // Reject blobs that touch the image border as whole markers (their
  // centroid is biased); with fit_partial they are measured by their
  // outline's circle instead.
  bool reject_border = true;
  // Partly covered markers (issue 11): a blob that fails the whole-marker
  // gates above (roundness, symmetry, outline) or touches the image border
  // is measured by a model of its disc fitted to its weights (started from
  // a robust circle fit to the visible outline; see disc_fit.h and
  // circle_fit.h), its radius tied to the marker's recent size when the
  // search window gives it, and reported with Detection::partial set and
  // the fit's sd. On the H.264 clips of partial_h264_test.cc: RMSE 0.35 px
  // at 10-25 % covered, 0.60 px at 25-50 %. false = such blobs are
  // rejected (whole markers are measured identically either way). Off by
  // default: with it on, the recorded-walk 3D accuracy tests got worse
  // (tests/pipeline/accuracy_test.cc, left knee at 45 deg 2.3 -> 4.0 deg
  // RMSE): the solver does not yet down-weight these rows by their sd.
  bool fit_partial = false;
  // Partial blobs whose outline's inliers span less than this arc are
  // rejected: too little of the circle to fix its centre, degrees.
  double min_visible_arc_deg = 90.0;
  // Partial blobs whose disc fit says more than this fraction of the disc
  // is hidden are rejected (fraction 0..1).
  // (On clean frames the estimate is within 0.05; H.264 clips make it
  // low by up to a third.)
  double max_partial_cover = 0.6;
  // ... and those whose centre sd exceeds this fraction of the radius: too
  // little of the disc to place it (fits at 75-90 % covered on H.264 clips
  // had sd 0.2-0.4 radii and were 1-9 px off).
  double max_partial_sd_fraction = 0.15;
  // Whole blobs whose outline deficit exceeds this also get the circle fit
  // as an alternative (Detection::fit), for the tracker to use when it
  // judges them partly covered; pixels.
  double fit_edge_deficit_px = 0.3;
  // Pixels added around each coarse blob before refining it.
  int refine_margin_px = 3;
  void Check() const;  // throws InputError naming the bad field and value
};

// A region to search for one leg's colour (pixels, clipped to the image).
struct SearchWindow {
  int leg = 0;  // index into MarkerSet::legs
  cv::Rect rect;
  // The marker's expected radius there (the tracker's running radius),
  // pixels; ties the radius of a partial marker's circle fit. 0 = unknown.
  double radius_px = 0.0;
  // With DetectOptions::fit_partial: blobs within fit_whole_px of
  // fit_centre (pixels; 0 = none) carry their disc fit (Detection::fit),
  // whole-looking ones too. The tracker asks it around the prediction of a
  // marker coming back after a gap or seen with signs of a cover: a blob
  // it judges partly covered is then measured by its disc.
  Eigen::Vector2d fit_centre{0, 0};
  double fit_whole_px = 0.0;
};

// Circle fitted to the visible part of a blob's outline.
struct OutlineFit {
  bool ok = false;
  Eigen::Vector2d pixel{NAN, NAN};  // circle centre, distorted pixels
  double radius_px = 0.0;
  double sd_px = NAN;            // centre sd per axis, pixels
  double visible_arc_deg = 0.0;  // arc of the outline that fits the circle
  double covered = 0.0;          // 1 - blob area / circle area, clamped to 0..1
};

struct Detection {
  int leg = 0;                   // index into MarkerSet::legs
  Eigen::Vector2d pixel;         // sub-pixel centroid, distorted image pixels
  double radius_px = 0.0;        // sqrt(coverage area / pi)
  double area_px = 0.0;          // coverage area, pixels^2
  double circularity = 0.0;      // see DetectOptions::min_circularity
  double asymmetry = 0.0;        // see DetectOptions::max_asymmetry
  double edge_deficit_px = 0.0;  // see DetectOptions::max_edge_deficit_px
  // Contrast: the interior colour's chroma above the weight floor (grey
  // levels; 1 weight unit = this much chroma).
  double contrast = 0.0;
  // Position sd of `pixel`, pixels, per image axis (see PositionSd).
  double sd_px = NAN;
  // A partly covered or border-cut marker: `pixel`, `radius_px` and
  // `sd_px` are those of `fit` (its circle), `area_px` what is visible.
  bool partial = false;
  // The circle fit: for partial blobs, for whole ones whose outline
  // deficit exceeds DetectOptions::fit_edge_deficit_px and for blobs near
  // a SearchWindow's fit_centre (else !fit.ok).
  OutlineFit fit;
};

// Counts of what the gates removed in one call (for reports and tests).
struct DetectStats {
  long candidates = 0;  // full-resolution blobs examined
  long rejected_area = 0;
  long rejected_shape = 0;  // circularity
  long rejected_asymmetry = 0;
  long rejected_edge = 0;  // outline cut (max_edge_deficit_px)
  long rejected_border = 0;
  long partial = 0;            // blobs measured by their outline's circle
  long rejected_partial = 0;   // ... whose fit failed or arc was too short
  long pixels_scanned = 0;     // coarse samples classified
  long coarse_components = 0;  // connected components of the coarse scan
};

// Holds the colour look-up table of one marker set; reuse it across frames.
class MarkerDetector {
 public:
  MarkerDetector(const MarkerSet& markers, const DetectOptions& options);
  ~MarkerDetector();
  MarkerDetector(const MarkerDetector&) = delete;
  MarkerDetector& operator=(const MarkerDetector&) = delete;

  // `bgr`: CV_8UC3. With `windows` == nullptr the whole frame is searched;
  // otherwise only the windows (each for its own leg). Detections are
  // sorted by leg, then by image row.
  std::vector<Detection> Detect(
      const cv::Mat& bgr, const std::vector<SearchWindow>* windows = nullptr,
      DetectStats* stats = nullptr) const;
  // The same on a frame whose BGR pixels are made where the search reads
  // them (VideoReaderOptions::bgr_on_demand): the scanned windows and each
  // candidate blob's surroundings, not the whole frame. The detections are
  // those of Detect(pixels->Bgr()).
  std::vector<Detection> Detect(FramePixels* pixels,
                                const std::vector<SearchWindow>* windows,
                                DetectStats* stats = nullptr) const;

  const MarkerSet& markers() const;
  const DetectOptions& options() const;
  int coarse_step() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Convenience: builds (and caches per thread) a MarkerDetector for
// `markers`/`options`. Prefer MarkerDetector for a stream of frames.
std::vector<Detection> DetectMarkers(
    const cv::Mat& bgr, const MarkerSet& markers, const DetectOptions& options,
    const std::vector<SearchWindow>* windows = nullptr);

// Outline deficit of weighted samples {x, y, weight} with centroid (cx,
// cy), total weight m0 and area-equivalent radius (see
// DetectOptions::max_edge_deficit_px), pixels.
double EdgeDeficit(const std::vector<std::array<double, 3>>& samples, double cx,
                   double cy, double m0, double radius);

// Per-axis sd (pixels) of a weighted centroid over a marker of `radius`
// and weight m0 (pixels^2): the noise of the free (unclamped) weights,
// sd `weight_noise` each (the interior chroma's sd / contrast), over their
// spread `free_moment` (sum of dx^2 + dy^2 about the centroid, pixels^2),
// and the outline's quantisation (~0.2 px per outline pixel / sqrt(pi r)).
double PositionSd(double weight_noise, double free_moment, double m0,
                  double radius);

// Exact OpenCV 8-bit HSV of one BGR pixel (hue 0..180, s and v 0..255).
void BgrToHsv(int b, int g, int r, int* h, int* s, int* v);

}  // namespace coplanar
