// coplanar run: video in, 3D legs, angles and an overlay out.
#include <cstdio>
#include <utility>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/progress.h"
#include "coplanar/pipeline/run.h"
#include "stage_flags.h"

namespace coplanar::cli {
namespace {

// The --export list that ExportOptions::SetExports() reads back.
std::string ExportList(const ExportOptions& e) {
  if (e.write_trc && e.write_c3d && e.write_mot && e.write_csv && e.write_bvh) {
    return "all";
  }
  std::string list;
  for (const auto& [on, name] :
       {std::pair<bool, const char*>{e.write_trc, "trc"},
        {e.write_c3d, "c3d"},
        {e.write_mot, "mot"},
        {e.write_csv, "csv"},
        {e.write_bvh, "bvh"}}) {
    if (on) list += std::string(list.empty() ? "" : ",") + name;
  }
  return list;
}

// RunOptions' own fields as flags (the stages' come from stage_flags.h).
void AddRunFlags(ArgParser* parser, RunOptions* o) {
  StructFlags f(parser, "RunOptions", "");
  COPLANAR_FIELD(f, o, out_dir, "DIR", "output folder (created if absent)");
  parser->NotDumped("out");
  COPLANAR_FIELD(f, o, camera_path, "FILE",
                 "camera calibration (OpenCV YAML/XML: camera_matrix, "
                 "distortion_coefficients, image_width, image_height)");
  COPLANAR_FIELD(f, o, focal_px, "PIXELS",
                 "without a calibration: focal length (principal point at "
                 "the centre, no distortion)");
  f.Alias("focal-px", "focal_px");
  COPLANAR_FIELD(f, o, hfov_deg, "DEGREES",
                 "without a calibration: horizontal field of view");
  COPLANAR_FIELD(f, o, markers_path, "FILE",
                 "marker-set YAML (default: right green, left magenta; "
                 "waist, knee, ankle)");
  COPLANAR_FIELD(f, o, thigh_length_m, "METRES",
                 "true thigh (waist-knee) length, the scale of every output; "
                 "0 = from --subject-height");
  COPLANAR_FIELD(f, o, subject_height_m, "METRES",
                 "without --thigh-length: the subject's height (thigh = "
                 "0.245 x height, Winter); 0 = 1.70 m with a warning");
  COPLANAR_FIELD(f, o, write_overlay,
                 "pass 2: overlay.mp4 and animation.mp4 (off: skip pass 2)");
  f.Alias("no-overlay", "write_overlay", true);
  COPLANAR_FIELD(f, o, write_animation,
                 "the animation (the 3D legs from a new viewpoint): "
                 "animation.mp4, or in overlay.mp4 (--layout)");
  f.Alias("no-animation", "write_animation", true);
  COPLANAR_FIELD(f, o, write_report, "report.html (see `coplanar report DIR`)");
  f.Alias("no-report", "write_report", true);
  parser->AddText(
      "layout", "separate|side-by-side|overlay",
      "pass 2's videos: separate (overlay.mp4 at the input's size and "
      "animation.mp4 at --view-width x --view-height: two encodes) | "
      "side-by-side (overlay.mp4 alone, the animation beside the overlay, as "
      "tall as the input and half as wide: one encode) | overlay "
      "(overlay.mp4 alone, the animation inset in its top-right corner: one "
      "encode at the input's size)",
      [o] { return std::string(ToString(o->layout)); },
      [o](const std::string& name) {
        o->layout = VideoLayoutFromString(name);
      });
}

// The exports' flags (ExportOptions: not yet one per field) and the
// outputs' (one per field: output_flags.cc).
void AddExportFlags(ArgParser* parser, RunOptions* o) {
  ExportOptions* e = &o->exports;
  parser->AddText(
      "frame", "world|camera",
      "exports' frame: world (floor from the stance ankles, x "
      "walking direction, y up, z right) | camera (y up)",
      [e] { return std::string(e->world_frame ? "world" : "camera"); },
      [e](const std::string& frame) {
        if (frame != "world" && frame != "camera") {
          throw InputError("'" + frame + "' is not a frame (world|camera)");
        }
        e->world_frame = frame == "world";
      });
  parser->AddText(
      "export", "LIST",
      "exports to write: trc,c3d,mot,bvh,csv (events.csv, "
      "cycles.csv) or all",
      [e] { return ExportList(*e); },
      [e](const std::string& list) { e->SetExports(list); });
  parser->AddText(
      "trc-units", "m|mm", "trajectories.trc and .c3d in m | mm",
      [e] {
        return std::string(e->trc.units == TrcUnits::kMillimetres ? "mm" : "m");
      },
      [e](const std::string& units) {
        if (units != "m" && units != "mm") {
          throw InputError("'" + units + "' is not m or mm");
        }
        e->trc.units =
            units == "mm" ? TrcUnits::kMillimetres : TrcUnits::kMetres;
      });
  AddFilterFlags(parser, &e->filter);
  AddWorldFrameFlags(parser, &e->world);
  AddGaitFlags(parser, &e->gait);
  AddOverlayFlags(parser, &o->overlay);
  AddAnimationFlags(parser, &o->animation);
  AddVideoWriterFlags(parser, &o->video);
  AddReportFlags(parser, &o->report);
}

int RunRun(int argc, char** argv) {
  RunOptions o;
  ArgParser parser(
      "run",
      "The whole job: decode, detect, track and label the markers (pass 1), "
      "solve each leg's planes and 3D with one scale for the clip, write "
      "tracks2d.csv, trajectories.csv, planes.csv, angles.csv, "
      "trajectories.trc, angles.mot, legs.bvh, events.csv, cycles.csv, "
      "summary.json, markers.yml, camera.yml, and draw overlay.mp4 and "
      "animation.mp4 (pass 2; --layout puts the animation into overlay.mp4). "
      "All files appear in --out together, or none. "
      "Accepts every flag of coplanar track and coplanar solve (but "
      "--links, from --markers, and --fps, from the video).");
  parser.AddPositional("VIDEO", &o.video_path, "input video");
  AddRunFlags(&parser, &o);
  AddExportFlags(&parser, &o);
  AddTrackVideoFlags(&parser, &o.track);
  AddSolveFlags(&parser, &o.solve);
  // The scale is RunOptions' (thigh, else the subject's height); the
  // joints come from the marker set.
  parser.Remove("known-thigh-length");
  parser.Remove("links");
  parser.Alias("known-thigh-length", "thigh-length");
  AddAnchorFlags(&parser, &o.anchor);
  parser.EnableOptionFiles();
  if (!parser.Parse(argc, argv)) return kExitOk;
  const bool quiet = parser.quiet();
  o.progress = !quiet;
  // Run() takes these from RunOptions (summary.json records them).
  o.command_line = "coplanar";
  for (int i = 0; i < argc; ++i) o.command_line += std::string(" ") + argv[i];
  const RunResult r = Run(o);
  if (!quiet) {
    const std::string report = r.solve.BriefReport();
    std::fputs(SolveReportLines(report, false).c_str(), stderr);
    if (parser.verbose()) {
      std::fputs(SolveReportLines(report, true).c_str(), stderr);
    }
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
