#pragma once
// Labelling (docs/reference.md "Pipeline"): per leg, the tracker's joints in
// vertical order (top to bottom, as the MarkerSet lists them: waist, knee,
// ankle) become named markers of Tracks2D, and the links between
// consecutive joints are named (thigh = waist-knee, shank = knee-ankle).
//
// Joint identity comes from the tracker (continuity through the tracks);
// image height only orders the joints when a leg is acquired.
//
// Each frame is checked: a joint above the joint that should be over it
// (e.g. a knee above the waist) or links of implausible proportions make
// the leg's frame implausible. Such a frame is flagged (listed in the
// report), its markers kept (issue 11: never dropped, unless
// drop_implausible). The last joint (ankle) may rise above the one before
// it (knee): in running swing and on stairs it legitimately does. A
// *predicted* marker out of order is dropped (set to `lost`) without
// flagging the frame: predictions may drift.
#include <map>
#include <string>
#include <vector>

#include "coplanar/core/markers.h"
#include "coplanar/core/tracks.h"
#include "coplanar/track/tracker.h"

namespace coplanar {

struct LabelOptions {
  // A joint may sit above the joint listed over it by at most this
  // fraction of the link length between them before the frame is
  // implausible (0 = any inversion).
  double order_tolerance = 0.0;
  // Longest / shortest link of a leg in one frame above this: implausible.
  double max_link_ratio = 2.5;
  // Implausible frames: set their markers to `lost` (true) or only flag
  // them (false: the solver weighs every measurement robustly).
  bool drop_implausible = false;
  void Check() const;  // throws InputError naming the bad field and value
};

struct Link {
  std::string name;  // "thigh", "shank", or "upper-lower"
  int upper = 0;     // joint index (MarkerSet order)
  int lower = 1;
};

// Links between consecutive joints of a leg: waist-knee is "thigh",
// knee-ankle is "shank", any other pair "upper-lower" (e.g. "hip-knee").
std::vector<Link> LegLinks(const LegMarkers& leg);

class Labeller {
 public:
  Labeller(const MarkerSet& markers, const LabelOptions& options);

  // Adds one MarkerTrack per (leg, joint) in MarkerSet order (those that
  // are not there yet).
  void AddMarkers(Tracks2D* tracks) const;

  // Writes row `row` of `tracks` (already added) from the tracker's frame.
  // Labelling a row again (after the tracker revised it) replaces it and
  // its flag.
  void Label(int row, const TrackerFrame& frame, Tracks2D* tracks);

  // Flagged rows per leg name: row -> reason (e.g. "knee above waist").
  const std::map<std::string, std::map<int, std::string>>& implausible() const {
    return implausible_;
  }
  // Predicted markers dropped for being out of order (current total).
  long dropped_predictions() const;

  const MarkerSet& markers() const { return markers_; }
  const LabelOptions& options() const { return options_; }

 private:
  MarkerSet markers_;
  LabelOptions options_;
  std::map<std::string, std::map<int, std::string>> implausible_;
  std::map<std::pair<int, int>, int> dropped_;  // (leg, row) -> count
};

}  // namespace coplanar
