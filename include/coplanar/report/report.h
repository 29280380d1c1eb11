#pragma once
// report.html (docs/reference.md "Files"): one self-contained page (inline SVG,
// CSS and a few lines of JS, nothing from the network) that shows a result
// folder: the input and camera, per leg coverage as a timeline strip
// (measured / model / missing), the windows with their planes, RMS px,
// normal sd and view angle, knee flexion over time (with its sd band when
// angles.csv has `sd_deg`, other `knee_flexion_*` columns such as a
// filtered curve, and per-cycle mean ± sd when cycles.csv exists), the 3D
// paths seen from the side and from the top, the reprojection error per
// frame, overlay stills at frames the report picks, and the warnings.
//
// It is built from the files alone, so `coplanar run` (on its staged
// outputs) and `coplanar report DIR` (on an existing result) give the same
// page, and columns added later are used where present.
#include <string>
#include <vector>

namespace coplanar {

struct ReportOptions {
  int thumbnails = 3;         // overlay stills, count (0 = none)
  int thumbnail_width = 480;  // still width, pixels (height keeps the aspect)
  int jpeg_quality = 80;      // still JPEG quality, 1..100
  void Check() const;         // throws InputError naming the bad field
};

struct ReportResult {
  int plots = 0;                  // SVG plots on the page
  std::vector<int> still_frames;  // frames shown as overlay stills
  // What the page could not show and why (e.g. "no overlay.mp4: no stills").
  std::vector<std::string> notes;
};

// Reads the result files in `dir` (summary.json and trajectories.csv are
// required; planes.csv, angles.csv, tracks2d.csv, camera.yml, markers.yml,
// overlay.mp4, cycles.csv and events.csv are used when present) and writes
// the page to `out_path`. Throws InputError naming the file on a missing
// or unreadable required file.
ReportResult WriteReport(const std::string& dir, const std::string& out_path,
                         const ReportOptions& options = {});

}  // namespace coplanar
