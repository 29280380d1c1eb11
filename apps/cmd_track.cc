// coplanar track VIDEO [--markers M.yml] --out DIR: 2D marker tracks.
#include <cstdio>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "coplanar/core/tracks.h"
#include "coplanar/pipeline/track_video.h"

namespace coplanar::cli {
namespace {

int RunTrack(int argc, char** argv) {
  TrackVideoOptions o;
  std::string video, out, markers_file, weighting = "intensity";
  bool quiet = false, full_frame = false, flag_only = false, drop = false;
  ArgParser p("track",
              "Detect, track and label the coloured leg markers of VIDEO and "
              "write tracks2d.csv (frame,time_s,leg,joint,u,v,status,sd_px), "
              "track_report.txt and the marker set used (markers.yml) into "
              "--out.");
  p.AddPositional("VIDEO", &video, "input video (any format FFmpeg reads)");
  p.AddOption("out", &out, "output folder (required)");
  p.AddOption("markers", &markers_file,
              "marker-set YAML (legs, joints, HSV colours, sizes); default: "
              "right leg green, left leg magenta; waist, knee, ankle");
  p.AddOption("max-predicted", &o.track.max_predicted_frames,
              "frames a missing marker stays 'predicted' before 'lost'");
  p.AddOption("gate", &o.track.gate_leg_fraction,
              "association gate, fraction of the leg's pixel length");
  p.AddOption("link-tolerance", &o.track.link_tolerance,
              "allowed change of a link's pixel length, fraction");
  p.AddOption("min-circularity", &o.detect.min_circularity,
              "blob circularity gate, 0..1");
  p.AddOption("max-asymmetry", &o.detect.max_asymmetry,
              "blob lopsidedness gate (partly hidden markers); <= 0 = off");
  p.AddOption("max-edge-deficit", &o.detect.max_edge_deficit_px,
              "blob outline gate (a chord cut off by a body part), px; "
              "<= 0 = off");
  p.AddOption("returning-cover-score", &o.track.returning_cover_score,
              "how whole a marker back after a gap must look (area, "
              "roundness, outline in units of whole markers' 1 % tail); "
              "0 = off");
  p.AddOption("centroid", &weighting, "centroid weighting: intensity | mask");
  p.AddFlag("full-frame", &full_frame,
            "search the whole frame every frame (no windows around the "
            "predictions)");
  p.AddFlag("drop-implausible", &drop,
            "set the markers of implausible frames to lost (default: only "
            "flag them in the report)");
  p.AddFlag("flag-only", &flag_only,
            "only flag implausible frames (the default; kept for scripts)");
  p.AddOption("threads", &o.decode_threads, "decoder threads; 0 = automatic");
  p.AddFlag("allow-truncated", &o.allow_truncated,
            "read a video that ends before its container's frame count "
            "(a cut or damaged file) with a warning instead of an error");
  p.AddFlag("quiet", &quiet, "no progress output");
  if (!p.Parse(argc, argv)) return kExitOk;
  SetQuiet(quiet);
  if (out.empty()) {
    throw InputError("--out DIR is required (see coplanar track --help)");
  }
  if (!markers_file.empty()) o.markers = MarkerSet::Load(markers_file);
  o.detect.weighting = CentroidWeightingFromString(weighting, "--centroid");
  o.search_windows = !full_frame;
  o.label.drop_implausible = drop && !flag_only;
  o.progress = !quiet;
  o.Check();

  OutputDir dir(out, {video, markers_file});
  const TrackVideoResult r = TrackVideo(video, o);
  WriteTracksCsv(dir.Stage("tracks2d.csv"), r.tracks);
  o.markers.Save(dir.Stage("markers.yml"));
  const std::string report = r.report.ToString();
  WriteTextFile(dir.Stage("track_report.txt"), report);
  dir.Commit();
  if (!quiet) std::fputs(report.c_str(), stderr);
  Info("track: wrote " + dir.Final("tracks2d.csv"));
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("track", "detect and track the leg markers of a video",
                 RunTrack);

}  // namespace coplanar::cli
