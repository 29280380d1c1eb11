// Flags of the outputs' options (animation, report, the exports' filter):
// stage_flags.h. `run`, `animate` and `report` share them.
#include "coplanar/analysis/filter.h"
#include "coplanar/render/animation.h"
#include "coplanar/report/report.h"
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

}  // namespace coplanar::cli
