#include "coplanar/track/tracker.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "coplanar/core/error.h"

namespace coplanar {
namespace {

// Re-acquiring a lost joint: the chain (the blob or one of the leg's
// measured joints) must have moved this fraction of the chain length since
// the blob appeared, and the blob itself at least kReacquireMotionMin
// (acquisition asks 2 % of every marker of a chain too).
constexpr double kReacquireMotion = 0.05;
constexpr double kReacquireMotionMin = 0.02;
// A partly covered blob's circle has the marker's radius within this
// fraction (the fit ties it to the radius given in the search window).
constexpr double kPartialRadiusTolerance = 0.25;
// A lost joint re-acquired from a partly covered blob, and the partial
// measurements backfilled before it, need a circle of the marker's size
// within this fraction: with no prediction to hold it, a circle fitted
// without the marker's size (the first frames, searched whole) shrinks
// with the cover and its centre moves by the radius lost (720p clutter
// clip: radii 6.1 -> 5.0 over 7 frames while 10 -> 50 % covered, centres
// 0.6 -> 2.8 px off). The disc fit ties its radius to the tracker's with
// sd 4 %: this is 2.5 sd.
constexpr double kReacquirePartialRadiusTolerance = 0.10;
// A marker never measured whole has no size of its own: its disc fit is
// tied to the leg's other markers' size (another depth), so it is taken
// partly covered only while its fit's sd is at most this, pixels per axis
// (an expected 2D error of 0.85 px). Fitted to one clip: on the running
// clip at 20 deg the far waist, first seen behind the arm, gave fits of
// sd 0.5-0.65 px 0.3-1.0 px off at 15-25 % covered.
constexpr double kUnsizedPartialMaxSdPx = 0.6;
// A leg found in part is compared with a tracked leg: its top joint lies
// within this fraction of that leg's chain length of the other's height
// (the waists share the pelvis), the joints below within 2x and 3x as
// much (the swing leg's knee and ankle rise).
constexpr double kRefHeightTolerance = 0.25;

using Vec2 = Eigen::Vector2d;

[[noreturn]] void BadOption(const std::string& field, double value,
                            const std::string& need) {
  ThrowBadOption("TrackerOptions." + field, value, need);
}

// A track of one blob of a leg's colour (marker or clutter).
struct Blob {
  int id = 0;
  Vec2 p{0, 0};          // current estimate (last measurement or prediction)
  Vec2 v{0, 0};          // pixels per frame
  Vec2 last{0, 0};       // last measurement
  Vec2 birth{0, 0};      // first measurement
  int birth_frame = 0;
  bool has_v = false;
  int hits = 0;
  int misses = 0;        // frames since the last measurement
  double radius = 0, area = 0, circularity = 0;
  double moved = 0;      // largest distance from `birth`, pixels
  double residual = 0;   // running prediction residual / gate
  int slot = -1;         // bound joint index, -1 when unbound
  bool clutter = false;  // seen beside a fully measured leg
  int det = -1;          // this frame's detection (index into all detections)
  struct Seen {
    int frame;
    Vec2 pixel;
    double area, circularity, edge_deficit;
    double sd_px;  // the detection's position sd
    double radius;
    bool partial;  // measured by its outline's circle (partly covered)
  };
  std::deque<Seen> history;  // measurements, oldest first
};

struct Slot {
  bool has_pos = false;
  Vec2 p{0, 0}, v{0, 0}, last{0, 0};
  int misses = 0;
  double area = 0, radius = 0, circularity = 0;  // running, when seen
  int blob = -1;  // bound blob id
  int det = -1;   // accepted detection this frame
  int last_seen = -1;  // frame of the last accepted detection
  double area_seen = 0;  // running area at the last accepted detection
};

struct Leg {
  std::vector<Slot> slots;
  std::vector<double> link;  // running pixel length of link k (0 = unknown)
  // Range of link k's measured pixel lengths in units of the leg's mean
  // marker radius (0 = never measured): the link's image length changes
  // with depth (as the radii do) and with its orientation when the leg's
  // plane is not fronto-parallel.
  std::vector<double> link_lo, link_hi;
  // Link k's pixel length in the previous frame, where both its ends were
  // measured (0 = not): a link measured in consecutive frames is held to
  // it, since in an oblique view its image length changes faster than the
  // running length follows (the shank swinging in depth).
  std::vector<double> link_last;
  std::vector<bool> borrowed;  // link k not measured yet: from another leg
  std::vector<Blob> blobs;
  int next_id = 0;
  bool found = false;
};

}  // namespace

void TrackerOptions::Check() const {
  if (max_predicted_frames < 0 || max_predicted_frames > 1000) {
    BadOption("max_predicted_frames", max_predicted_frames, "need 0 .. 1000");
  }
  if (!(gate_min_px > 0)) BadOption("gate_min_px", gate_min_px, "need > 0");
  if (!(gate_leg_fraction > 0) || gate_leg_fraction > 2) {
    BadOption("gate_leg_fraction", gate_leg_fraction, "need 0 < f <= 2");
  }
  if (!(gate_radii > 0)) BadOption("gate_radii", gate_radii, "need > 0");
  if (!(gate_growth >= 0) || gate_growth > 5) {
    BadOption("gate_growth", gate_growth, "need 0 .. 5");
  }
  if (!(velocity_gain > 0) || velocity_gain > 1) {
    BadOption("velocity_gain", velocity_gain, "need 0 < g <= 1");
  }
  if (!(link_tolerance > 0) || link_tolerance >= 1) {
    BadOption("link_tolerance", link_tolerance, "need 0 < t < 1");
  }
  if (!(partial_shape_loss >= 0)) {
    BadOption("partial_shape_loss", partial_shape_loss, "need >= 0");
  }
  if (!(returning_cover_score >= 0)) {
    BadOption("returning_cover_score", returning_cover_score,
              "need >= 0 (0 disables)");
  }
  if (!(merged_area_ratio >= 1)) {
    BadOption("merged_area_ratio", merged_area_ratio, "need >= 1");
  }
  if (!(link_ratio_max >= 1)) {
    BadOption("link_ratio_max", link_ratio_max, "need >= 1");
  }
  if (!(max_link_angle_deg > 0) || max_link_angle_deg > 90) {
    BadOption("max_link_angle_deg", max_link_angle_deg, "need 0 < a <= 90");
  }
  if (!(max_bend_deg > 0) || max_bend_deg > 180) {
    BadOption("max_bend_deg", max_bend_deg, "need 0 < a <= 180");
  }
  if (!(min_link_radii >= 0)) {
    BadOption("min_link_radii", min_link_radii, "need >= 0");
  }
  if (!(radius_ratio_max >= 1)) {
    BadOption("radius_ratio_max", radius_ratio_max, "need >= 1");
  }
  if (confirm_frames < 1 || confirm_frames > 1000) {
    BadOption("confirm_frames", confirm_frames, "need 1 .. 1000");
  }
  if (!(confirm_motion >= 0)) {
    BadOption("confirm_motion", confirm_motion, "need >= 0");
  }
  if (history_frames < 0 || history_frames > 100000) {
    BadOption("history_frames", history_frames, "need 0 .. 100000");
  }
  if (clutter_max_misses < 0 || clutter_max_misses > 1000) {
    BadOption("clutter_max_misses", clutter_max_misses, "need 0 .. 1000");
  }
}

struct MarkerTracker::Impl {
  MarkerSet markers;
  TrackerOptions options;
  std::vector<Leg> legs;
  int frame = -1;
  int first_revised = -1;
  std::deque<TrackerFrame> recent;
  TrackerStats stats;

