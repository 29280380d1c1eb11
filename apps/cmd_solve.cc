// coplanar solve: 2D tracks + camera -> planes.csv and trajectories.csv.
#include <cstdio>
#include <string>

#include "command.h"
#include "coplanar/core/camera.h"
#include "coplanar/core/error.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "coplanar/core/tracks.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/pipeline/run.h"
#include "coplanar/solve/solver.h"
#include "stage_flags.h"

namespace coplanar::cli {
namespace {

int RunSolve(int argc, char** argv) {
  SolveOptions options;
  AnchorOptions anchor;
  std::string tracks_path, camera_path, out_dir;
  double fps = 0.0;
  ArgParser parser(
      "solve",
      "Recovers the 3D motion of each leg from labelled 2D tracks with the "
      "coplanar constraint (Pan & Ma 2000): per window a plane found by a "
      "genetic search on link rigidity, refined by Levenberg-Marquardt on "
      "the reprojection error. Writes planes.csv and trajectories.csv "
      "(unit: mean thigh length, or metres with --thigh-length) and prints "
      "a brief report (-v: every window's).");
  parser.AddPositional("TRACKS.csv", &tracks_path,
                       "frame,leg,joint,u,v[,time_s,status] in pixels");
  parser.AddOption("camera", "FILE", &camera_path,
                   "camera file (OpenCV YAML/XML with camera_matrix)");
  parser.AddOption("out", "DIR", &out_dir, "output folder");
  parser.NotDumped("out");
  AddSolveFlags(&parser, &options);
  parser.Alias("thigh-length", "known-thigh-length");
  AddAnchorFlags(&parser, &anchor);
  parser.AddOption("fps", "HZ", &fps,
                   "frame rate when TRACKS.csv has no time_s");
  parser.EnableOptionFiles();
  if (!parser.Parse(argc, argv)) return kExitOk;
  if (camera_path.empty()) throw InputError("--camera is required");
  if (out_dir.empty()) throw InputError("--out is required");
  options.Check();

  // Read and check everything before the output folder is touched.
  const Tracks2D tracks = ReadTracksCsv(tracks_path, fps);
  const Camera camera = Camera::Load(camera_path);
  SolveResult result;
  try {
    result = SolveTracks(tracks, camera, options);
  } catch (const InputError& e) {
    ThrowInputError(tracks_path, e.what());
  }

  // The same guard as coplanar run's: model points resting on a tracker's
  // extrapolation alone become NaN.
  if (options.clip.enabled) anchor.enabled = false;  // the model's sd rules
  anchor.Check();
  std::vector<std::string> joints;
  for (const auto& [a, b] : options.links) {
    if (joints.empty()) joints.push_back(a);
    joints.push_back(b);
  }
  const AnchorReport dropped =
      DropUnanchoredModelPoints(tracks, joints, anchor, &result.trajectories);
  CheckReconstructedSomething(result, tracks_path);

  OutputDir out(out_dir, {tracks_path, camera_path});
  WritePlanesCsv(out.Stage("planes.csv"), result.windows);
  WriteTrajectoriesCsv(out.Stage("trajectories.csv"), result.trajectories);
  out.Commit();
  const std::string report = result.BriefReport();
  std::printf("%s", SolveReportLines(report, false).c_str());
  if (parser.verbose()) {
    std::fputs(SolveReportLines(report, true).c_str(), stderr);
  }
  if (dropped.dropped > 0) {
    std::printf(
        "%d model joint-frames with fewer than two anchored joints "
        "left NaN (--keep-unanchored keeps them)\n",
        dropped.dropped);
  }
  std::printf("wrote %s and %s\n", out.Final("planes.csv").c_str(),
              out.Final("trajectories.csv").c_str());
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("solve", "3D leg motion from 2D tracks (coplanar constraint)",
                 RunSolve);

}  // namespace coplanar::cli
