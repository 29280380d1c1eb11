#pragma once
// Marker tracking (docs/reference.md "Markers"), streaming, frame by frame.
//
// Two levels:
//  1. Blob tracks: every detection of a leg's colour is followed by nearest
//     neighbour with a constant-velocity prediction and a gate (greedy
//     one-to-one association by normalised distance). Clutter (a poster
//     piece, a print, a sticker) thus keeps a track of its own and claims
//     its own blob, so that a hidden marker's prediction passing by does
//     not take it.
//  2. Legs: each leg has one slot per joint (top to bottom, as in the
//     MarkerSet). A slot is bound to one blob track; the blob's detection
//     is the joint's measurement only when it passes the slot's gates:
//     shape (a blob less round or smaller than the marker usually is, is
//     partly hidden; a much larger one has merged with something) and the
//     leg's chain geometry (each link keeps its running pixel length within
//     link_tolerance).
//
// Acquisition: a leg is found from blob tracks ordered top to bottom whose
// links have plausible lengths, directions and bend, whose blobs look alike,
// that stayed rigid (constant link lengths) over several frames and moved
// (static look-alikes in the scene never move). The first leg needs all its
// joints; a leg seen only in part (the far leg's waist hidden behind the
// near thigh) is found once another leg is tracked, its joints named by
// comparing their heights and link lengths with that leg's. The frames the
// blob tracks were followed before are then filled in ("backfill"), so a
// leg found at frame 6 is `detected` from frame 0.
//
// A slot without an accepted measurement is `predicted` (constant velocity)
// for up to max_predicted_frames, then `lost` (NaN). A predicted joint takes
// a new blob near its prediction that moves like it; a lost joint takes a
// new, moving blob that sits in vertical order among the leg's other joints
// and kept its link lengths to them over the last frames (then backfilled):
// lengths within the range each link was measured at, relative to the
// leg's marker radius (the walker's distance scales both; an oblique leg's
// links also change with their orientation).
// Blobs seen while every joint of their leg is measured are clutter and are
// never bound.
//
// Memory: O(markers + blobs x history_frames), independent of clip length.
// Not thread-safe; use one tracker per stream.
#include <Eigen/Core>
#include <deque>
#include <memory>
#include <vector>

#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/detect/detector.h"

namespace coplanar {

struct TrackerOptions {
  // Frames a marker that is not seen stays `predicted` before it is `lost`.
  int max_predicted_frames = 8;
  // Association gate radius, pixels: the larger of gate_min_px and
  // gate_leg_fraction x the leg's chain length (sum of its links, pixels);
  // before a leg's links are known, gate_radii x the marker radius.
  double gate_min_px = 6.0;
  double gate_leg_fraction = 0.18;
  double gate_radii = 5.0;
  // The gate grows by this fraction per frame without a measurement.
  double gate_growth = 0.3;
  // Velocity update gain (1 = velocity from the last two positions only).
  double velocity_gain = 0.8;
  // A link's pixel length may differ from its running estimate by at most
  // this fraction (measurements that break it are refused). A joint back
  // after a gap is held to the range the link was measured at (relative to
  // the leg's marker radius), widened by this fraction.
  double link_tolerance = 0.25;
  // A blob is partly hidden, not a measurement, when its loss of shape
  // (1 - circularity / marker's running circularity) + w (1 - area /
  // marker's running area), counting only losses, exceeds this; w = 0.5,
  // divided by 1 + frames since the marker was last seen (its size may have
  // changed meanwhile). Scaled up by 8 px / radius for markers smaller than
  // 8 px (their shapes are noisier). <= 0 disables.
  double partial_shape_loss = 0.12;
  // A marker not measured in the previous frame (after a gap, or a joint
  // never seen) is usually coming out from behind what hid it, and its
  // first frames back are often still partly covered. Such a blob is also
  // refused when its cover score exceeds this: the sum of its area lost
  // against the area the marker should have now (/ 0.07), its circularity
  // lost against the marker's running circularity (/ 0.06) and its outline
  // deficit (Detection::edge_deficit_px) above 0.14 px (/ 0.14 px), each
  // term 1 at the 1 % tail of whole markers. The area it should have now
  // follows depth: its running area from before the gap, taken along with
  // the size change of the markers seen meanwhile and the lag of running
  // areas, raised to the power (its horizontal image displacement since
  // it was last seen / the leg's over the same frames, 0 .. 2.5): depth
  // changes along the walking direction, as image x does, and a foot in
  // swing recedes about twice as fast as the hip (its area down 20-25 %
  // over a 2-frame gap at 45 deg, the hip's 13 %). Measured over 21 synth
  // H.264 clips (the 4 of track_video_test, 11 planar and 6 recorded gaits
  // at -20..180 deg, noise 2-3): blobs of visible markers back after a gap
  // that pass the other gates score median 0.53, 95th percentile 2.25,
  // 3.9 at most (against the stale running area: 0.84, 5.5, 6.7, and a
  // marker refused stays refused); markers >= 5 % covered 2.6-6.9. A
  // whole marker refused waits one more frame. Markers smaller than those
  // (radius under 5 px) have noisier shapes: their area and roundness terms
  // scale with radius / 5 px, the outline's with its square root. 0
  // disables.
  double returning_cover_score = 2.25;
  // A blob larger than this x the marker's running area has merged with
  // something: not a measurement.
  double merged_area_ratio = 1.4;