  double ChainLength(const Leg& leg) const {
    double sum = 0;
    for (double l : leg.link) {
      if (!(l > 0)) return 0;
      sum += l;
    }
    return sum;
  }
  double MeanRadius(const Leg& leg) const {
    double sum = 0;
    int n = 0;
    for (const Slot& s : leg.slots) {
      if (s.radius > 0) sum += s.radius, ++n;
    }
    return n ? sum / n : 0;
  }
  double BaseGate(const Leg& leg, double radius) const {
    const double chain = ChainLength(leg);
    if (chain > 0) {
      return std::max(options.gate_min_px, options.gate_leg_fraction * chain);
    }
    const double r = radius > 0 ? radius : markers.min_radius_px;
    return std::max(options.gate_min_px, options.gate_radii * r);
  }
  double SlotGate(const Leg& leg, const Slot& s) const {
    return BaseGate(leg, s.radius > 0 ? s.radius : MeanRadius(leg)) *
           (1 + options.gate_growth * s.misses);
  }
  // The pixel lengths link k may have at a leg scale (mean marker radius)
  // `scale`: its running length (taken to the scale) and the lengths it was
  // measured at, relative to the marker radius, over the clip so far.
  void LinkRange(const Leg& leg, int k, double scale, double* lo,
                 double* hi) const {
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
  // Whether `length` fits link k's range at `scale` within `tolerance`
  // (relative); *excess = how far outside the range, relative (0 inside).
  bool LinkFits(const Leg& leg, int k, double length, double scale,
                double tolerance, double* excess = nullptr) const {
    double lo, hi;
    LinkRange(leg, k, scale, &lo, &hi);
    const double e = length < lo ? (lo - length) / lo
                     : length > hi ? (length - hi) / hi
                                   : 0.0;
    if (excess) *excess = e;
    return e <= tolerance;
  }
  Blob* FindBlob(Leg& leg, int id) {
    for (Blob& b : leg.blobs) {
      if (b.id == id) return &b;
    }
    return nullptr;
  }
  // Shape tolerance: small markers' shapes are noisier (and a given loss
  // biases their centroid by fewer pixels).
  double ShapeTolerance(double radius) const {
    return options.partial_shape_loss *
           std::max(1.0, 8.0 / std::max(radius, 1.0));
  }
  // How far a blob is from a whole marker of running area `area` and
  // circularity `circ`: the area lost, the roundness lost and the outline
  // deficit beyond a whole marker's median, each in units of its spread over
  // whole markers (1 = their 1 % tail; see TrackerOptions::
  // returning_cover_score), summed.
  static double CoverScore(double blob_area, double blob_circ,
                           double edge_deficit, double area, double circ) {
    constexpr double kAreaSpread = 0.07;   // 1 - area / running area
    constexpr double kCircSpread = 0.06;   // 1 - circularity / running
    constexpr double kEdgeMedian = 0.14;   // Detection::edge_deficit_px
    constexpr double kEdgeSpread = 0.14;
    return std::max(0.0, 1 - blob_area / area) / kAreaSpread +
           std::max(0.0, 1 - blob_circ / circ) / kCircSpread +
           std::max(0.0, edge_deficit - kEdgeMedian) / kEdgeSpread;
  }
  // The walker's size change per frame: a running mean of the ratio of the
  // running areas, before and after the frame, of the markers measured in
  // it (1 = no change; smooth, unlike one frame's blob areas).
  double depth_rate = 1.0;
  // The area a marker not measured in the previous frame should have now,
  // from `area`, its running area (followed since by the size change of
  // the markers measured meanwhile, see Update()).
  //  - Those running areas lag the areas by about a frame, and the size
  //    change is applied after each frame: x depth_rate^2 brings it to now.
  //  - The walker's depth changes along the walking direction, as does
  //    the image x: a marker's size change since it was last seen goes
  //    with its own horizontal displacement, not the leg's. The leg's
  //    markers measured meanwhile changed size by `body` while moving
  //    body_dx pixels; the marker, moving dx, by body^(dx / body_dx) (a
  //    foot in swing moves, hence recedes, about twice as fast as the hip;
  //    a foot in stance not at all), the exponent within 0 .. 2.5.
  double ReturningArea(const Leg& leg, const Slot& s, const Detection& d,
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
    if (std::abs(body_dx) < 2.0) return area;
    const double dx = d.pixel.x() - s.last.x();
    const double e = std::clamp(dx / body_dx, 0.0, 2.5);
    return s.area_seen * std::pow(area / s.area_seen, e);
  }
  // Whether a blob looks like the whole marker: not smaller and less round
  // than the marker usually is (partly hidden), not much larger (merged).
  // Joints never seen compare with the leg's other markers.
  bool ShapeOk(const Leg& leg, const Slot& s, const Detection& d) const {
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
    const double area_weight = 0.5 / (1 + misses);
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
  TrackerFrame* RecentFrame(int f) {
    if (recent.empty()) return nullptr;
    const int first = recent.front().frame;
    if (f < first || f > recent.back().frame) return nullptr;
    return &recent[f - first];
  }

  void AssociateBlobs(Leg& leg, const std::vector<Detection>& all,
                      const std::vector<int>& dets);
  void AcceptMeasurements(Leg& leg, std::vector<Detection>& all);
  // Whether a blob measured by its outline's circle (Detection::fit) is
  // this marker partly covered: the circle's radius is the marker's.
  // `tolerance`: relative radius difference allowed.
  bool PartialOk(const Leg& leg, const Slot& s, const OutlineFit& fit,
                 double tolerance = kPartialRadiusTolerance) const {
    if (!fit.ok) return false;
    if (!(s.radius > 0) && !(fit.sd_px <= kUnsizedPartialMaxSdPx)) return false;
    const double radius = s.radius > 0 ? s.radius : MeanRadius(leg);
    if (!(radius > 0)) return false;
    return std::abs(fit.radius_px / radius - 1) <= tolerance;
  }
  // Whether detection d is joint s's measurement by its shape: whole, or
  // partly covered and measured by its circle (then d becomes the
  // circle's measurement). A lost joint (no prediction to hold the blob
  // to) takes a partial one only when its circle has the marker's size
  // within kReacquirePartialRadiusTolerance.
  bool MeasurementOk(const Leg& leg, const Slot& s, Detection& d) const {
    const double tolerance = s.has_pos ? kPartialRadiusTolerance
                                       : kReacquirePartialRadiusTolerance;
    if (d.partial) return PartialOk(leg, s, d.fit, tolerance);
    if (ShapeOk(leg, s, d)) return true;
    if (!PartialOk(leg, s, d.fit, tolerance)) return false;
    d.partial = true;
    d.pixel = d.fit.pixel;
    d.radius_px = d.fit.radius_px;
    d.sd_px = d.fit.sd_px;
    return true;
  }
  void Rebind(int leg_index, std::vector<Detection>& all);
  // ... over at least `frames` earlier frames.
  bool RigidHistory(int leg_index, const Blob& blob, int j, int frames) const;
  // Finish(): the stream has ended (see MarkerTracker::Finish).
  bool finishing = false;
  std::vector<Detection> last_detections;  // the last frame's (as measured)
  double LegMotionSince(int leg_index, int f, const std::vector<bool>& measured,
                        const std::vector<Detection>& all) const;
  // A borrowed link follows the other leg's, scaled by the ratio of a link
  // both legs have measured (the legs are equally long).
  void UpdateBorrowed(int leg_index) {
    Leg& leg = legs[leg_index];
    for (size_t k = 0; k < leg.link.size(); ++k) {
      if (!leg.borrowed[k]) continue;
      for (size_t l = 0; l < legs.size(); ++l) {
        const Leg& o = legs[l];
        if (static_cast<int>(l) == leg_index || o.link.size() != leg.link.size() ||
            o.borrowed[k] || !(o.link[k] > 0)) {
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
  void Backfill(int leg_index, int j, const Blob& blob);
  // Mean radius of the markers with a size in the frame's result (all
  // legs), or of the slots now when f is the current frame; 0 if none.
  double WalkerScaleAt(int f) const {
    double sum = 0;
    int n = 0;
    if (f >= frame) {
      for (const Leg& leg : legs) {
        for (const Slot& s : leg.slots) {
          if (s.radius > 0) sum += s.radius, ++n;
        }
      }
    } else if (const TrackerFrame* tf =
                   const_cast<Impl*>(this)->RecentFrame(f)) {
      for (const auto& leg : tf->legs) {
        for (const TrackedMarker& tm : leg) {
          if (tm.radius_px > 0) sum += tm.radius_px, ++n;
        }
      }
    }
    return n ? sum / n : 0;
  }
  // The radius joint j's marker had at frame f: its running radius now
  // (or the leg's markers') taken back by the walker's size change.
  double ExpectedRadiusAt(int leg_index, int j, int f) const {
    const Leg& leg = legs[leg_index];
    const double now =
        leg.slots[j].radius > 0 ? leg.slots[j].radius : MeanRadius(leg);
    const double then = WalkerScaleAt(f), scale_now = WalkerScaleAt(frame);
    return then > 0 && scale_now > 0 ? now * then / scale_now : now;
  }
  double MeanArea(const Leg& leg) const {
    double sum = 0;
    int n = 0;
    for (const Slot& s : leg.slots) {
      if (s.area > 0) sum += s.area, ++n;
    }
    return n ? sum / n : 0;
  }
  void Acquire(int leg_index, const std::vector<Detection>& all);
  bool LinksOk(const Leg& leg, const std::vector<Vec2>& pos,
               const std::vector<bool>& have, int j, double tolerance,
               bool range) const;
};

MarkerTracker::MarkerTracker(const MarkerSet& markers,
                             const TrackerOptions& options)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  markers.Check("marker set");
  impl_->markers = markers;
  impl_->options = options;
  for (const LegMarkers& lm : markers.legs) {
    Leg leg;
    leg.slots.resize(lm.joints.size());
    leg.link.assign(lm.joints.size() - 1, 0.0);
    leg.borrowed.assign(lm.joints.size() - 1, false);
    leg.link_lo.assign(lm.joints.size() - 1, 0.0);
    leg.link_hi.assign(lm.joints.size() - 1, 0.0);
    leg.link_last.assign(lm.joints.size() - 1, 0.0);
    impl_->legs.push_back(std::move(leg));
  }
  impl_->stats.blobs_per_leg.assign(markers.legs.size(), 0);
  impl_->stats.acquisitions.assign(markers.legs.size(), 0);
}

MarkerTracker::~MarkerTracker() = default;

void MarkerTracker::Impl::AssociateBlobs(Leg& leg,
                                         const std::vector<Detection>& all,
                                         const std::vector<int>& dets) {
  struct Pair {
    double cost;
    int blob, det;
  };
  std::vector<Pair> pairs;
  std::vector<Vec2> pred(leg.blobs.size());
  std::vector<double> gate(leg.blobs.size());
  for (size_t b = 0; b < leg.blobs.size(); ++b) {
    Blob& blob = leg.blobs[b];
    blob.det = -1;
    pred[b] = blob.has_v ? Vec2(blob.p + blob.v) : blob.p;
    gate[b] = BaseGate(leg, blob.radius) *
              (1 + options.gate_growth * blob.misses) * (blob.has_v ? 1 : 2);
    // Pairs are taken nearest first. (Not by distance / gate: a track
    // without a velocity or with misses has a wider gate, and a stale
    // duplicate would then take the blob from the track it belongs to.)
    for (int d : dets) {
      const double dist = (all[d].pixel - pred[b]).norm();
      if (dist <= gate[b]) pairs.push_back({dist, static_cast<int>(b), d});
    }
  }
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.cost < b.cost;
  });
  std::vector<bool> det_used(all.size(), false);
  for (const Pair& pr : pairs) {
    Blob& blob = leg.blobs[pr.blob];
    if (blob.det >= 0 || det_used[pr.det]) continue;
    blob.det = pr.det;
    det_used[pr.det] = true;
  }
  for (size_t b = 0; b < leg.blobs.size(); ++b) {
    Blob& blob = leg.blobs[b];
    if (blob.det < 0) {
      ++blob.misses;
      if (blob.has_v) blob.p += blob.v;
      continue;
    }
    const Detection& d = all[blob.det];
    const Vec2 velocity = (d.pixel - blob.last) / (blob.misses + 1);
    if (blob.has_v) {
      const double res = (d.pixel - pred[b]).norm() / gate[b];
      blob.residual = 0.7 * blob.residual + 0.3 * res;
      blob.v = options.velocity_gain * velocity +
               (1 - options.velocity_gain) * blob.v;
    } else {
      blob.v = velocity;
    }
    blob.has_v = true;
    blob.p = blob.last = d.pixel;
    blob.misses = 0;
    ++blob.hits;
    if (!d.partial) {  // a partial blob's area and shape are not the marker's
      blob.radius = 0.7 * blob.radius + 0.3 * d.radius_px;
      blob.area = 0.7 * blob.area + 0.3 * d.area_px;
      blob.circularity = 0.7 * blob.circularity + 0.3 * d.circularity;
    }
    blob.moved = std::max(blob.moved, (d.pixel - blob.birth).norm());
    blob.history.push_back(
        {frame, d.pixel, d.area_px, d.circularity, d.edge_deficit_px,
         d.sd_px, d.radius_px, d.partial});
    while (static_cast<int>(blob.history.size()) > options.history_frames) {
      blob.history.pop_front();
    }
  }
  for (int d : dets) {
    if (det_used[d]) continue;
    Blob blob;
    blob.id = leg.next_id++;
    blob.p = blob.last = blob.birth = all[d].pixel;
    blob.birth_frame = frame;
    blob.hits = 1;
    blob.radius = all[d].radius_px;
    blob.area = all[d].area_px;
    blob.circularity = all[d].circularity;
    blob.det = d;
    if (options.history_frames > 0) {
      blob.history.push_back(
          {frame, blob.p, all[d].area_px, all[d].circularity,
           all[d].edge_deficit_px, all[d].sd_px, all[d].radius_px, all[d].partial});
    }
    leg.blobs.push_back(std::move(blob));
  }
  // Drop tracks that have been missing too long.
  std::vector<Blob> kept;
  kept.reserve(leg.blobs.size());
  for (Blob& blob : leg.blobs) {
    const int limit = blob.slot >= 0 ? options.max_predicted_frames
                                     : options.clutter_max_misses;
    if (blob.misses > limit) {
      if (blob.slot >= 0) leg.slots[blob.slot].blob = -1;
      continue;
    }
    kept.push_back(std::move(blob));
  }
  leg.blobs = std::move(kept);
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
        b->history.back().partial = true;
      }
      if (b) b->p = b->last = d.pixel;
    } else if (d.partial) {
      ++stats.measured_partial;
    }
    pos[j] = d.pixel;
    have[j] = true;
    residual[j] = s.has_pos ? (d.pixel - (s.p + s.v)).norm() / SlotGate(leg, s)
                            : 0.0;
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
bool MarkerTracker::Impl::RigidHistory(int leg_index, const Blob& blob,
                                       int j, int frames) const {
  const Leg& leg = legs[leg_index];
  const int n = static_cast<int>(leg.slots.size());
  int checked = 0;
  for (auto it = blob.history.rbegin(); it != blob.history.rend(); ++it) {
    const int f = it->frame;
    if (f >= frame) continue;
    if (frame - f > 4 * options.confirm_frames + 8) break;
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
                    0.6 * options.link_tolerance)) {
        return false;
      }
      any = true;
    }
    checked += any;
  }
  return checked >= frames;
}

