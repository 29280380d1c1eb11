// coplanar probe VIDEO: what the decoder sees (size, rate, frames).
#include <cstdio>

#include "command.h"
#include "coplanar/core/error.h"
#include "coplanar/video/video_reader.h"

namespace coplanar::cli {
namespace {

int RunProbe(int argc, char** argv) {
  std::string path;
  bool count = false;
  ArgParser p("probe",
              "Print a video's codec, size (after rotation), frame rate and "
              "frame count as the decoder sees them.");
  p.AddPositional("VIDEO", &path, "video file");
  p.AddFlag("count", &count, "decode every frame and count them (exact)");
  if (!p.Parse(argc, argv)) return kExitOk;
  VideoReaderOptions options;
  options.allow_truncated = true;  // probe reports a cut file (a warning)
  VideoReader reader(path, options);
  long frames = reader.frame_count();
  double last_time = 0;
  if (count) {
    VideoFrame frame;
    while (reader.Read(&frame)) last_time = frame.time_s;
    frames = reader.frames_read();
  }
  std::printf("file: %s\ncodec: %s\nwidth: %d\nheight: %d\nfps: %.6g\n",
              path.c_str(), reader.codec_name().c_str(), reader.width(),
              reader.height(), reader.fps());
  std::printf("frames: %ld%s\nduration_s: %.6g\nrotation_deg: %d\n", frames,
              count ? "" : " (from the container)", reader.duration_s(),
              reader.rotation_deg());
  if (count) std::printf("last_frame_time_s: %.6g\n", last_time);
  return kExitOk;
}

}  // namespace

COPLANAR_COMMAND("probe", "print a video's size, frame rate and frame count",
                 RunProbe);

}  // namespace coplanar::cli
