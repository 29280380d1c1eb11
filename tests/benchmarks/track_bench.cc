// Pass 1 speed (issue 5): detection + tracking frames per second at 720p and
// 1080p, and as a ratio to decoding alone in the same run. Clips: 150-frame
// synth walks with all clutter, made once in a temporary folder (or
// COPLANAR_BENCH_CLIP_720 / COPLANAR_BENCH_CLIP_1080 = PATH).
//
// Counters of BM_TrackVideo (each iteration decodes the clip alone, then
// runs the whole pass on it):
//   decode_fps        frames / seconds of decoding alone (VideoReader)
//   detect_track_fps  frames / (detection + tracking + labelling seconds,
//                     TrackVideo's own timers)
//   ratio             detect_track_fps / decode_fps (> 1: faster than decode)
//   pass_fps          frames / wall seconds of the whole pass
// BM_Detect times the detector alone on one frame (full frame, or windows
// around every blob found, clutter included).
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "coplanar/core/progress.h"
#include "coplanar/detect/detector.h"
#include "coplanar/pipeline/track_video.h"
#include "coplanar/synth/synth.h"
#include "coplanar/video/video_reader.h"

namespace {

std::string Clip(int height) {
  const char* env = std::getenv(height == 720 ? "COPLANAR_BENCH_CLIP_720"
                                              : "COPLANAR_BENCH_CLIP_1080");
  if (env && *env) return env;
  const std::string dir = (std::filesystem::temp_directory_path() /
                           ("coplanar-bench-track-" + std::to_string(height)))
                              .string();
  const std::string clip = dir + "/clip.mp4";
  if (!std::filesystem::exists(clip)) {
    coplanar::SetQuiet(true);
    coplanar::SynthOptions o;
    o.height = height;
    o.width = height * 16 / 9;
    o.frames = 150;
    o.clutter = "all";
    coplanar::WriteSynthClip(o, dir);
  }
  return clip;
}

void BM_Decode(benchmark::State& state) {  // decoding alone
  const std::string clip = Clip(static_cast<int>(state.range(0)));
  long frames = 0;
  for (auto _ : state) {
    coplanar::VideoReader reader(clip);
    coplanar::VideoFrame frame;
    while (reader.Read(&frame)) {
      benchmark::DoNotOptimize(frame.bgr.data);
      ++frames;
    }
  }
  state.SetItemsProcessed(frames);
}
BENCHMARK(BM_Decode)
    ->Arg(720)
    ->Arg(1080)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_TrackVideo(benchmark::State& state) {
  const std::string clip = Clip(static_cast<int>(state.range(0)));
  coplanar::TrackVideoOptions options;
  options.progress = false;
  options.search_windows = state.range(1) != 0;
  double decode_alone = 0, work = 0, pass = 0;
  long frames = 0;
  for (auto _ : state) {
    // Decoding alone, then the whole pass, on the same clip in the same run.
    auto t0 = std::chrono::steady_clock::now();
    {
      coplanar::VideoReader reader(clip);
      coplanar::VideoFrame frame;
      while (reader.Read(&frame)) benchmark::DoNotOptimize(frame.bgr.data);
    }
    auto t1 = std::chrono::steady_clock::now();
    const coplanar::TrackVideoResult r = coplanar::TrackVideo(clip, options);
    auto t2 = std::chrono::steady_clock::now();
    decode_alone += std::chrono::duration<double>(t1 - t0).count();
    pass += std::chrono::duration<double>(t2 - t1).count();
    work += r.seconds_detect + r.seconds_track;
    frames += r.tracks.num_frames();
  }
  state.SetItemsProcessed(frames);
  state.counters["decode_fps"] = frames / decode_alone;
  state.counters["detect_track_fps"] = frames / work;
  state.counters["ratio"] = decode_alone / work;
  state.counters["pass_fps"] = frames / pass;
  state.SetLabel(options.search_windows ? "windows" : "full frame");
}
BENCHMARK(BM_TrackVideo)
    ->Args({720, 1})
    ->Args({1080, 1})
    ->Args({720, 0})
    ->Args({1080, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_Detect(benchmark::State& state) {
  const std::string clip = Clip(static_cast<int>(state.range(0)));
  coplanar::VideoReader reader(clip);
  coplanar::VideoFrame frame;
  for (int i = 0; i < 75 && reader.Read(&frame); ++i) {
  }
  const coplanar::MarkerSet markers = coplanar::MarkerSet::Default();
  coplanar::MarkerDetector detector(markers, coplanar::DetectOptions());
  // Windows as the tracker would ask for: around the markers found.
  std::vector<coplanar::SearchWindow> windows;
  for (const auto& d : detector.Detect(frame.bgr)) {
    const int half = static_cast<int>(8 * d.radius_px);
    windows.push_back({d.leg, cv::Rect(static_cast<int>(d.pixel.x()) - half,
                                       static_cast<int>(d.pixel.y()) - half,
                                       2 * half, 2 * half)});
  }
  const bool use_windows = state.range(1) != 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(
        detector.Detect(frame.bgr, use_windows ? &windows : nullptr));
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(use_windows ? "windows" : "full frame");
}
BENCHMARK(BM_Detect)
    ->Args({720, 0})
    ->Args({720, 1})
    ->Args({1080, 0})
    ->Args({1080, 1})
    ->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