namespace {

// Whether consecutive blobs of a chain kept their distance (within
// `tolerance`, relative) in each of at least `frames` frames where all of
// them were measured, the current one included.
bool RigidChain(const std::vector<const Blob*>& chain, int frames,
                double tolerance) {
  const int k = static_cast<int>(chain.size());
  std::vector<int> pos(k);
  for (int j = 0; j < k; ++j) {
    pos[j] = static_cast<int>(chain[j]->history.size()) - 1;
    if (pos[j] < 0) return false;
  }
  std::vector<double> now(k - 1);
  for (int j = 0; j + 1 < k; ++j) {
    now[j] = (chain[j]->history[pos[j]].pixel -
              chain[j + 1]->history[pos[j + 1]].pixel)
                 .norm();
  }
  int common = 0;
  // Walk the histories backwards, frame by frame.
  for (int f = chain[0]->history[pos[0]].frame; f >= 0; --f) {
    bool all = true;
    for (int j = 0; j < k && all; ++j) {
      while (pos[j] >= 0 && chain[j]->history[pos[j]].frame > f) --pos[j];
      all = pos[j] >= 0 && chain[j]->history[pos[j]].frame == f;
    }
    bool any_left = true;
    for (int j = 0; j < k; ++j) any_left = any_left && pos[j] >= 0;
    if (!any_left) break;
    if (!all) continue;
    for (int j = 0; j + 1 < k; ++j) {
      const double length = (chain[j]->history[pos[j]].pixel -
                             chain[j + 1]->history[pos[j + 1]].pixel)
                                .norm();
      if (std::abs(length - now[j]) > tolerance * now[j]) return false;
    }
    if (++common >= frames) return true;
  }
  return false;
}

}  // namespace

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
    const Vec2& px = h.pixel;
    if (f >= frame) {
      ref_area = h.area;
      ref_circ = h.circularity;
      continue;
    }
    const double loss =
        (1 - h.circularity / circ) + 0.5 * (1 - h.area / area_near(f));
    // A partly covered blob measured by its circle is filled in as such;
    // the shape tests are for centroids.
    if (h.partial) {
      // Its circle must have the marker's size then (see
      // kReacquirePartialRadiusTolerance).
      if (!(std::abs(h.radius / ExpectedRadiusAt(leg_index, j, f) - 1) <=
            kReacquirePartialRadiusTolerance)) {
        continue;
      }
    } else if (options.partial_shape_loss > 0 &&
        loss > ShapeTolerance(std::sqrt(area_near(f) / M_PI))) {
      continue;
    }
    if (!h.partial && options.returning_cover_score > 0 && ref_area > 0 &&
        CoverScore(h.area, h.circularity, h.edge_deficit, ref_area,
                   ref_circ) > options.returning_cover_score) {
      continue;
    }
    if (ref_area > 0 && !h.partial) {
      ref_area = 0.5 * ref_area + 0.5 * h.area;
      ref_circ = 0.8 * ref_circ + 0.2 * h.circularity;
    }
    TrackerFrame* tf = RecentFrame(f);
    if (!tf) continue;
    TrackedMarker& tm = tf->legs[leg_index][j];
    if (tm.status == MarkerStatus::kDetected) continue;
    tm.pixel = px;
    tm.status = MarkerStatus::kDetected;
    tm.sd_px = h.sd_px;
    tm.detection = -1;
    tm.radius_px = blob.radius;
    ++stats.backfilled;
    first_revised = first_revised < 0 ? f : std::min(first_revised, f);
  }
}

