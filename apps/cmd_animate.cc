// coplanar animate DIR: re-render animation.mp4 of an existing result from
// another viewpoint (no decoding, no solving).
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/core/markers.h"
#include "coplanar/core/output_dir.h"
#include "coplanar/core/progress.h"
#include "coplanar/core/trajectories.h"
#include "coplanar/io/json.h"
#include "coplanar/render/animation.h"
#include "coplanar/video/video_writer.h"
#include "result_folder.h"
#include "stage_flags.h"

namespace coplanar::cli {
namespace {
namespace fs = std::filesystem;

// The input's frame rate from summary.json, else from the rows' times.
double FrameRate(const Json& summary, const Trajectories3D& t) {
  if (const Json* input =
          summary.is_object() ? summary.Get("input") : nullptr) {
    if (const Json* fps = input->Get("fps")) {
      if (fps->type() == Json::Type::kNumber && fps->number() > 0) {
        return fps->number();
      }
    }
  }
  const int n = t.num_frames();
  if (n > 1 && t.time_s.back() > t.time_s.front()) {
    return (n - 1) / (t.time_s.back() - t.time_s.front());
  }
  return 30.0;
}

int RunAnimate(int argc, char** argv) {
  std::string dir, out;
  AnimationOptions options;
  VideoWriterOptions video;
  ArgParser p("animate",
              "Re-render the recovered 3D legs of a result folder (its "
              "trajectories.csv and markers.yml) from a chosen viewpoint: the "
              "same frame count and rate as the input.");
  p.AddPositional("DIR", &dir, "result folder of coplanar run/solve");
  p.AddOption("out", "FILE", &out, "output video (default DIR/animation.mp4)");
  AddAnimationFlags(&p, &options);
  p.Alias("width", "view-width");
  p.Alias("height", "view-height");
  p.Alias("trail", "view-trail");
  AddVideoWriterFlags(&p, &video);
  if (!p.Parse(argc, argv)) return kExitOk;
  options.Check();
  video.Check();
  RequireResultFolder(dir);
  Trajectories3D trajectories =
      ReadTrajectoriesCsv((fs::path(dir) / "trajectories.csv").string());
  const Json summary = ReadResultSummary(dir);
  if (const Json* unit = summary.is_object() ? summary.Get("units") : nullptr) {
    if (unit->type() == Json::Type::kString) trajectories.unit = unit->string();
  }
  if (trajectories.num_frames() == 0) {
    ThrowInputError(dir + "/trajectories.csv", "no frames");
  }
  const std::string markers_path = (fs::path(dir) / "markers.yml").string();
  const MarkerSet markers = fs::exists(markers_path)
                                ? MarkerSet::Load(markers_path)
                                : MarkerSet::Default();
  if (out.empty()) out = (fs::path(dir) / "animation.mp4").string();
  // The floor of the run's world frame, as `coplanar run` draws it.
  const AnimationRenderer renderer(trajectories, markers, options,
                                   FloorFromSummary(summary));
  VideoWriter writer(out, options.width, options.height,
                     FrameRate(summary, trajectories), video);
  Progress progress("animate", trajectories.num_frames());
  for (int row = 0; row < trajectories.num_frames(); ++row) {
    writer.Write(renderer.Render(row));
    progress.Update(row + 1);
  }
  writer.Close();
  AddToFolderWhenInside(dir, out);  // a video written there belongs to it
  progress.Finish();
  std::printf("%s: %d frames, %dx%d, view az %g el %g\n", out.c_str(),
              trajectories.num_frames(), options.width, options.height,
              options.azimuth_deg, options.elevation_deg);
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("animate",
                 "re-render animation.mp4 of a result from another viewpoint",
                 RunAnimate);

}  // namespace coplanar::cli
