// Flags of pass 1's options (detect, track, label): stage_flags.h.
#include "coplanar/detect/detector.h"
#include "coplanar/label/labeller.h"
#include "coplanar/pipeline/track_video.h"
#include "coplanar/track/tracker.h"
#include "stage_flags.h"

namespace coplanar::cli {

std::string FlagOfField(const std::string& prefix, const std::string& field) {
  std::string name = field;
  for (const char* unit : {"_px", "_m", "_deg", "_frames", "_thigh", "_s",
                           "_hz", "_dir", "_path"}) {
    const std::string suffix = unit;
    if (name.size() > suffix.size() &&
        name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0) {
      name.resize(name.size() - suffix.size());
      break;
    }
  }
  for (char& c : name) {
    if (c == '_') c = '-';
  }
  return prefix + name;
}

void AddDetectFlags(ArgParser* parser, DetectOptions* o) {
  StructFlags f(parser, "DetectOptions", "");
  COPLANAR_FIELD(f, o, coarse_step, "PIXELS",
                 "step of the coarse colour scan; 0 = from the marker set's "
                 "smallest radius");
  COPLANAR_FIELD(f, o, min_area_fraction, "FRACTION",
                 "smallest blob area, of the smallest marker's disc");
  COPLANAR_FIELD(f, o, max_area_fraction, "FRACTION",
                 "largest blob area, of the largest marker's disc");
  COPLANAR_FIELD(f, o, min_circularity, "FRACTION",
                 "blob circularity gate, 0..1");
  COPLANAR_FIELD(f, o, max_asymmetry, "NUMBER",
                 "blob lopsidedness gate (partly hidden markers); <= 0 = off");
  COPLANAR_FIELD(f, o, max_edge_deficit_px, "PIXELS",
                 "blob outline gate (a chord cut off by a body part); "
                 "<= 0 = off");
  f.Text(
      "weighting", "intensity|mask", "centroid weighting",
      [o] { return std::string(ToString(o->weighting)); },
      [o](const std::string& text) {
        o->weighting = CentroidWeightingFromString(text, "--weighting");
      });
  f.Alias("centroid", "weighting");
  COPLANAR_FIELD(f, o, hue_margin, "HUE",
                 "intensity weighting: hue outside the leg's range still "
                 "weighted, OpenCV hue units (0..180)");
  COPLANAR_FIELD(f, o, weight_floor, "FRACTION",
                 "intensity weighting: chroma below this fraction of the "
                 "blob's weighs 0");
  COPLANAR_FIELD(f, o, reject_border,
                 "reject blobs touching the image border as whole markers");
  COPLANAR_FIELD(f, o, fit_partial,
                 "measure partly covered markers by a fit of their disc "
                 "(docs/tracking.md)");
  COPLANAR_FIELD(f, o, min_visible_arc_deg, "DEGREES",
                 "partial markers: least outline arc that fits the circle");
  COPLANAR_FIELD(f, o, max_partial_cover, "FRACTION",
                 "partial markers: most of the disc hidden");
  COPLANAR_FIELD(f, o, max_partial_sd_fraction, "FRACTION",
                 "partial markers: largest centre sd, of the radius");
  COPLANAR_FIELD(f, o, fit_edge_deficit_px, "PIXELS",
                 "whole blobs with a larger outline deficit also get a "
                 "circle fit");
  COPLANAR_FIELD(f, o, refine_margin_px, "PIXELS",
                 "margin around each coarse blob before refining it");
}

void AddTrackerFlags(ArgParser* parser, TrackerOptions* o) {
  StructFlags f(parser, "TrackerOptions", "");
  COPLANAR_FIELD(f, o, max_predicted_frames, "FRAMES",
                 "frames a missing marker stays 'predicted' before 'lost'");
  COPLANAR_FIELD(f, o, gate_min_px, "PIXELS", "smallest association gate");
  COPLANAR_FIELD(f, o, gate_leg_fraction, "FRACTION",
                 "association gate, fraction of the leg's pixel length");
  f.Alias("gate", "gate_leg_fraction");
  COPLANAR_FIELD(f, o, gate_radii, "RADII",
                 "gate before a leg's links are known, marker radii");
  COPLANAR_FIELD(f, o, gate_growth, "FRACTION",
                 "gate growth per frame without a measurement");
  COPLANAR_FIELD(f, o, velocity_gain, "FRACTION",
                 "velocity update gain (1 = from the last two positions)");
  COPLANAR_FIELD(f, o, link_tolerance, "FRACTION",
                 "allowed change of a link's pixel length");
  COPLANAR_FIELD(f, o, partial_shape_loss, "NUMBER",
                 "loss of shape and area above which a blob is partly "
                 "hidden, not a measurement; <= 0 = off");
  COPLANAR_FIELD(f, o, returning_cover_score, "SCORE",
                 "how whole a marker back after a gap must look (area, "
                 "roundness, outline in units of whole markers' 1 % tail); "
                 "0 = off");
  COPLANAR_FIELD(f, o, merged_area_ratio, "RATIO",
                 "a blob larger than this x the marker's running area has "
                 "merged with something");
  COPLANAR_FIELD(f, o, link_ratio_max, "RATIO",
                 "acquisition: longest / shortest link of a chain");
  COPLANAR_FIELD(f, o, max_link_angle_deg, "DEGREES",
                 "acquisition: first link's angle from image vertical");
  COPLANAR_FIELD(f, o, max_bend_deg, "DEGREES",
                 "acquisition: angle between consecutive links");
  COPLANAR_FIELD(f, o, min_link_radii, "RADII",
                 "acquisition: shortest link, marker radii");
  COPLANAR_FIELD(f, o, radius_ratio_max, "RATIO",
                 "acquisition: largest / smallest marker of a chain");
  COPLANAR_FIELD(f, o, confirm_frames, "FRAMES",
                 "acquisition: frames a chain is seen with constant links");
  COPLANAR_FIELD(f, o, confirm_motion, "FRACTION",
                 "acquisition: motion of some marker, of the chain length");
  COPLANAR_FIELD(f, o, history_frames, "FRAMES",
                 "blob history kept to backfill a leg acquired late");
  COPLANAR_FIELD(f, o, clutter_max_misses, "FRAMES",
                 "frames an unbound blob track survives without a "
                 "detection");
}

void AddLabelFlags(ArgParser* parser, LabelOptions* o) {
  StructFlags f(parser, "LabelOptions", "");
  COPLANAR_FIELD(f, o, order_tolerance, "FRACTION",
                 "a joint above the one listed over it by more than this "
                 "fraction of their link makes the frame implausible");
  COPLANAR_FIELD(f, o, max_link_ratio, "RATIO",
                 "longest / shortest link of a leg in a frame above this: "
                 "implausible");
  COPLANAR_FIELD(f, o, drop_implausible,
                 "set the markers of implausible frames to lost (off: only "
                 "flag them in the report)");
  f.Alias("flag-only", "drop_implausible", true);
}

void AddTrackVideoFlags(ArgParser* parser, TrackVideoOptions* o) {
  AddDetectFlags(parser, &o->detect);
  AddTrackerFlags(parser, &o->track);
  AddLabelFlags(parser, &o->label);
  StructFlags f(parser, "TrackVideoOptions", "");
  COPLANAR_FIELD(f, o, search_windows,
                 "search only windows around the tracker's predictions "
                 "(off: the whole frame every frame)");
  f.Alias("full-frame", "search_windows", true);
  COPLANAR_FIELD(f, o, decode_threads, "N", "decoder threads; 0 = automatic");
  f.Alias("threads", "decode_threads");
  COPLANAR_FIELD(f, o, allow_truncated,
                 "read a video that ends before its container's frame count "
                 "(a cut or damaged file) with a warning instead of an "
                 "error");
}

}  // namespace coplanar::cli
