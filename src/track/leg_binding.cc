// Level 2: measurements accepted by the legs' links, lost joints found again,
// backfill (see tracker_impl.h).
#include <algorithm>
#include <cmath>

#include "tracker_impl.h"

namespace coplanar {

void MarkerTracker::Impl::LinkRange(const Leg& leg, int k, double scale,
                                    double* lo, double* hi) const {
  const double now = MeanRadius(leg);
  const double l = leg.link[k] * (now > 0 && scale > 0 ? scale / now : 1.0);
  *lo = *hi = l;
  if (!(scale > 0)) return;
  if (leg.link_hi[k] > 0) {
    *lo = std::min(*lo, leg.link_lo[k] * scale);
    *hi = std::max(*hi, leg.link_hi[k] * scale);
    return;
  }
  // Never measured (its length borrowed from another leg): the lengths
  // the other legs' link was seen at -- the legs swing in opposite phase,
  // so a borrowed current length alone can be far from this leg's.
  for (const Leg& o : legs) {
    if (&o == &leg || o.link_hi.size() != leg.link_hi.size() ||
        !(o.link_hi[k] > 0)) {
      continue;
    }
    *lo = std::min(*lo, o.link_lo[k] * scale);
    *hi = std::max(*hi, o.link_hi[k] * scale);
  }
}

bool MarkerTracker::Impl::LinkFits(const Leg& leg, int k, double length,
                                   double scale, double tolerance,
                                   double* excess) const {
  double lo, hi;
  LinkRange(leg, k, scale, &lo, &hi);
  const double e = length < lo   ? (lo - length) / lo
                   : length > hi ? (length - hi) / hi
                                 : 0.0;
  if (excess) *excess = e;
  return e <= tolerance;
}

void MarkerTracker::Impl::UpdateBorrowed(int leg_index) {
  Leg& leg = legs[leg_index];
  for (size_t k = 0; k < leg.link.size(); ++k) {
    if (!leg.borrowed[k]) continue;
    for (size_t l = 0; l < legs.size(); ++l) {
      const Leg& o = legs[l];
      if (static_cast<int>(l) == leg_index ||
          o.link.size() != leg.link.size() || o.borrowed[k] ||
          !(o.link[k] > 0)) {
        continue;
      }
      double scale = 1.0;
      for (size_t q = 0; q < leg.link.size(); ++q) {
        if (q != k && !leg.borrowed[q] && leg.link[q] > 0 && !o.borrowed[q] &&
            o.link[q] > 0) {
          scale = leg.link[q] / o.link[q];
          break;
        }
      }
      leg.link[k] = o.link[k] * scale;
      break;
    }
  }
}

// Whether joint j at pos[j] keeps the lengths of its links to the joints
// next to it that have a position this frame (have[]): their running
// lengths, or with `range` (a joint back after a gap) the range of lengths
// each link was seen at (Leg::link_lo/hi).
bool MarkerTracker::Impl::LinksOk(const Leg& leg, const std::vector<Vec2>& pos,
                                  const std::vector<bool>& have, int j,
                                  double tolerance, bool range) const {
  const int n = static_cast<int>(pos.size());
  const double scale = MeanRadius(leg);
  for (int k : {j - 1, j + 1}) {
    if (k < 0 || k >= n || !have[k]) continue;
    const int link = std::min(j, k);
    const double expected = leg.link[link];
    if (!(expected > 0)) continue;
    const double length = (pos[j] - pos[k]).norm();
    if (range) {
      if (!LinkFits(leg, link, length, scale, tolerance)) return false;
    } else if (std::abs(length - expected) > tolerance * expected) {
      return false;
    }
  }
  return true;
}

void MarkerTracker::Impl::AcceptMeasurements(Leg& leg,
                                             std::vector<Detection>& all) {
  const int n = static_cast<int>(leg.slots.size());
  std::vector<Vec2> pos(n);
  std::vector<bool> have(n, false);
  std::vector<double> residual(n, 0);
  for (int j = 0; j < n; ++j) {
    Slot& s = leg.slots[j];
    s.det = -1;
    if (s.blob < 0) continue;
    const Blob* blob = FindBlob(leg, s.blob);
    if (!blob || blob->det < 0) continue;
    Detection& d = all[blob->det];
    const bool was_partial = d.partial;
    if (!MeasurementOk(leg, s, d)) {
      ++stats.refused_partial;
      continue;
    }
    if (d.partial && !was_partial) {
      ++stats.measured_partial;
      Blob* b = FindBlob(leg, s.blob);
      if (b && !b->history.empty() && b->history.back().frame == frame) {
        b->history.back().pixel = d.pixel;
        b->history.back().sd_px = d.sd_px;
        b->history.back().radius = d.radius_px;
        b->history.back().partial = true;
      }
      if (b) b->p = b->last = d.pixel;
    } else if (d.partial) {
      ++stats.measured_partial;
    }
    pos[j] = d.pixel;
    have[j] = true;
    residual[j] =
        s.has_pos ? (d.pixel - (s.p + s.v)).norm() / SlotGate(leg, s) : 0.0;
    s.det = blob->det;
  }
  // Resolve broken links: refuse the measurement that fits its own
  // prediction worse, until the chain is consistent. A link not measured in
  // the previous frame (an end back after a gap) may have turned meanwhile:
  // it is held to the range of lengths it was seen at.
  const double scale = MeanRadius(leg);
  for (;;) {
    int worst = -1;
    for (int j = 0; j + 1 < n; ++j) {
      if (!have[j] || !have[j + 1] || !(leg.link[j] > 0)) continue;
      const double length = (pos[j] - pos[j + 1]).norm();
      const Slot& a = leg.slots[j];
      const Slot& b = leg.slots[j + 1];
      const bool returning =
          a.misses > 0 || !a.has_pos || b.misses > 0 || !b.has_pos;
      const double last = leg.link_last[j] > 0 ? leg.link_last[j] : leg.link[j];
      if (returning
              ? LinkFits(leg, j, length, scale, options.link_tolerance)
              : std::abs(length - last) <= options.link_tolerance * last) {
        continue;
      }
      worst = residual[j] >= residual[j + 1] ? j : j + 1;
      break;
    }
    if (worst < 0) break;
    ++stats.refused_geometry;
    have[worst] = false;
    Slot& s = leg.slots[worst];
    s.det = -1;
    if (Blob* blob = FindBlob(leg, s.blob)) blob->slot = -1;
    s.blob = -1;
  }
}

// Largest image displacement, from frame f to now, of the leg's joints
// measured in both.
double MarkerTracker::Impl::LegMotionSince(
    int leg_index, int f, const std::vector<bool>& measured,
    const std::vector<Detection>& all) const {
  const TrackerFrame* tf = const_cast<Impl*>(this)->RecentFrame(f);
  if (!tf || f >= frame) return 0;
  const Leg& leg = legs[leg_index];
  double most = 0;
  for (size_t k = 0; k < leg.slots.size(); ++k) {
    const TrackedMarker& then = tf->legs[leg_index][k];
    if (!measured[k] || leg.slots[k].det < 0 ||
        then.status != MarkerStatus::kDetected) {
      continue;
    }
    most = std::max(most, (all[leg.slots[k].det].pixel - then.pixel).norm());
  }
  return most;
}

// Whether the earlier measurements of `blob` kept the lengths of joint j's
// links to the neighbours detected in those frames (a rigid leg), over at
// least two frames besides the current one.
bool MarkerTracker::Impl::RigidHistory(int leg_index, const Blob& blob, int j,
                                       int frames) const {
  const Leg& leg = legs[leg_index];
  const int n = static_cast<int>(leg.slots.size());
  int checked = 0;
  for (auto it = blob.history.rbegin(); it != blob.history.rend(); ++it) {
    const int f = it->frame;
    if (f >= frame) continue;
    if (frame - f >
        kRigidHistorySpan * options.confirm_frames + kRigidHistorySlackFrames)
      break;
    const TrackerFrame* tf = const_cast<Impl*>(this)->RecentFrame(f);
    if (!tf) break;
    // The leg's scale (mean marker radius) then: the walker's distance
    // changes every length alike.
    double scale = 0;
    int radii = 0;
    for (const TrackedMarker& tm : tf->legs[leg_index]) {
      if (tm.radius_px > 0) scale += tm.radius_px, ++radii;
    }
    scale = radii ? scale / radii : 0;
    bool any = false;
    for (int k : {j - 1, j + 1}) {
      if (k < 0 || k >= n || !(leg.link[std::min(j, k)] > 0)) continue;
      const TrackedMarker& tm = tf->legs[leg_index][k];
      if (tm.status != MarkerStatus::kDetected) continue;
      const double length = (it->pixel - tm.pixel).norm();
      if (!LinkFits(leg, std::min(j, k), length, scale,
                    kRigidToleranceFraction * options.link_tolerance)) {
        return false;
      }
      any = true;
    }
    checked += any;
  }
  return checked >= frames;
}

void MarkerTracker::Impl::Backfill(int leg_index, int j, const Blob& blob) {
  // Earlier blobs less round than the blob at its roundest, or smaller than
  // it at its fullest in the frames around, were partly hidden (e.g. a
  // marker coming out from behind the other leg). Only nearby frames are
  // compared for size: the marker's depth, hence its area, changes by up
  // to ~6 % a frame (a walker going away obliquely, a foot in swing).
  constexpr int kAreaFrames = 2;
  double circ = legs[leg_index].slots[j].circularity;
  for (const Blob::Seen& h : blob.history) {
    circ = std::max(circ, h.circularity);
  }
  auto area_near = [&](int f) {
    double a = 0;
    for (const Blob::Seen& h : blob.history) {
      if (std::abs(h.frame - f) <= kAreaFrames) a = std::max(a, h.area);
    }
    if (frame - f <= kAreaFrames) {
      a = std::max(a, legs[leg_index].slots[j].area);
    }
    return a;
  };
  // Every frame filled in is one in which the joint was not measured, as
  // for a marker coming back (see TrackerOptions::returning_cover_score):
  // going back in time from the blob's current (accepted) measurement,
  // each earlier one is compared with the running size and roundness of
  // those accepted after it.
  double ref_area = 0, ref_circ = 0;
  for (auto it = blob.history.rbegin(); it != blob.history.rend(); ++it) {
    const Blob::Seen& h = *it;
    const int f = h.frame;
    if (f >= frame) {
      ref_area = h.area;
      ref_circ = h.circularity;
      continue;
    }
    const double loss = (1 - h.circularity / circ) +
                        kAreaLossWeight * (1 - h.area / area_near(f));
    // Whether a disc fitted to the blob has the marker's size then (see
    // kReacquirePartialRadiusTolerance).
    auto sized = [&](double radius) {
      return std::abs(radius / ExpectedRadiusAt(leg_index, j, f) - 1) <=
             kReacquirePartialRadiusTolerance;
    };
    bool partial = h.partial;
    Vec2 px = h.pixel;
    double sd_px = h.sd_px;
    if (!partial) {
      // The shape tests are for centroids: a blob that fails them is
      // partly covered, filled in by its disc fit when it has one of the
      // marker's size.
      const bool whole =
          !(options.partial_shape_loss > 0 &&
            loss > ShapeTolerance(std::sqrt(area_near(f) / M_PI))) &&
          !(options.returning_cover_score > 0 && ref_area > 0 &&
            CoverScore(h.area, h.circularity, h.edge_deficit, ref_area,
                       ref_circ) > options.returning_cover_score);
      if (!whole) {
        if (!h.fit.ok || !sized(h.fit.radius_px)) continue;
        partial = true;
        px = h.fit.pixel;
        sd_px = h.fit.sd_px;
      }
    } else if (!sized(h.radius)) {
      // A partly covered blob measured by its disc is filled in as such.
      continue;
    }
    if (ref_area > 0 && !partial) {
      ref_area = Blend(ref_area, h.area, kSlotAreaMean);
      ref_circ = Blend(ref_circ, h.circularity, kSlotShapeMean);
    }
    TrackerFrame* tf = RecentFrame(f);
    if (!tf) continue;
    TrackedMarker& tm = tf->legs[leg_index][j];
    if (tm.status == MarkerStatus::kDetected) continue;
    tm.pixel = px;
    tm.status = MarkerStatus::kDetected;
    tm.sd_px = sd_px;
    tm.detection = -1;
    tm.radius_px = blob.radius;
    ++stats.backfilled;
    first_revised = first_revised < 0 ? f : std::min(first_revised, f);
  }
}

bool MarkerTracker::Impl::LostJointCost(int leg_index, int j, const Blob& blob,
                                        const Detection& d,
                                        const std::vector<Vec2>& pos,
                                        const std::vector<bool>& have,
                                        const std::vector<bool>& measured,
                                        const std::vector<Detection>& all,
                                        double* cost) const {
  const Leg& leg = legs[leg_index];
  const Slot& s = leg.slots[j];
  const int n = static_cast<int>(leg.slots.size());
  // A lost joint: a blob followed for a few frames, of the size of
  // the leg's other markers, in vertical order among them, keeping
  // its link lengths to its neighbours now and in the frames before.
  // It must have appeared after the joint was last seen and move
  // (static look-alikes in the scene do not; a marker that stands
  // still for a while is taken once it moves, with backfill). As at
  // acquisition, the motion is the chain's: the blob itself must have
  // moved kReacquireMotionMin of the chain length since it appeared
  // (a knee in stance moves slowly), and it or one of the leg's
  // joints measured now and then kReacquireMotion.
  // At the end of the stream (Finish) a joint back in the last frames
  // cannot wait for more: one frame will do, its links held tighter.
  const bool short_history = blob.hits < options.confirm_frames;
  if (short_history && !finishing) return false;
  if (blob.birth_frame < s.last_seen) return false;
  const double chain = ChainLength(leg);
  if (chain > 0 && !short_history &&
      (blob.moved < kReacquireMotionMin * chain ||
       std::max(blob.moved,
                LegMotionSince(leg_index, blob.birth_frame, measured, all)) <
           kReacquireMotion * chain)) {
    return false;
  }
  const double mean_area = MeanArea(leg);
  if (!(s.area > 0) && mean_area > 0 &&
      (d.area_px > kNewJointAreaRatio * mean_area ||
       d.area_px < mean_area / kNewJointAreaRatio)) {
    return false;
  }
  bool ok = true;
  int constraints = 0;
  const double scale = MeanRadius(leg);
  *cost = 1.0;
  for (int k = 0; k < n && ok; ++k) {
    if (k == j || !have[k]) continue;
    // Image height orders it only against the leg's top joint (the
    // thigh hangs from the waist); the joints below may pass each
    // other (an ankle above its knee in running swing): which joint
    // the blob is, is told by the lengths of its links, now and in
    // the frames before (RigidHistory), not by its height.
    if (k == 0 || j == 0) {
      ok = k < j ? pos[k].y() < d.pixel.y() : pos[k].y() > d.pixel.y();
    }
    double expected = 0;
    bool all_known = true;
    for (int m = std::min(j, k); m < std::max(j, k); ++m) {
      all_known = all_known && leg.link[m] > 0;
      expected += leg.link[m];
    }
    if (!ok || !all_known) continue;
    const double length = (d.pixel - pos[k]).norm();
    if (std::abs(j - k) == 1) {
      // The link may have turned and the walker moved since the joint
      // was last seen: its length must lie in the range the link was
      // seen at (relative to the markers' size, i.e. depth).
      const int link = std::min(j, k);
      ok = LinkFits(leg, link, length, scale,
                    options.link_tolerance *
                        (short_history ? kRigidToleranceFraction : 1.0));
      *cost += std::abs(length - leg.link[link]) / leg.link[link] /
               options.link_tolerance;
      ++constraints;
    } else {
      double longest = 0;
      for (int m = std::min(j, k); m < std::max(j, k); ++m) {
        double lo, hi;
        LinkRange(leg, m, scale, &lo, &hi);
        longest += hi;
      }
      ok = length <= longest * (1 + options.link_tolerance) &&
           length >= kMinSkipLinkFraction * expected;
    }
  }
  if (!ok || constraints == 0) return false;
  return RigidHistory(leg_index, blob, j, short_history ? blob.hits - 1 : 2);
}

void MarkerTracker::Impl::Rebind(int leg_index, std::vector<Detection>& all) {
  Leg& leg = legs[leg_index];
  const int n = static_cast<int>(leg.slots.size());
  // Positions this frame: accepted measurements, else predictions.
  std::vector<Vec2> pos(n);
  std::vector<bool> have(n, false), measured(n, false);
  bool any_anchor = false;
  for (int j = 0; j < n; ++j) {
    const Slot& s = leg.slots[j];
    if (s.det >= 0) {
      pos[j] = all[s.det].pixel;
      have[j] = measured[j] = true;
    } else if (s.has_pos) {
      pos[j] = s.p + s.v;
      have[j] = true;
    }
    any_anchor = any_anchor || have[j];
  }
  if (!any_anchor) return;
  struct Option {
    double cost;
    int slot;
    size_t blob;
  };
  std::vector<Option> choices;
  for (int j = 0; j < n; ++j) {
    const Slot& s = leg.slots[j];
    if (s.blob >= 0 || s.det >= 0) continue;
    for (size_t b = 0; b < leg.blobs.size(); ++b) {
      const Blob& blob = leg.blobs[b];
      if (blob.det < 0 || blob.slot >= 0 || blob.clutter) continue;
      Detection& d = all[blob.det];
      // A partly covered blob (measured by its disc) is taken with the
      // marker's size (MeasurementOk; tighter for a lost joint).
      if (!MeasurementOk(leg, s, d)) continue;
      double cost;
      if (s.has_pos) {
        // A predicted joint: near its prediction, and moving like it (a
        // static look-alike does not).
        const double dist = (d.pixel - (s.p + s.v)).norm();
        const double gate = SlotGate(leg, s);
        if (dist > gate) continue;
        // It appeared after the joint was last seen, and once it has a
        // velocity, that velocity is the joint's (within half of it).
        if (blob.birth_frame <= s.last_seen) continue;
        if (blob.hits >= 2 &&
            (blob.v - s.v).norm() >
                kVelocityMatchFraction * s.v.norm() + kVelocityMatchPx) {
          continue;
        }
        cost = dist / gate;
      } else if (!LostJointCost(leg_index, j, blob, d, pos, have, measured, all,
                                &cost)) {
        continue;
      }
      choices.push_back({cost, j, b});
    }
  }
  std::sort(choices.begin(), choices.end(),
            [](const Option& a, const Option& b) { return a.cost < b.cost; });
  for (const Option& c : choices) {
    Slot& s = leg.slots[c.slot];
    Blob& blob = leg.blobs[c.blob];
    if (s.blob >= 0 || blob.slot >= 0) continue;
    const Detection& d = all[blob.det];
    std::vector<Vec2> p2 = pos;
    std::vector<bool> h2 = measured;
    p2[c.slot] = d.pixel;
    const bool was_lost = !s.has_pos;
    if (!LinksOk(leg, p2, h2, c.slot, options.link_tolerance, was_lost)) {
      continue;
    }
    s.blob = blob.id;
    blob.slot = c.slot;
    s.det = blob.det;
    pos[c.slot] = d.pixel;
    have[c.slot] = measured[c.slot] = true;
    ++stats.reacquired;
    if (was_lost) Backfill(leg_index, c.slot, blob);
  }
}

}  // namespace coplanar
