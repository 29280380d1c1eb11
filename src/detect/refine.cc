// A component of the coarse scan at full resolution: the leg's exact
// colour mask, the blob's weights and shape, the whole-marker gates and a
// partly covered marker's disc fit (see detector.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "coplanar/detect/circle_fit.h"
#include "coplanar/detect/disc_fit.h"
#include "detector_impl.h"

namespace coplanar {

using detection::BlobWeights;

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

int MarkerDetector::Impl::Threshold(FramePixels* pixels, int leg,
                                    const cv::Rect& seed, cv::Rect* roi_out,
                                    cv::Mat* labels,
                                    cv::Mat* comp_stats) const {
  const cv::Rect image(0, 0, pixels->width(), pixels->height());
  const HsvRange& range = markers.legs[leg].colour;
  const int margin = options.refine_margin_px;
  cv::Rect roi = cv::Rect(seed.x - margin, seed.y - margin,
                          seed.width + 2 * margin, seed.height + 2 * margin) &
                 image;
  const int max_side = static_cast<int>(4 * markers.max_radius_px) + 4 * margin;
  cv::Mat mask, centroids;
  int n = 0;
  for (int attempt = 0;; ++attempt) {
    mask.create(roi.height, roi.width, CV_8U);
    const cv::Mat& bgr = pixels->Bgr(roi);
    for (int y = 0; y < roi.height; ++y) {
      const std::uint8_t* p = bgr.ptr<std::uint8_t>(roi.y + y) + 3 * roi.x;
      std::uint8_t* q = mask.ptr<std::uint8_t>(y);
      for (int x = 0; x < roi.width; ++x, p += 3) {
        int h, s, v;
        BgrToHsv(p[0], p[1], p[2], &h, &s, &v);
        q[x] = range.Contains(h, s, v) ? 255 : 0;
      }
    }
    n = cv::connectedComponentsWithStats(mask, *labels, *comp_stats, centroids,
                                         8, CV_32S);
    // A blob that touches a side of the ROI that is not the image border
    // may continue outside it: grow the ROI and look again.
    bool grow = false;
    for (int c = 1; c < n && !grow; ++c) {
      const int* st = comp_stats->ptr<int>(c);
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
  *roi_out = roi;
  return n;
}

void MarkerDetector::Impl::Weigh(const cv::Mat& bgr, int leg,
                                 const cv::Rect& roi, const cv::Mat& labels,
                                 int c, const cv::Rect& box,
                                 BlobWeights* w) const {
  const HsvRange& range = markers.legs[leg].colour;
  const double chroma_margin_px = 2.0;  // blur reach around the mask
  const int dil = static_cast<int>(chroma_margin_px);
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
        w->core_sum += chroma;
        w->core_sum2 += static_cast<double>(chroma) * chroma;
        ++w->core_n;
      }
    }
  }
  const double core = w->core_n > 0 ? w->core_sum / w->core_n : chroma_max;
  const double floor = options.weight_floor * core;
  w->span = std::max(1.0, core - floor);
  // Weighted moments about the box origin (numerically stable).
  w->local = local;
  w->ox = roi.x + local.x;
  w->oy = roi.y + local.y;
  double m1x = 0, m1y = 0;
  w->samples.reserve(static_cast<size_t>(region.rows) * region.cols);
  for (int y = 0; y < region.rows; ++y) {
    const std::uint8_t* r = region.ptr<std::uint8_t>(y);
    const std::uint8_t* p =
        bgr.ptr<std::uint8_t>(roi.y + local.y + y) + 3 * (roi.x + local.x);
    for (int x = 0; x < region.cols; ++x) {
      if (!r[x]) continue;
      double weight = 1.0;
      if (options.weighting == CentroidWeighting::kIntensity) {
        const std::uint8_t* q = p + 3 * x;
        int h, s, v;
        BgrToHsv(q[0], q[1], q[2], &h, &s, &v);
        if (!detection::HueInRange(range, options.hue_margin, h)) continue;
        const int chroma = std::max(q[0], std::max(q[1], q[2])) -
                           std::min(q[0], std::min(q[1], q[2]));
        weight = std::clamp((chroma - floor) / w->span, 0.0, 1.0);
        if (weight <= 0) continue;
        if (weight < 1) {
          w->n_free += 1;
          w->s1x += x, w->s1y += y;
          w->s2 += static_cast<double>(x) * x + static_cast<double>(y) * y;
        }
      }
      w->samples.push_back(
          {static_cast<double>(x), static_cast<double>(y), weight});
      w->m0 += weight;
      m1x += weight * x;
      m1y += weight * y;
    }
  }
  if (w->m0 > 0) w->cx = m1x / w->m0, w->cy = m1y / w->m0;
}