void MarkerTracker::Impl::Rebind(int leg_index,
                                 std::vector<Detection>& all) {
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
            (blob.v - s.v).norm() > 0.5 * s.v.norm() + 1.0) {
          continue;
        }
        cost = dist / gate;
      } else {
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
        if (short_history && !finishing) continue;
        if (blob.birth_frame < s.last_seen) continue;
        const double chain = ChainLength(leg);
        if (chain > 0 && !short_history &&
            (blob.moved < kReacquireMotionMin * chain ||
             std::max(blob.moved, LegMotionSince(leg_index, blob.birth_frame,
                                                 measured, all)) <
                 kReacquireMotion * chain)) {
          continue;
        }
        const double mean_area = MeanArea(leg);
        if (!(s.area > 0) && mean_area > 0 &&
            (d.area_px > 2 * mean_area || d.area_px < 0.5 * mean_area)) {
          continue;
        }
        bool ok = true;
        int constraints = 0;
        const double scale = MeanRadius(leg);
        cost = 1.0;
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
            ok = LinkFits(leg, link, length, scale, options.link_tolerance * (short_history ? 0.6 : 1.0));
            cost += std::abs(length - leg.link[link]) / leg.link[link] /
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
                 length >= 0.3 * expected;
          }
        }
        if (!ok || constraints == 0) continue;
        if (!RigidHistory(leg_index, blob, j,
                          short_history ? blob.hits - 1 : 2)) {
          continue;
        }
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

