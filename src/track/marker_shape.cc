// Level 2: whether a blob is the whole marker or partly covered (see
// tracker_impl.h).
#include <algorithm>
#include <cmath>

#include "tracker_impl.h"

namespace coplanar {

double MarkerTracker::Impl::ShapeTolerance(double radius) const {
  return options.partial_shape_loss *
         std::max(1.0, kNoisyShapeRadiusPx / std::max(radius, 1.0));
}

double MarkerTracker::Impl::CoverScore(double blob_area, double blob_circ,
                                       double edge_deficit, double area,
                                       double circ) {
  constexpr double kAreaSpread = 0.07;  // 1 - area / running area
  constexpr double kCircSpread = 0.06;  // 1 - circularity / running
  constexpr double kEdgeMedian = 0.14;  // Detection::edge_deficit_px
  constexpr double kEdgeSpread = 0.14;
  const double size =
      std::min(1.0, std::sqrt(area / M_PI) / kCoverSpreadRadiusPx);
  return size * (std::max(0.0, 1 - blob_area / area) / kAreaSpread +
                 std::max(0.0, 1 - blob_circ / circ) / kCircSpread) +
         std::sqrt(size) * std::max(0.0, edge_deficit - kEdgeMedian) /
             kEdgeSpread;
}

double MarkerTracker::Impl::ReturningArea(const Leg& leg, const Slot& s,
                                          const Detection& d,
                                          double area) const {
  area *= depth_rate * depth_rate;
  if (!(s.area > 0) || !(s.area_seen > 0) || s.last_seen < 0) return area;
  double vx = 0;
  int n = 0;
  for (const Slot& o : leg.slots) {
    if (&o == &s || !o.has_pos || o.misses > 0) continue;
    vx += o.v.x(), ++n;
  }
  if (n == 0) return area;
  const double body_dx = vx / n * (frame - s.last_seen);
  if (std::abs(body_dx) < kMinBodyDisplacementPx) return area;
  const double dx = d.pixel.x() - s.last.x();
  const double e = std::clamp(dx / body_dx, 0.0, kMaxDepthExponent);
  return s.area_seen * std::pow(area / s.area_seen, e);
}

bool MarkerTracker::Impl::ShapeOk(const Leg& leg, const Slot& s,
                                  const Detection& d) const {
  double area = s.area, circ = s.circularity;
  int misses = s.misses;
  // All markers look alike: the leg's roundest usual shape counts too.
  for (const Slot& o : leg.slots) circ = std::max(circ, o.circularity);
  if (!(area > 0)) {
    int n = 0;
    area = circ = 0;
    for (const Slot& o : leg.slots) {
      if (o.area > 0) area += o.area, circ += o.circularity, ++n;
    }
    if (n == 0) return true;
    area /= n, circ /= n;
    misses = 0;
  }
  // A marker not measured in the previous frame (after a gap, or a joint
  // never seen) is usually coming out from behind what hid it.
  const bool returning = s.misses > 0 || !s.has_pos;
  // Its running area is from before the gap: the walker's depth may have
  // changed its size meanwhile (see ReturningArea).
  if (returning) area = ReturningArea(leg, s, d, area);
  if (d.area_px > options.merged_area_ratio * area) return false;
  if (options.partial_shape_loss <= 0) return true;
  // A marker's size changes quickly when it swings towards or away from
  // the camera: after a gap its area counts for less.
  const double area_weight = kAreaLossWeight / (1 + misses);
  const double loss = std::max(0.0, 1 - d.circularity / circ) +
                      area_weight * std::max(0.0, 1 - d.area_px / area);
  // The tolerance follows the marker's size, not the blob's: a partly
  // hidden blob is small because it is hidden.
  if (loss > ShapeTolerance(std::sqrt(area / M_PI))) return false;
  // A marker not measured in the previous frame (after a gap, or never
  // seen) is usually coming out from behind what hid it: its first
  // frames back are often still partly covered. Its size, roundness and
  // outline together must be those of a whole marker.
  if (returning && options.returning_cover_score > 0) {
    const double own_circ = s.circularity > 0 ? s.circularity : circ;
    if (CoverScore(d.area_px, d.circularity, d.edge_deficit_px, area,
                   own_circ) > options.returning_cover_score) {
      return false;
    }
  }
  return true;
}

bool MarkerTracker::Impl::PartialOk(const Leg& leg, const Slot& s,
                                    const OutlineFit& fit,
                                    double tolerance) const {
  if (!fit.ok) return false;
  if (!(s.radius > 0) && !(fit.sd_px <= kUnsizedPartialMaxSdPx)) return false;
  const double radius = s.radius > 0 ? s.radius : MeanRadius(leg);
  if (!(radius > 0)) return false;
  return std::abs(fit.radius_px / radius - 1) <= tolerance;
}

bool MarkerTracker::Impl::MeasurementOk(const Leg& leg, const Slot& s,
                                        Detection& d) const {
  const double tolerance =
      s.has_pos ? kPartialRadiusTolerance : kReacquirePartialRadiusTolerance;
  if (d.partial) return PartialOk(leg, s, d.fit, tolerance);
  if (ShapeOk(leg, s, d)) return true;
  if (!PartialOk(leg, s, d.fit, tolerance)) return false;
  d.partial = true;
  d.pixel = d.fit.pixel;
  d.radius_px = d.fit.radius_px;
  d.sd_px = d.fit.sd_px;
  return true;
}

double MarkerTracker::Impl::WalkerScaleAt(int f) const {
  double sum = 0;
  int n = 0;
  if (f >= frame) {
    for (const Leg& leg : legs) {
      for (const Slot& s : leg.slots) {
        if (s.radius > 0) sum += s.radius, ++n;
      }
    }
  } else if (const TrackerFrame* tf = const_cast<Impl*>(this)->RecentFrame(f)) {
    for (const auto& leg : tf->legs) {
      for (const TrackedMarker& tm : leg) {
        if (tm.radius_px > 0) sum += tm.radius_px, ++n;
      }
    }
  }
  return n ? sum / n : 0;
}

double MarkerTracker::Impl::ExpectedRadiusAt(int leg_index, int j,
                                             int f) const {
  const Leg& leg = legs[leg_index];
  const double now =
      leg.slots[j].radius > 0 ? leg.slots[j].radius : MeanRadius(leg);
  const double then = WalkerScaleAt(f), scale_now = WalkerScaleAt(frame);
  return then > 0 && scale_now > 0 ? now * then / scale_now : now;
}

}  // namespace coplanar