Detection MarkerDetector::Impl::Measure(int leg, const BlobWeights& w) const {
  const double m0 = w.m0, cx = w.cx, cy = w.cy;
  double mu20 = 0, mu02 = 0, mu11 = 0, mu30 = 0, mu21 = 0, mu12 = 0, mu03 = 0;
  for (const auto& s : w.samples) {
    const double dx = s[0] - cx, dy = s[1] - cy, q = s[2];
    mu20 += q * dx * dx;
    mu02 += q * dy * dy;
    mu11 += q * dx * dy;
    mu30 += q * dx * dx * dx;
    mu21 += q * dx * dx * dy;
    mu12 += q * dx * dy * dy;
    mu03 += q * dy * dy * dy;
  }
  Detection d;
  d.leg = leg;
  d.pixel = Eigen::Vector2d(w.ox + cx, w.oy + cy);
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
      w.s2 - 2 * (cx * w.s1x + cy * w.s1y) + w.n_free * (cx * cx + cy * cy);
  const double core_var =
      w.core_n > 1
          ? std::max(0.0, (w.core_sum2 - w.core_sum * w.core_sum / w.core_n) /
                              (w.core_n - 1))
          : 0.0;
  d.contrast = w.span;
  d.sd_px = PositionSd(options.weighting == CentroidWeighting::kIntensity
                           ? std::sqrt(core_var) / w.span
                           : 0.0,
                       free_moment, m0, d.radius_px);
  return d;
}

bool MarkerDetector::Impl::Gate(const cv::Mat& bgr, const BlobWeights& w,
                                bool at_border, double prior_radius,
                                const FitZone& fit_whole, Detection* d,
                                DetectStats* stats) const {
  // Whole-marker gates; the first that fails names the rejection.
  long* rejected = nullptr;
  if (d->area_px > max_area) {
    if (stats) ++stats->rejected_area;
    return false;  // merged with something: no circle to fit
  }
  bool whole = true;
  auto fail = [&](long DetectStats::*counter) {
    if (whole && stats) rejected = &(stats->*counter);
    whole = false;
  };
  if (d->area_px < min_area) fail(&DetectStats::rejected_area);
  if (options.reject_border && at_border) {
    fail(&DetectStats::rejected_border);
  }
  if (d->circularity < options.min_circularity) {
    fail(&DetectStats::rejected_shape);
  }
  if (options.max_asymmetry > 0 && d->asymmetry > options.max_asymmetry) {
    fail(&DetectStats::rejected_asymmetry);
  }
  // The outline measure last: it costs more than the other gates.
  if (whole || options.fit_partial) {
    d->edge_deficit_px = EdgeDeficit(w.samples, w.cx, w.cy, w.m0, d->radius_px);
    if (options.max_edge_deficit_px > 0 &&
        d->edge_deficit_px > options.max_edge_deficit_px) {
      fail(&DetectStats::rejected_edge);
    }
  }
  const bool want_fit =
      options.fit_partial &&
      (!whole || d->edge_deficit_px > options.fit_edge_deficit_px ||
       (d->pixel - fit_whole.centre).norm() < fit_whole.radius);
  if (want_fit && d->area_px >= 0.3 * min_area) {
    d->fit = FitOutline(w.samples, w.local.width, w.local.height, w.ox, w.oy,
                        w.m0, prior_radius);
    // A centre outside the image is extrapolated, not measured.
    if (d->fit.ok && !(d->fit.pixel.x() >= 0 && d->fit.pixel.y() >= 0 &&
                       d->fit.pixel.x() <= bgr.cols - 1 &&
                       d->fit.pixel.y() <= bgr.rows - 1)) {
      d->fit.ok = false;
    }
  }
  if (whole) return true;
  if (!d->fit.ok) {
    if (rejected) ++*rejected;
    if (stats && options.fit_partial) ++stats->rejected_partial;
    return false;
  }
  d->partial = true;
  d->pixel = d->fit.pixel;
  d->radius_px = d->fit.radius_px;
  d->sd_px = d->fit.sd_px;
  if (stats) ++stats->partial;
  return true;
}

namespace {

// Adds d unless it is a blob already found from an overlapping search
// window (a partial one's circle may differ with the window's radius):
// two markers of a leg are never within half a radius.
void AddUnique(const Detection& d, std::vector<Detection>* out) {
  bool duplicate = false;
  for (Detection& e : *out) {
    const double near =
        e.partial || d.partial
            ? std::max(0.5, 0.5 * std::min(e.radius_px, d.radius_px))
            : 0.5;
    const bool same =
        e.leg == d.leg && (e.pixel - d.pixel).squaredNorm() < near * near;
    // Found whole from a window that did not ask for its fit: keep the
    // fit this one has.
    if (same && !e.partial && !d.partial && !e.fit.ok) e.fit = d.fit;
    duplicate = duplicate || same;
  }
  if (!duplicate) out->push_back(d);
}

}  // namespace

void MarkerDetector::Impl::Refine(FramePixels* pixels, int leg,
                                  const cv::Rect& seed, double prior_radius,
                                  const FitZone& fit_whole,
                                  std::vector<Detection>* out,
                                  DetectStats* stats) const {
  const cv::Rect image(0, 0, pixels->width(), pixels->height());
  cv::Rect roi;
  cv::Mat labels, comp_stats;
  const int n = Threshold(pixels, leg, seed, &roi, &labels, &comp_stats);
  const cv::Mat& bgr = pixels->Bgr(roi);  // converted by Threshold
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
    BlobWeights w;
    Weigh(bgr, leg, roi, labels, c, box, &w);
    if (w.m0 <= 0) continue;
    Detection d = Measure(leg, w);
    if (!Gate(bgr, w, at_border, prior_radius, fit_whole, &d, stats)) {
      continue;
    }
    AddUnique(d, out);
  }
}

}  // namespace coplanar