void MarkerTracker::Impl::Acquire(int leg_index,
                                  const std::vector<Detection>& all) {
  Leg& leg = legs[leg_index];
  const int n = static_cast<int>(leg.slots.size());
  std::vector<size_t> cand;
  for (size_t b = 0; b < leg.blobs.size(); ++b) {
    const Blob& blob = leg.blobs[b];
    if (blob.det < 0 || blob.slot >= 0 || blob.clutter) continue;
    if (blob.hits < options.confirm_frames || blob.residual > 0.5) continue;
    if (all[blob.det].partial) continue;  // a chain is found from whole markers
    cand.push_back(b);
  }
  if (cand.size() < 2) return;
  std::sort(cand.begin(), cand.end(), [&](size_t a, size_t b) {
    return all[leg.blobs[a].det].pixel.y() < all[leg.blobs[b].det].pixel.y();
  });
  if (cand.size() > 16) cand.resize(16);  // bound the search
  const int m = static_cast<int>(cand.size());

  // A reference leg already tracked (with known links and >= 2 markers in
  // place) gives the chain's scale and each joint's height; without one
  // only a complete chain is accepted.
  const Leg* ref = nullptr;
  std::vector<double> ref_y(n, NAN);
  double ref_chain = 0;
  for (size_t l = 0; l < legs.size() && !ref; ++l) {
    if (static_cast<int>(l) == leg_index) continue;
    const Leg& o = legs[l];
    if (o.slots.size() != leg.slots.size()) continue;
    const double c = ChainLength(o);
    int placed = 0;
    for (const Slot& s : o.slots) placed += s.has_pos;
    if (!(c > 0) || placed < 2) continue;
    ref = &o;
    ref_chain = c;
    for (int j = 0; j < n; ++j) {
      if (o.slots[j].has_pos) ref_y[j] = o.slots[j].p.y();
    }
  }
  const double max_tan = std::tan(options.max_link_angle_deg * M_PI / 180.0);
  double best = std::numeric_limits<double>::infinity();
  std::vector<int> best_slots;
  std::vector<size_t> best_blobs;

  for (int k = n; k >= 2 && best_blobs.empty(); --k) {
    if (k < n && !ref) break;
    if (k > m) continue;
    // Every subset of k slots (in order), every k candidates (in order).
    std::vector<int> slots(k), idx(k);
    for (int j = 0; j < k; ++j) slots[j] = j;
    for (;;) {
      for (int j = 0; j < k; ++j) idx[j] = j;
      for (;;) {
        // The combination in image order, then every order of its members
        // below the topmost: a lower joint may rise above the one before it
        // (the ankle above the knee in running swing, on stairs).
        std::vector<int> order = idx;
        do {
          std::vector<Vec2> p(k);
          double rmin = 1e18, rmax = 0, moved_max = 0, moved_min = 1e18;
          for (int j = 0; j < k; ++j) {
            const Blob& blob = leg.blobs[cand[order[j]]];
            const Detection& d = all[blob.det];
            p[j] = d.pixel;
            rmin = std::min(rmin, d.radius_px);
            rmax = std::max(rmax, d.radius_px);
            moved_max = std::max(moved_max, blob.moved);
            moved_min = std::min(moved_min, blob.moved);
          }
          bool ok = rmax <= options.radius_ratio_max * rmin;
          // Markers look alike: one much less round than the others is
          // partly hidden.
          double cmax = 0;
          for (int j = 0; j < k; ++j) {
            cmax = std::max(cmax, all[leg.blobs[cand[order[j]]].det].circularity);
          }
          for (int j = 0; j < k && ok; ++j) {
            const Detection& d = all[leg.blobs[cand[order[j]]].det];
            ok = d.circularity >= cmax * (1 - ShapeTolerance(d.radius_px));
          }
          double own_chain = 0, lmin = 1e18, lmax = 0, score = 0;
          for (int j = 0; j + 1 < k && ok; ++j) {
            const Vec2 d = p[j + 1] - p[j];
            const double len = d.norm();
            // The chain's first link (the thigh) hangs from its top joint;
            // the links below swing freely, limited by the bend.
            ok = (j > 0 ||
                  (d.y() > 0 && std::abs(d.x()) <= max_tan * d.y())) &&
                 len >= options.min_link_radii * 0.5 * (rmin + rmax) *
                            (slots[j + 1] - slots[j]);
            const double per_link = len / (slots[j + 1] - slots[j]);
            lmin = std::min(lmin, per_link);
            lmax = std::max(lmax, per_link);
            own_chain += len;
            if (ref) {
              double expected = 0;
              for (int q = slots[j]; q < slots[j + 1]; ++q) {
                expected += ref->link[q];
              }
              const double ratio = len / expected;
              ok = ok && ratio <= 1.5 && ratio >= 1 / 1.5;
              score += std::pow(std::log(ratio), 2);
            }
          }
          ok = ok && lmax <= options.link_ratio_max * lmin;
          // Consecutive links bend by at most max_bend_deg (knee flexion).
          for (int j = 0; j + 2 < k && ok; ++j) {
            if (slots[j + 1] - slots[j] != 1 || slots[j + 2] - slots[j + 1] != 1) {
              continue;
            }
            const Vec2 a = (p[j + 1] - p[j]).normalized();
            const Vec2 b = (p[j + 2] - p[j + 1]).normalized();
            ok = a.dot(b) >= std::cos(options.max_bend_deg * M_PI / 180.0);
          }
          const double chain = k == n ? own_chain : ref_chain;
          ok = ok && moved_max >= options.confirm_motion * chain &&
               moved_min >= 0.02 * chain;
          // A leg is rigid: over the frames its blobs were all seen, each
          // link kept its length (blobs of foliage or noise that flicker
          // between neighbours do not).
          if (ok) {
            std::vector<const Blob*> members(k);
            for (int j = 0; j < k; ++j) members[j] = &leg.blobs[cand[order[j]]];
            // Without another leg to compare with, or with joints missing,
            // ask for longer proof: which joints a partial chain's blobs
            // are is told by a link keeping its length (waist to ankle
            // does not, as the knee flexes), and backfill recovers the
            // frames waited.
            ok = RigidChain(members,
                            ref && k == n ? options.confirm_frames
                                          : 2 * options.confirm_frames,
                            0.6 * options.link_tolerance);
          }
          if (ok && ref) {
            ok = own_chain <= 2 * ref_chain;
            for (int j = 0; j < k && ok; ++j) {
              if (std::isnan(ref_y[slots[j]])) continue;
              // The waists share the pelvis; a lower joint of the leg in
              // swing rises above the other leg's (a running ankle by up
              // to half the chain).
              const double dy = (p[j].y() - ref_y[slots[j]]) / ref_chain;
              ok = std::abs(dy) <=
                   kRefHeightTolerance *
                       (1 + 2.0 * slots[j] / std::max(1, n - 1));
              score += dy * dy * 4;
            }
          }
          if (ok) {
            if (k >= 3) {
              const double mean = own_chain / (slots[k - 1] - slots[0]);
              for (int j = 0; j + 1 < k; ++j) {
                const double per_link =
                    (p[j + 1] - p[j]).norm() / (slots[j + 1] - slots[j]);
                score += std::pow(std::log(per_link / mean), 2);
              }
            }
            score += std::pow(std::log(rmax / rmin), 2);
            if (score < best) {
              best = score;
              best_slots = slots;
              best_blobs.clear();
              for (int j = 0; j < k; ++j) best_blobs.push_back(cand[order[j]]);
            }
          }
        } while (k > 2 && std::next_permutation(order.begin() + 1, order.end()));
        int j = k - 1;
        while (j >= 0 && idx[j] == m - k + j) --j;
        if (j < 0) break;
        ++idx[j];
        for (int q = j + 1; q < k; ++q) idx[q] = idx[q - 1] + 1;
      }
      int j = k - 1;
      while (j >= 0 && slots[j] == n - k + j) --j;
      if (j < 0) break;
      ++slots[j];
      for (int q = j + 1; q < k; ++q) slots[q] = slots[q - 1] + 1;
    }
  }
  if (best_blobs.empty()) return;
  // Bind, initialise the links, and backfill the blobs' earlier frames.
  const int k = static_cast<int>(best_slots.size());
  for (int q = 0; q < k; ++q) {
    Blob& blob = leg.blobs[best_blobs[q]];
    Slot& s = leg.slots[best_slots[q]];
    s.blob = blob.id;
    s.det = blob.det;
    s.has_pos = false;  // initialised from the measurement in Update()
    s.area = blob.area;
    s.circularity = blob.circularity;
    s.radius = blob.radius;
    blob.slot = best_slots[q];
  }
  for (int j = 0; j + 1 < n; ++j) {
    const Slot& a = leg.slots[j];
    const Slot& b = leg.slots[j + 1];
    if (a.det >= 0 && b.det >= 0) {
      leg.link[j] = (all[a.det].pixel - all[b.det].pixel).norm();
    } else if (!(leg.link[j] > 0) && ref) {
      leg.link[j] = ref->link[j];  // borrowed until measured
      leg.borrowed[j] = true;
    }
  }
  for (int q = 0; q < k; ++q) {
    Backfill(leg_index, best_slots[q], leg.blobs[best_blobs[q]]);
  }
  leg.found = true;
  ++stats.acquisitions[leg_index];
}