  // --- acquisition of a leg from a chain of blobs ---
  double link_ratio_max = 2.0;  // longest / shortest link of a chain
  // The chain's first link's angle from image vertical (the thigh hangs
  // from the waist); the links below it may point anywhere (a running
  // shank swings back to horizontal and above).
  double max_link_angle_deg = 70.0;
  // Between consecutive links, degrees (knee flexion). 150 would admit
  // running swing's 110-130 deg, but lets scene clutter of a real video
  // (tests/data/video/sports2d_demo.mp4) form a leg; running legs are
  // acquired in the frames they bend less.
  double max_bend_deg = 100.0;
  double min_link_radii = 4.0;    // shortest link, in marker radii
  double radius_ratio_max = 1.3;  // largest / smallest marker of a chain
  // Frames in which the chain's blobs were all seen with constant link
  // lengths (twice as many for the first leg, with no other to compare).
  int confirm_frames = 3;
  // Some marker of the chain must have moved this fraction of the chain
  // length since its blob appeared (static look-alikes never do).
  double confirm_motion = 0.1;
  // Frames of blob history kept to backfill a leg when it is acquired.
  int history_frames = 60;
  // Frames an unbound blob track survives without a detection.
  int clutter_max_misses = 5;

  void Check() const;  // throws InputError naming the bad field and value
};

struct TrackedMarker {
  // Distorted image pixel: the detection, the prediction, or NaN (lost).
  Eigen::Vector2d pixel{NAN, NAN};
  MarkerStatus status = MarkerStatus::kLost;
  int detection = -1;      // index into the frame's detections when detected
  double radius_px = 0.0;  // running marker radius (0 until first seen)
  double sd_px = NAN;      // the detection's position sd when detected
};

// One frame's result: legs[leg][joint] in MarkerSet order.
struct TrackerFrame {
  int frame = 0;  // 0-based count of Update() calls
  std::vector<std::vector<TrackedMarker>> legs;
};

// Counts over the clip so far.
struct TrackerStats {
  long frames = 0;
  long detections = 0;              // detections given to Update()
  std::vector<long> blobs_per_leg;  // detections of each leg's colour
  std::vector<int> acquisitions;    // per leg: times the leg was acquired
  long refused_partial = 0;         // blobs refused as partly hidden / merged
  long measured_partial = 0;        // partly covered blobs measured by circle
  long refused_geometry = 0;        // blobs refused by the chain lengths
  long reacquired = 0;              // lost markers found again
  long backfilled = 0;              // marker-frames filled in afterwards
};

class MarkerTracker {
 public:
  MarkerTracker(const MarkerSet& markers, const TrackerOptions& options);
  ~MarkerTracker();
  MarkerTracker(const MarkerTracker&) = delete;
  MarkerTracker& operator=(const MarkerTracker&) = delete;

  // Where to search the next frame. Sets *full_frame when every leg needs
  // the whole image (pass no windows to the detector then); otherwise a
  // leg that has no marker position gets a whole-image window and the
  // others windows around their predictions and gates.
  std::vector<SearchWindow> SearchWindows(int width, int height,
                                          bool* full_frame) const;

  // Processes the next frame's detections; returns its result.
  const TrackerFrame& Update(const std::vector<Detection>& detections);

  // At the end of the stream: a lost joint back in the last 1-2 frames
  // (too few to confirm it as Update() does) is confirmed there if its
  // blob keeps its links' lengths tighter than usual, with backfill. Call
  // once, after the last Update(); then first_revised_frame() says what
  // changed (the last frame included).
  void Finish();

  // Earliest frame the last Update() (or Finish()) changed besides the new
  // one (a leg acquired with backfill), or -1. Read the changed frames with
  // Recent().
  int first_revised_frame() const;
  // Result of a recent frame (the last history_frames), else nullptr.
  const TrackerFrame* Recent(int frame) const;

  // True once the leg has been acquired (at any time).
  bool LegFound(int leg) const;
  const TrackerStats& stats() const;
  const MarkerSet& markers() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace coplanar
