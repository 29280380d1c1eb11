// Flags of the outputs' options (animation, report, the exports' filter):
// stage_flags.h. `run`, `animate` and `report` share them.
#include "coplanar/analysis/filter.h"
#include "coplanar/analysis/gait.h"
#include "coplanar/analysis/world_frame.h"
#include "coplanar/render/animation.h"
#include "coplanar/render/overlay.h"
#include "coplanar/report/report.h"
#include "coplanar/video/video_writer.h"
#include "stage_flags.h"

namespace coplanar::cli {

void AddAnimationFlags(ArgParser* parser, AnimationOptions* o) {
  StructFlags f(parser, "AnimationOptions", "view-");
  COPLANAR_FIELD(f, o, width, "PIXELS", "animation: video width (even)");
  COPLANAR_FIELD(f, o, height, "PIXELS", "animation: video height (even)");
  COPLANAR_FIELD(f, o, azimuth_deg, "DEGREES",
                 "animation: view turned about the vertical from the real "
                 "camera's");
  COPLANAR_FIELD(f, o, elevation_deg, "DEGREES", "animation: view tilted down");
  COPLANAR_FIELD(f, o, trail_frames, "FRAMES",
                 "animation: ankle trail length (0 = none)");
  COPLANAR_FIELD(f, o, margin, "FRACTION",
                 "animation: empty border, of the view");
  COPLANAR_FIELD(f, o, follow_s, "SECONDS",
                 "animation: the view's centre is smoothed over this");
  COPLANAR_FIELD(f, o, floor_quantile, "FRACTION",
                 "animation: floor below this fraction of the ankle "
                 "positions, 0.5..1 (1 = the lowest)");
  COPLANAR_FIELD(f, o, draw_planes,
                 "animation: each leg's window plane, faintly");
}

void AddReportFlags(ArgParser* parser, ReportOptions* o) {
  StructFlags f(parser, "ReportOptions", "report-");
  COPLANAR_FIELD(f, o, thumbnails, "N",
                 "report: overlay stills taken from overlay.mp4 (0 = none)");
  f.Alias("report-stills", "thumbnails");
  COPLANAR_FIELD(f, o, thumbnail_width, "PIXELS",
                 "report: width of the stills");
  COPLANAR_FIELD(f, o, jpeg_quality, "N",
                 "report: JPEG quality of the stills, 1..100");
}

void AddFilterFlags(ArgParser* parser, ButterworthOptions* o) {
  StructFlags f(parser, "ButterworthOptions", "filter-");
  COPLANAR_FIELD(f, o, enabled,
                 "exports and events from low-pass filtered points (off: the "
                 "unfiltered ones)");
  f.Alias("no-filter", "enabled", true);
  COPLANAR_FIELD(f, o, cutoff_hz, "HZ",
                 "zero-lag Butterworth low-pass cutoff of the exports");
  f.Alias("filter-hz", "cutoff_hz");
  COPLANAR_FIELD(f, o, order, "N",
                 "order of the zero-lag filter (even: order/2 forward and "
                 "backward)");
}

void AddOverlayFlags(ArgParser* parser, OverlayOptions* o) {
  StructFlags f(parser, "OverlayOptions", "overlay-");
  COPLANAR_FIELD(f, o, marker_radius_px, "PIXELS",
                 "overlay: drawn marker radius, pixels at 720 rows (sizes "
                 "scale with the height)");
  COPLANAR_FIELD(f, o, line_width_px, "PIXELS",
                 "overlay: link line width, pixels at 720 rows");
  COPLANAR_FIELD(f, o, text_scale, "SCALE",
                 "overlay: text size (OpenCV font scale at 720 rows)");
  COPLANAR_FIELD(f, o, draw_links, "overlay: the thigh and shank lines");
  COPLANAR_FIELD(f, o, draw_reprojection,
                 "overlay: the 3D solution projected back into the image");
  COPLANAR_FIELD(f, o, draw_text,
                 "overlay: frame, window and knee angle per leg");
  COPLANAR_FIELD(f, o, draw_legend, "overlay: the legend");
  COPLANAR_FIELD(f, o, draw_plot, "overlay: the live knee-flexion plot");
  COPLANAR_FIELD(f, o, plot_width_frac, "FRACTION",
                 "overlay: plot width, of the image width");
  COPLANAR_FIELD(f, o, plot_height_frac, "FRACTION",
                 "overlay: plot height, of the image height");
}

void AddVideoWriterFlags(ArgParser* parser, VideoWriterOptions* o) {
  StructFlags f(parser, "VideoWriterOptions", "video-");
  COPLANAR_FIELD(f, o, crf, "CRF",
                 "videos written: x264 constant rate factor, 0..51 (0 = "
                 "lossless)");
  f.Alias("crf", "crf");
  COPLANAR_FIELD(f, o, preset, "NAME",
                 "videos written: x264 preset (ultrafast .. placebo)");
  COPLANAR_FIELD(f, o, codec, "NAME",
                 "videos written: encoder (a missing one falls back to "
                 "another H.264 encoder, then MPEG-4, with a warning)");
  COPLANAR_FIELD(f, o, threads, "N",
                 "videos written: encoder threads (0 = automatic; a fixed "
                 "count gives the same bytes on any machine)");
  COPLANAR_FIELD(f, o, faststart,
                 "videos written: index (moov) at the front, for streaming");
  COPLANAR_FIELD(f, o, rotation_deg, "DEGREES",
                 "videos written: display rotation a player applies (0, 90, "
                 "180, 270)");
}

void AddWorldFrameFlags(ArgParser* parser, WorldFrameOptions* o) {
  StructFlags f(parser, "WorldFrameOptions", "world-");
  COPLANAR_FIELD(f, o, stance_fraction, "FRACTION",
                 "world frame: the slowest fraction of each ankle's frames "
                 "taken as stance (the floor's points)");
}

void AddGaitFlags(ArgParser* parser, GaitAnalysisOptions* o) {
  StructFlags f(parser, "GaitAnalysisOptions", "gait-");
  COPLANAR_FIELD(f, o, min_event_separation_s, "SECONDS",
                 "gait events: two of one kind on one leg at least this far "
                 "apart (half the shortest stride expected)");
  COPLANAR_FIELD(f, o, min_prominence, "FRACTION",
                 "gait events: an extremum counts when the signal falls by "
                 "this fraction of its range on both sides");
  COPLANAR_FIELD(f, o, cycle_samples, "N",
                 "gait cycles: samples per cycle in cycles.csv (101 = every "
                 "1 %)");
}

}  // namespace coplanar::cli