const TrackerFrame& MarkerTracker::Update(
    const std::vector<Detection>& input) {
  Impl& m = *impl_;
  // A copy: a whole-looking blob judged partly covered becomes its circle's
  // measurement (see MeasurementOk).
  std::vector<Detection> detections = input;
  ++m.frame;
  m.first_revised = -1;
  ++m.stats.frames;
  m.stats.detections += static_cast<long>(detections.size());
  TrackerFrame out;
  out.frame = m.frame;
  out.legs.resize(m.legs.size());
  // The new frame joins the history first so that backfill can reach it.
  for (size_t l = 0; l < m.legs.size(); ++l) {
    out.legs[l].resize(m.legs[l].slots.size());
  }
  m.recent.push_back(out);
  while (static_cast<int>(m.recent.size()) > m.options.history_frames + 1) {
    m.recent.pop_front();
  }
  std::vector<std::vector<double>> area_before(m.legs.size());
  for (size_t l = 0; l < m.legs.size(); ++l) {
    for (const Slot& s : m.legs[l].slots) area_before[l].push_back(s.area);
  }
  for (size_t l = 0; l < m.legs.size(); ++l) {
    Leg& leg = m.legs[l];
    std::vector<int> dets;
    for (size_t d = 0; d < detections.size(); ++d) {
      if (detections[d].leg == static_cast<int>(l)) {
        dets.push_back(static_cast<int>(d));
      }
    }
    m.stats.blobs_per_leg[l] += static_cast<long>(dets.size());
    m.AssociateBlobs(leg, detections, dets);
    m.AcceptMeasurements(leg, detections);
    m.Rebind(static_cast<int>(l), detections);
    bool any = false;
    for (const Slot& s : leg.slots) any = any || s.has_pos || s.det >= 0;
    if (!any) m.Acquire(static_cast<int>(l), detections);

    // Update the joints.
    const int n = static_cast<int>(leg.slots.size());
    for (int j = 0; j < n; ++j) {
      Slot& s = leg.slots[j];
      TrackedMarker& tm = m.recent.back().legs[l][j];
      if (s.det >= 0) {
        const Detection& d = detections[s.det];
        if (s.has_pos) {
          const Vec2 velocity = (d.pixel - s.last) / (s.misses + 1);
          s.v = m.options.velocity_gain * velocity +
                (1 - m.options.velocity_gain) * s.v;
        } else {
          const Blob* blob = m.FindBlob(leg, s.blob);
          s.v = blob && blob->has_v ? blob->v : Vec2(0, 0);
        }
        s.p = s.last = d.pixel;
        s.last_seen = m.frame;
        s.has_pos = true;
        s.misses = 0;
        // A partly covered marker's area and shape are not its own; its
        // size follows the walker's (below).
        if (!d.partial) {
          s.area = s.area > 0 ? 0.5 * s.area + 0.5 * d.area_px : d.area_px;
          s.circularity = s.circularity > 0
                              ? 0.8 * s.circularity + 0.2 * d.circularity
                              : d.circularity;
          s.radius = s.radius > 0 ? 0.8 * s.radius + 0.2 * d.radius_px
                                  : d.radius_px;
          s.area_seen = s.area;
        }
        tm.pixel = d.pixel;
        tm.status = MarkerStatus::kDetected;
        tm.sd_px = d.sd_px;
        tm.detection = s.det;

      } else {
        if (s.has_pos) {
          ++s.misses;
          if (s.misses > m.options.max_predicted_frames) {
            s.has_pos = false;
            s.v = Vec2(0, 0);
          } else {
            s.p += s.v;
          }
        }
        if (s.has_pos) {
          tm.pixel = s.p;
          tm.status = MarkerStatus::kPredicted;
        } else {
          tm.pixel = Vec2(NAN, NAN);
          tm.status = MarkerStatus::kLost;
        }
        tm.sd_px = NAN;
        tm.detection = -1;
      }
      tm.radius_px = s.radius;
    }
    for (int k = 0; k + 1 < n; ++k) {
      const Slot& a = leg.slots[k];
      const Slot& b = leg.slots[k + 1];
      leg.link_last[k] = 0.0;
      if (a.det < 0 || b.det < 0) continue;
      const double length =
          (detections[a.det].pixel - detections[b.det].pixel).norm();
      leg.link_last[k] = length;
      leg.link[k] = leg.link[k] > 0 && !leg.borrowed[k]
                        ? 0.8 * leg.link[k] + 0.2 * length
                        : length;
      leg.borrowed[k] = false;
      const double radius = m.MeanRadius(leg);
      if (radius > 0) {
        const double q = length / radius;
        leg.link_lo[k] = leg.link_hi[k] > 0 ? std::min(leg.link_lo[k], q) : q;
        leg.link_hi[k] = std::max(leg.link_hi[k], q);
      }
    }
    m.UpdateBorrowed(static_cast<int>(l));
    // Clutter: blobs beside a leg whose every marker is measured.
    int measured = 0;
    for (const Slot& s : leg.slots) measured += s.det >= 0;
    if (measured == n) {
      for (Blob& blob : leg.blobs) {
        if (blob.det >= 0 && blob.slot < 0) blob.clutter = true;
      }
    }
  }
  // The walker's distance changes the size of every marker alike: markers
  // not seen this frame follow the size change of those seen.
  double before = 0, after = 0;
  for (size_t l = 0; l < m.legs.size(); ++l) {
    for (size_t j = 0; j < m.legs[l].slots.size(); ++j) {
      const Slot& s = m.legs[l].slots[j];
      if (s.det >= 0 && !detections[s.det].partial &&
          area_before[l][j] > 0) {
        before += area_before[l][j];
        after += s.area;
      }
    }
  }
  if (before > 0 && after > 0) {
    const double factor = after / before;
    m.depth_rate = 0.7 * m.depth_rate + 0.3 * factor;
    for (Leg& leg : m.legs) {
      for (Slot& s : leg.slots) {
        if ((s.det >= 0 && !detections[s.det].partial) || !(s.area > 0)) {
          continue;
        }
        s.area *= factor;
        s.radius *= std::sqrt(factor);
      }
      // So do the links not measured this frame.
      for (size_t k = 0; k + 1 < leg.slots.size(); ++k) {
        if (leg.slots[k].det >= 0 && leg.slots[k + 1].det >= 0) continue;
        leg.link[k] *= std::sqrt(factor);
      }
    }
  }
  m.last_detections = std::move(detections);
  return m.recent.back();
}

