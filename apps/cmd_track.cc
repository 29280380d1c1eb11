// coplanar track VIDEO [--markers M.yml] --out DIR: 2D marker tracks.
#include <cstdio>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "coplanar/core/tracks.h"
#include "coplanar/pipeline/track_video.h"
#include "stage_flags.h"

namespace coplanar::cli {
namespace {

int RunTrack(int argc, char** argv) {
  TrackVideoOptions o;
  std::string video, out, markers_file;
  ArgParser p("track",
              "Detect, track and label the coloured leg markers of VIDEO and "
              "write tracks2d.csv (frame,time_s,leg,joint,u,v,status,sd_px), "
              "track_report.txt and the marker set used (markers.yml) into "
              "--out.");
  p.AddPositional("VIDEO", &video, "input video (any format FFmpeg reads)");
  p.AddOption("out", "DIR", &out, "output folder (required)");
  p.NotDumped("out");
  p.AddOption("markers", "FILE", &markers_file,
              "marker-set YAML (legs, joints, HSV colours, sizes); default: "
              "right leg green, left leg magenta; waist, knee, ankle");
  AddTrackVideoFlags(&p, &o);
  p.EnableOptionFiles();
  if (!p.Parse(argc, argv)) return kExitOk;
  const bool quiet = p.quiet();
  if (out.empty()) {
    throw InputError("--out DIR is required (see coplanar track --help)");
  }
  if (!markers_file.empty()) o.markers = MarkerSet::Load(markers_file);
  o.progress = !quiet;
  o.Check();

  OutputDir dir(out, {video, markers_file});
  const TrackVideoResult r = TrackVideo(video, o);
  WriteTracksCsv(dir.Stage("tracks2d.csv"), r.tracks);
  o.markers.Save(dir.Stage("markers.yml"));
  const std::string report = r.report.ToString();
  WriteTextFile(dir.Stage("track_report.txt"), report);
  dir.Commit();
  if (p.verbose()) std::fputs(report.c_str(), stderr);
  Info("track: wrote " + dir.Final("tracks2d.csv"));
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("track", "detect and track the leg markers of a video",
                 RunTrack);

}  // namespace coplanar::cli
