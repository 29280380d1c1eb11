// coplanar run: video in, 3D legs, angles and an overlay out.
#include <cstdio>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "coplanar/pipeline/run.h"

namespace coplanar::cli {
namespace {

int RunRun(int argc, char** argv) {
  RunOptions o;
  bool quiet = false, no_overlay = false, no_animation = false,
       no_report = false, keep_unanchored = false;
  std::string window = "auto";
  ArgParser parser(
      "run",
      "The whole job: decode, detect, track and label the markers (pass 1), "
      "solve each leg's planes and 3D with one scale for the clip, write "
      "tracks2d.csv, trajectories.csv, planes.csv, angles.csv, "
      "trajectories.trc, angles.mot, legs.bvh, events.csv, cycles.csv, "
      "summary.json, "
      "markers.yml, camera.yml, and draw "
      "overlay.mp4 and animation.mp4 (pass 2). All files appear in --out "
      "together, or none.");
  parser.AddPositional("VIDEO", &o.video_path, "input video");
  parser.AddOption("out", &o.out_dir, "output folder (created if absent)");
  parser.AddOption("camera", &o.camera_path,
                   "camera calibration (OpenCV YAML/XML: camera_matrix, "
                   "distortion_coefficients, image_width, image_height)");
  parser.AddOption("focal-px", &o.focal_px,
                   "without a calibration: focal length in pixels "
                   "(principal point at the centre, no distortion)");
  parser.AddOption("hfov", &o.hfov_deg,
                   "without a calibration: horizontal field of view, degrees");
  parser.AddOption("markers", &o.markers_path,
                   "marker-set YAML (default: right green, left magenta; "
                   "waist, knee, ankle)");
  parser.AddOption("thigh-length", &o.thigh_length_m,
                   "true thigh (waist-knee) length in metres, the scale of "
                   "every output");
  parser.AddOption("subject-height", &o.subject_height_m,
                   "without --thigh-length: the subject's height in metres "
                   "(thigh = 0.245 x height, Winter; default 1.70 m with a "
                   "warning)");
  std::string frame = "world", exports = "all", trc_units = "m";
  bool no_filter = false;
  parser.AddOption("frame", &frame,
                   "exports' frame: world (floor from the stance ankles, x "
                   "walking direction, y up, z right) | camera (y up)");
  parser.AddOption("export", &exports,
                   "exports to write: trc,c3d,mot,bvh,csv (events.csv, "
                   "cycles.csv) or all");
  parser.AddOption("trc-units", &trc_units,
                   "trajectories.trc and .c3d in m | mm");
  parser.AddOption("filter-hz", &o.exports.filter.cutoff_hz,
                   "zero-lag Butterworth low-pass cutoff of the exports, Hz");
  parser.AddOption("filter-order", &o.exports.filter.order,
                   "order of the zero-lag filter (even: order/2 forward and "
                   "backward)");
  parser.AddFlag("no-filter", &no_filter,
                 "exports and events from the unfiltered points");
  parser.AddOption("model", &o.model, "leg model: two-link | single-link");
  parser.AddOption("window", &window,
                   "windows: auto (virtual planes) | all (one plane per leg)");
  parser.AddOption("seed", &o.seed, "seed of the solver's genetic search");
  parser.AddFlag("keep-unanchored", &keep_unanchored,
                 "keep model points in frames with fewer than two anchored "
                 "joints (extrapolated predictions)");
  parser.AddFlag("clip-model", &o.solve.clip.enabled,
                 "after the windows, one fit of both legs over the whole "
                 "clip (a slowly turning plane per leg; points get an sd)");
  parser.AddFlag("no-overlay", &no_overlay,
                 "skip pass 2 (overlay.mp4 and animation.mp4)");
  parser.AddFlag("no-animation", &no_animation,
                 "no animation.mp4 (the 3D legs from a new viewpoint)");
  parser.AddFlag("no-report", &no_report,
                 "no report.html (see `coplanar report DIR`)");
  parser.AddOption("view-azimuth", &o.animation.azimuth_deg,
                   "animation.mp4: view turned about the vertical, degrees");
  parser.AddOption("view-elevation", &o.animation.elevation_deg,
                   "animation.mp4: view tilted down, degrees");
  parser.AddFlag("allow-truncated", &o.allow_truncated,
                 "read a video that ends before its container's frame count "
                 "(a cut or damaged file) with a warning instead of an error");
  parser.AddFlag("quiet", &quiet, "no progress on stderr (errors still)");
  if (!parser.Parse(argc, argv)) return kExitOk;
  SetQuiet(quiet);
  o.progress = !quiet;
  o.write_overlay = !no_overlay;
  o.write_animation = !no_animation;
  o.write_report = !no_report;
  o.anchor.enabled = !keep_unanchored;
  o.solve.window_mode = WindowModeFromString(window);
  if (frame != "world" && frame != "camera") {
    throw InputError("--frame: '" + frame + "' is not a frame (world|camera)");
  }
  o.exports.world_frame = frame == "world";
  o.exports.SetExports(exports);
  if (trc_units != "m" && trc_units != "mm") {
    throw InputError("--trc-units: '" + trc_units + "' is not m or mm");
  }
  o.exports.trc.units =
      trc_units == "mm" ? TrcUnits::kMillimetres : TrcUnits::kMetres;
  o.exports.filter.enabled = !no_filter;
  o.command_line = "coplanar";
  for (int i = 0; i < argc; ++i) o.command_line += std::string(" ") + argv[i];
  const RunResult r = Run(o);
  if (!quiet) {
    std::fprintf(stderr, "%s\n", r.solve.BriefReport().c_str());
  }
  for (const LegSummary& leg : r.summary.legs) {
    std::printf(
        "%-6s %d/%d frames reconstructed (%d measured, %d model), %d "
        "windows, median %.2f px, knee %.0f..%.0f deg\n",
        leg.leg.c_str(), leg.frames_reconstructed, leg.frames,
        leg.frames_measured, leg.frames_model, leg.windows, leg.median_rms_px,
        leg.knee_min_deg, leg.knee_max_deg);
  }
  std::printf("units: %s\nwrote %zu files to %s\n", r.summary.units.c_str(),
              r.files.size(), o.out_dir.c_str());
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("run", "video to 3D legs, angles, TRC and overlay", RunRun);

}  // namespace coplanar::cli