void MarkerTracker::Finish() {
  Impl& m = *impl_;
  m.first_revised = -1;
  if (m.recent.empty()) return;
  m.finishing = true;
  TrackerFrame& last = m.recent.back();
  for (size_t l = 0; l < m.legs.size(); ++l) {
    Leg& leg = m.legs[l];
    if (!leg.found) continue;
    std::vector<bool> had(leg.slots.size());
    for (size_t j = 0; j < leg.slots.size(); ++j) {
      had[j] = leg.slots[j].det >= 0;
    }
    m.Rebind(static_cast<int>(l), m.last_detections);
    for (size_t j = 0; j < leg.slots.size(); ++j) {
      const Slot& s = leg.slots[j];
      if (had[j] || s.det < 0) continue;
      const Detection& d = m.last_detections[s.det];
      TrackedMarker& tm = last.legs[l][j];
      tm.pixel = d.pixel;
      tm.status = MarkerStatus::kDetected;
      tm.sd_px = d.sd_px;
      tm.detection = s.det;
      m.first_revised = m.first_revised < 0 ? m.frame
                                            : std::min(m.first_revised, m.frame);
    }
  }
  m.finishing = false;
}

std::vector<SearchWindow> MarkerTracker::SearchWindows(int width, int height,
                                                       bool* full_frame) const {
  const Impl& m = *impl_;
  std::vector<SearchWindow> windows;
  const cv::Rect image(0, 0, width, height);
  auto rect_of = [](double x0, double y0, double x1, double y1) {
    const int ix0 = static_cast<int>(std::floor(x0));
    const int iy0 = static_cast<int>(std::floor(y0));
    return cv::Rect(ix0, iy0, static_cast<int>(std::ceil(x1)) - ix0 + 1,
                    static_cast<int>(std::ceil(y1)) - iy0 + 1);
  };
  bool all_full = true;
  for (size_t l = 0; l < m.legs.size(); ++l) {
    const Leg& leg = m.legs[l];
    const int n = static_cast<int>(leg.slots.size());
    bool any = false;
    for (const Slot& s : leg.slots) any = any || s.has_pos;
    if (!any) {
      windows.push_back({static_cast<int>(l), image});
      continue;
    }
    all_full = false;
    const double radius = m.MeanRadius(leg) > 0 ? m.MeanRadius(leg)
                                                : m.markers.max_radius_px;
    for (int j = 0; j < n; ++j) {
      const Slot& s = leg.slots[j];
      if (s.has_pos) {
        // Twice the gate: clutter next to the gate is tracked before a
        // marker's prediction reaches it.
        const Vec2 c = s.p + s.v;
        const double half = 2.0 * m.SlotGate(leg, s) + 2 * radius + 4;
        windows.push_back({static_cast<int>(l),
                           rect_of(c.x() - half, c.y() - half, c.x() + half,
                                   c.y() + half) &
                               image,
                           s.radius > 0 ? s.radius : m.MeanRadius(leg)});
        continue;
      }
      // A lost joint lies within reach of every placed joint of its leg,
      // below those listed above it and above those listed below it.
      cv::Rect area = image;
      bool bounded = false;
      for (int k = 0; k < n; ++k) {
        const Slot& a = leg.slots[k];
        if (k == j || !a.has_pos) continue;
        double reach = 0;
        bool known = true;
        for (int q = std::min(j, k); q < std::max(j, k); ++q) {
          known = known && leg.link[q] > 0;
          reach += leg.link[q];
        }
        if (!known) continue;
        reach = reach * (1 + m.options.link_tolerance) + 2 * radius + 4 +
                m.SlotGate(leg, a);
        const Vec2 c = a.p + a.v;
        const double margin = 2 * radius + 4;
        const double y0 = k < j ? c.y() - margin : c.y() - reach;
        const double y1 = k < j ? c.y() + reach : c.y() + margin;
        area &= rect_of(c.x() - reach, y0, c.x() + reach, y1);
        bounded = true;
      }
      if (!bounded) area = image;
      if (!area.empty()) {
        windows.push_back({static_cast<int>(l), area,
                           s.radius > 0 ? s.radius : m.MeanRadius(leg)});
      }
    }
  }
  if (full_frame) *full_frame = all_full;
  return windows;
}

int MarkerTracker::first_revised_frame() const { return impl_->first_revised; }

const TrackerFrame* MarkerTracker::Recent(int frame) const {
  return impl_->RecentFrame(frame);
}

bool MarkerTracker::LegFound(int leg) const {
  return leg >= 0 && leg < static_cast<int>(impl_->legs.size()) &&
         impl_->legs[leg].found;
}

const TrackerStats& MarkerTracker::stats() const { return impl_->stats; }
const MarkerSet& MarkerTracker::markers() const { return impl_->markers; }

}  // namespace coplanar
