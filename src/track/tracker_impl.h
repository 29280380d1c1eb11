#pragma once
// Private to src/track: the state of MarkerTracker (tracker.h) and the
// pieces its files share. Two levels:
//  - blob_tracks.cc (level 1): every blob of a leg's colour followed by
//    nearest neighbour (AssociateBlobs), and the blobs' rigidity
//    (RigidChain);
//  - level 2, the legs: marker_shape.cc (is a blob the whole marker, or
//    partly covered and measured by its disc), leg_binding.cc (a bound
//    blob's detection accepted by the chain's links; lost joints found
//    again; backfill), leg_acquisition.cc (a leg found from a chain of
//    blobs);
//  - tracker.cc: the stream (Update, Finish, SearchWindows) and the
//    options.
#include <Eigen/Core>
#include <deque>
#include <vector>

#include "coplanar/track/tracker.h"

namespace coplanar {
namespace tracking {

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

// --- running means: x = keep x + gain new (keep + gain = 1) ---
struct RunningMean {
  double keep, gain;
};
inline double Blend(double old, double now, RunningMean m) {
  return m.keep * old + m.gain * now;
}
// A blob track's prediction residual, radius, area and roundness: about
// the last 3 frames.
constexpr RunningMean kBlobMean{0.7, 0.3};
// A marker's running area follows depth fast (a foot in swing); its
// roundness and radius (and a link's length) more slowly, over about 5
// frames.
constexpr RunningMean kSlotAreaMean{0.5, 0.5};
constexpr RunningMean kSlotShapeMean{0.8, 0.2};
constexpr RunningMean kLinkMean{0.8, 0.2};
// The walker's size change per frame (Impl::depth_rate).
constexpr RunningMean kDepthRateMean{0.7, 0.3};

// --- level 1: blob tracks ---
// A track without a velocity yet (one measurement) has this many times
// the gate: its next position is not predicted.
constexpr double kNewTrackGateFactor = 2;

// --- the shape of a whole marker (marker_shape.cc) ---
// Markers smaller than this radius have noisier shapes: their shape
// tolerance grows as this / radius, pixels.
constexpr double kNoisyShapeRadiusPx = 8.0;
// CoverScore's spreads (see TrackerOptions::returning_cover_score) were
// measured on synth clips whose markers have radii of about 5-7 px (720p)
// and 8-10 px (1080p); below this radius they widen with the marker's
// shape noise, pixels. (A running clip's markers at 5 m are 4-4.8 px: the
// far ankle of the 20 deg clip, whole, scored 2.26 with radius 4.8 px.)
constexpr double kCoverSpreadRadiusPx = 5.0;
// Weight of the area lost in a blob's shape loss (against 1 for the
// roundness lost), divided by 1 + frames since the marker was seen.
constexpr double kAreaLossWeight = 0.5;
// ReturningArea: the leg must have moved at least this many pixels
// sideways for a marker's own displacement to tell its depth change,
// and the exponent of the leg's size change is held to 0 .. this.
constexpr double kMinBodyDisplacementPx = 2.0;
constexpr double kMaxDepthExponent = 2.5;

// --- level 2: binding and re-acquisition (leg_binding.cc) ---
// Links held over the frames before (a chain's or a returning joint's
// rigidity) are held to this fraction of link_tolerance: the blobs were
// measured, not predicted, in those frames.
constexpr double kRigidToleranceFraction = 0.6;
// RigidHistory looks back at most kRigidHistorySpan x confirm_frames +
// kRigidHistorySlackFrames frames.
constexpr int kRigidHistorySpan = 4;
constexpr int kRigidHistorySlackFrames = 8;
// A blob taken by a predicted joint moves like it: its velocity within
// this fraction of the joint's plus kVelocityMatchPx pixels per frame.
constexpr double kVelocityMatchFraction = 0.5;
constexpr double kVelocityMatchPx = 1.0;
// A joint never seen takes a blob within this factor of the leg's mean
// marker area (either way).
constexpr double kNewJointAreaRatio = 2;
// A lost joint two or more links from a placed one lies at least this
// fraction of those links' running lengths from it.
constexpr double kMinSkipLinkFraction = 0.3;

// --- level 2: acquisition (leg_acquisition.cc) ---
// Candidate blobs: running prediction residual (over the gate) at most
// this (a flickering blob jumps), at most kMaxAcquireCandidates of them
// (bounds the combinatorial search).
constexpr double kMaxCandidateResidual = 0.5;
constexpr size_t kMaxAcquireCandidates = 16;
// Each marker of a chain must have moved this fraction of the chain
// length since its blob appeared.
constexpr double kChainMemberMotionMin = 0.02;
// A chain with joints missing, or the first leg (no other to compare),
// stays rigid over this many times confirm_frames.
constexpr int kUnsureChainConfirmFactor = 2;
// Beside a tracked leg: each link within this ratio of its link, the
// chain at most kMaxChainRatioToRef times its chain, and joint j's height
// within kRefHeightTolerance x (1 + kRefHeightGrowth j / (n - 1)) of its
// joint's (the 2x and 3x above); in the chain's score the height
// difference (in chain lengths) squared counts kHeightScoreWeight times.
constexpr double kRefLinkRatioMax = 1.5;
constexpr double kMaxChainRatioToRef = 2;
constexpr double kRefHeightGrowth = 2.0;
constexpr double kHeightScoreWeight = 4;

// --- search windows (tracker.cc) ---
// A predicted joint's window spans kWindowGates gates (clutter next to
// the gate is tracked before the prediction reaches it) plus a margin of
// kWindowMarginRadii marker radii and kWindowMarginPx pixels.
constexpr double kWindowGates = 2.0;
constexpr double kWindowMarginRadii = 2;
constexpr double kWindowMarginPx = 4;

using Vec2 = Eigen::Vector2d;

// A track of one blob of a leg's colour (marker or clutter).
struct Blob {
  int id = 0;
  Vec2 p{0, 0};      // current estimate (last measurement or prediction)
  Vec2 v{0, 0};      // pixels per frame
  Vec2 last{0, 0};   // last measurement
  Vec2 birth{0, 0};  // first measurement
  int birth_frame = 0;
  bool has_v = false;
  int hits = 0;
  int misses = 0;  // frames since the last measurement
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
    // The disc fit of a blob that passed the detector's whole-marker
    // gates (Detection::fit; !fit.ok when none): backfill measures it so
    // when the blob's shape says it was partly covered.
    OutlineFit fit;
  };
  std::deque<Seen> history;  // measurements, oldest first
};

struct Slot {
  bool has_pos = false;
  Vec2 p{0, 0}, v{0, 0}, last{0, 0};
  int misses = 0;
  double area = 0, radius = 0, circularity = 0;  // running, when seen
  int blob = -1;                                 // bound blob id
  int det = -1;          // accepted detection this frame
  int last_seen = -1;    // frame of the last accepted detection
  double area_seen = 0;  // running area at the last accepted detection
  // The last accepted detection was partial, or whole-looking with the
  // cover score of a partly covered one (see Update()).
  bool last_covered = false;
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

// Whether consecutive blobs of a chain kept their distance (within
// `tolerance`, relative) in each of at least `frames` frames where all of
// them were measured, the current one included.
bool RigidChain(const std::vector<const Blob*>& chain, int frames,
                double tolerance);

}  // namespace tracking

// The tracker's files (only they include this header) use its pieces
// unqualified.
using namespace tracking;  // NOLINT(build/namespaces)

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
                 double* hi) const;
  // Whether `length` fits link k's range at `scale` within `tolerance`
  // (relative); *excess = how far outside the range, relative (0 inside).
  bool LinkFits(const Leg& leg, int k, double length, double scale,
                double tolerance, double* excess = nullptr) const;
  Blob* FindBlob(Leg& leg, int id) {
    for (Blob& b : leg.blobs) {
      if (b.id == id) return &b;
    }
    return nullptr;
  }
  // Shape tolerance: small markers' shapes are noisier (and a given loss
  // biases their centroid by fewer pixels).
  double ShapeTolerance(double radius) const;
  // How far a blob is from a whole marker of running area `area` and
  // circularity `circ`: the area lost, the roundness lost and the outline
  // deficit beyond a whole marker's median, each in units of its spread over
  // whole markers (1 = their 1 % tail; see TrackerOptions::
  // returning_cover_score), summed.
  // The spreads were measured on markers of kCoverSpreadRadiusPx and more;
  // a smaller marker's area and roundness are noisier as 1 / radius, its
  // outline deficit (a mean over its arc) as 1 / sqrt(radius), so its
  // terms count for less.
  static double CoverScore(double blob_area, double blob_circ,
                           double edge_deficit, double area, double circ);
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
                       double area) const;
  // Whether a blob looks like the whole marker: not smaller and less round
  // than the marker usually is (partly hidden), not much larger (merged).
  // Joints never seen compare with the leg's other markers.
  bool ShapeOk(const Leg& leg, const Slot& s, const Detection& d) const;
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
                 double tolerance = kPartialRadiusTolerance) const;
  // Whether detection d is joint s's measurement by its shape: whole, or
  // partly covered and measured by its circle (then d becomes the
  // circle's measurement). A lost joint (no prediction to hold the blob
  // to) takes a partial one only when its circle has the marker's size
  // within kReacquirePartialRadiusTolerance.
  bool MeasurementOk(const Leg& leg, const Slot& s, Detection& d) const;
  void Rebind(int leg_index, std::vector<Detection>& all);
  // Whether lost joint j may take `blob` (detection d) and at what *cost:
  // followed for a few frames and moving, of the leg's markers' size, in
  // order below the leg's top joint, keeping its links' lengths to the
  // joints placed now (pos, have; measured: with a detection) and in the
  // frames before.
  bool LostJointCost(int leg_index, int j, const Blob& blob, const Detection& d,
                     const std::vector<Vec2>& pos,
                     const std::vector<bool>& have,
                     const std::vector<bool>& measured,
                     const std::vector<Detection>& all, double* cost) const;
  // Whether the earlier measurements of `blob` kept the lengths of joint
  // j's links to the neighbours detected in those frames (a rigid leg),
  // over at least `frames` earlier frames.
  bool RigidHistory(int leg_index, const Blob& blob, int j, int frames) const;
  // Finish(): the stream has ended (see MarkerTracker::Finish).
  bool finishing = false;
  std::vector<Detection> last_detections;  // the last frame's (as measured)
  double LegMotionSince(int leg_index, int f, const std::vector<bool>& measured,
                        const std::vector<Detection>& all) const;
  // A borrowed link follows the other leg's, scaled by the ratio of a link
  // both legs have measured (the legs are equally long).
  void UpdateBorrowed(int leg_index);
  void Backfill(int leg_index, int j, const Blob& blob);
  // Mean radius of the markers with a size in the frame's result (all
  // legs), or of the slots now when f is the current frame; 0 if none.
  double WalkerScaleAt(int f) const;
  // The radius joint j's marker had at frame f: its running radius now
  // (or the leg's markers') taken back by the walker's size change.
  double ExpectedRadiusAt(int leg_index, int j, int f) const;
  double MeanArea(const Leg& leg) const {
    double sum = 0;
    int n = 0;
    for (const Slot& s : leg.slots) {
      if (s.area > 0) sum += s.area, ++n;
    }
    return n ? sum / n : 0;
  }
  void Acquire(int leg_index, const std::vector<Detection>& all);
  // Acquire()'s reference: another leg already tracked (known links, >= 2
  // markers in place) gives a chain its scale and each joint's height
  // (y, NaN where not placed); leg = nullptr when there is none.
  struct RefLeg {
    const Leg* leg = nullptr;
    std::vector<double> y;
    double chain = 0;  // its chain length, pixels
  };
  RefLeg ReferenceLeg(int leg_index) const;
  // Whether blobs `members` (top to bottom in the chain) as joints `slots`
  // of `leg` look like a leg: alike markers, plausible links and bends,
  // moving, rigid over the frames before, and beside `ref` where there is
  // one; *score (lower is better) when they do.
  bool ChainScore(const Leg& leg, const std::vector<const Blob*>& members,
                  const std::vector<int>& slots,
                  const std::vector<Detection>& all, const RefLeg& ref,
                  double* score) const;
  // Update()'s steps after binding: each joint's position, velocity and
  // running size from its accepted detection, or its prediction; the
  // links' running lengths and ranges from the joints measured; and (all
  // legs) the size change of the markers not seen, from those seen.
  void UpdateJoints(int leg_index, const std::vector<Detection>& detections);
  void UpdateLinks(Leg& leg, const std::vector<Detection>& detections);
  void FollowDepth(const std::vector<std::vector<double>>& area_before,
                   const std::vector<Detection>& detections);
  bool LinksOk(const Leg& leg, const std::vector<Vec2>& pos,
               const std::vector<bool>& have, int j, double tolerance,
               bool range) const;
};

}  // namespace coplanar
