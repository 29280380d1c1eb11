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

namespace coplanar::cli {
namespace {

int RunSolve(int argc, char** argv) {
  SolveOptions options;
  std::string tracks_path, camera_path, out_dir;
  std::string model = ToString(options.model);
  std::string links = FormatLinks(options.links);
  std::string window = ToString(options.window_mode);
  std::string constraint = ToString(options.constraint);
  double fps = 0.0;
  double gene_range = options.genetic.gene_max;
  bool quiet = false;
  ArgParser parser(
      "solve",
      "Recovers the 3D motion of each leg from labelled 2D tracks with the "
      "coplanar constraint (Pan & Ma 2000): per window a plane found by a "
      "genetic search on link rigidity, refined by Levenberg-Marquardt on "
      "the reprojection error. Writes planes.csv and trajectories.csv "
      "(unit: mean thigh length, or metres with --thigh-length) and prints "
      "a brief report.");
  parser.AddPositional("TRACKS.csv", &tracks_path,
                       "frame,leg,joint,u,v[,time_s,status] in pixels");
  parser.AddOption("camera", &camera_path,
                   "camera file (OpenCV YAML/XML with camera_matrix)");
  parser.AddOption("out", &out_dir, "output folder");
  parser.AddOption("model", &model, "two-link|single-link");
  parser.AddOption("links", &links,
                   "links as JOINT-JOINT,... (two-link: a chain)");
  parser.AddOption("window", &window,
                   "all (one plane per leg) | auto (virtual planes)");
  parser.AddOption("seed", &options.seed, "seed of the genetic search");
  parser.AddOption("thigh-length", &options.known_thigh_length_m,
                   "known thigh length in metres (0 = unknown: unit thigh)");
  parser.AddOption("constraint", &constraint,
                   "general|fronto-parallel (nx=ny=0)|y-parallel (ny=0)");
  parser.AddOption("window-min", &options.window.min_frames,
                   "frames a new window starts with (auto)");
  parser.AddOption("window-max", &options.window.max_frames,
                   "longest window in frames, 0 = unlimited (auto)");
  parser.AddOption("window-threshold", &options.window.threshold_px,
                   "a window grows while its RMS error stays <= this, px");
  parser.AddOption("window-overlap", &options.window.overlap_frames,
                   "frames shared by consecutive windows (auto)");
  bool no_window_merge = false;
  parser.AddFlag("no-window-merge", &no_window_merge,
                 "keep neighbouring windows apart even where their union "
                 "fits under the threshold (auto)");
  parser.AddOption("ga-population", &options.genetic.population_size,
                   "genetic search: individuals");
  parser.AddOption("ga-generations", &options.genetic.max_generations,
                   "genetic search: generation limit");
  parser.AddOption("ga-range", &gene_range,
                   "genetic search: nx, ny in [-R, R]");
  parser.AddOption("ga-bits", &options.genetic.bits_per_gene,
                   "genetic search: bits per gene");
  parser.AddOption("fill-frames", &options.max_fill_frames,
                   "longest run of frames a hidden marker is interpolated "
                   "across (from the model)");
  bool no_pelvis_prior = false;
  parser.AddFlag("no-pelvis-prior", &no_pelvis_prior,
                 "do not place a hidden waist by the other leg's waist");
  parser.AddOption("pelvis-sd", &options.pelvis_sd_thigh,
                   "sd of the pelvis prior, thigh lengths");
  parser.AddOption("pelvis-axis-weight", &options.pelvis_axis_weight,
                   "line of the pelvis prior: weight of the first leg's "
                   "normal against the other leg's own, 0..1 (0.5 = "
                   "bisector)");
  bool no_joint_offsets = false;
  parser.AddFlag("no-joint-offsets", &no_joint_offsets,
                 "keep every marker of a leg in one plane (no offsets along "
                 "the normal)");
  parser.AddOption("max-joint-offset", &options.max_joint_offset,
                   "largest joint offset kept, first-link lengths (larger "
                   "ones trade with the plane's tilt)");
  parser.AddOption("max-untied-joint-offset", &options.max_untied_joint_offset,
                   "the same for a window whose waist is never placed by the "
                   "pelvis prior (the first leg)");
  bool model_points = false;
  parser.AddFlag("model-points", &model_points,
                 "report detected markers at the rigid model's points "
                 "instead of where their rays meet the plane");
  bool keep_unanchored = false;
  parser.AddFlag("keep-unanchored", &keep_unanchored,
                 "keep model points in frames with fewer than two anchored "
                 "joints (extrapolated predictions), as coplanar run does "
                 "without it");
  parser.AddFlag("clip-model", &options.clip.enabled,
                 "after the windows, one fit of both legs over the whole "
                 "clip (a slowly turning plane per leg; points get an sd)");
  parser.AddOption("clip-max-point-sd", &options.clip.max_point_sd_thigh,
                   "clip model: a point with a larger sd is missing, thigh "
                   "lengths");
  parser.AddOption("fps", &fps, "frame rate when TRACKS.csv has no time_s");
  parser.AddFlag("quiet", &quiet, "no progress or warnings on stderr");
  if (!parser.Parse(argc, argv)) return kExitOk;
  SetQuiet(quiet);
  if (camera_path.empty()) throw InputError("--camera is required");
  if (out_dir.empty()) throw InputError("--out is required");
  options.model = LegModelFromString(model);
  options.window_mode = WindowModeFromString(window);
  options.constraint = PlaneConstraintFromString(constraint);
  try {
    options.links = ParseLinks(links);
  } catch (const InputError& e) {
    throw InputError(std::string("--") + e.what());
  }
  options.genetic.gene_min = -gene_range;
  options.genetic.gene_max = gene_range;
  options.pelvis_prior = !no_pelvis_prior;
  options.joint_offsets = !no_joint_offsets;
  options.measured_on_rays = !model_points;
  options.window.merge_windows = !no_window_merge;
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
  AnchorOptions anchor;
  anchor.enabled = !keep_unanchored && !options.clip.enabled;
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
  std::printf("%s", result.BriefReport().c_str());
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
