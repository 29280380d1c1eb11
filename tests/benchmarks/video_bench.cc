// Decode throughput of VideoReader (frames per second, BGR out) on a 720p
// clip: COPLANAR_BENCH_CLIP=PATH, else a 10 s 720p synth clip made once in
// a temporary folder. scripts/bench_video.sh compares it with
// `ffmpeg -i clip -f null -` on the same clip in the same run.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <filesystem>
#include <string>

#include "coplanar/synth/synth.h"
#include "coplanar/video/video_reader.h"
#include "coplanar/video/video_writer.h"

namespace {

const std::string& BenchClip() {
  static const std::string path = [] {
    const char* env = std::getenv("COPLANAR_BENCH_CLIP");
    if (env && *env) return std::string(env);
    const std::string dir =
        (std::filesystem::temp_directory_path() / "coplanar-bench-video")
            .string();
    const std::string clip = dir + "/clip.mp4";
    if (!std::filesystem::exists(clip)) {
      coplanar::SynthOptions options;  // 1280x720
      options.frames = 300;
      coplanar::WriteSynthClip(options, dir);
    }
    return clip;
  }();
  return path;
}

void BM_VideoReaderDecode(benchmark::State& state) {
  const std::string& clip = BenchClip();
  coplanar::VideoReaderOptions options;
  options.threads = static_cast<int>(state.range(0));
  options.prefetch_frames = static_cast<int>(state.range(1));
  long frames = 0;
  int width = 0, height = 0;
  for (auto _ : state) {
    // Opening (probe, stream info) is not timed, as ffmpeg's -benchmark
    // rtime starts after its inputs are opened.
    state.PauseTiming();
    coplanar::VideoReader reader(clip, options);
    state.ResumeTiming();
    coplanar::VideoFrame frame;
    while (reader.Read(&frame)) {
      benchmark::DoNotOptimize(frame.bgr.data);
      ++frames;
    }
    width = reader.width(), height = reader.height();
  }
  state.SetItemsProcessed(frames);  // items_per_second = decode fps
  state.SetLabel(std::to_string(width) + "x" + std::to_string(height));
}
// Args: decoder threads (0 = auto), prefetch frames (0 = decode on the
// caller's thread). Real time: the decoder's own threads do most of the work.
BENCHMARK(BM_VideoReaderDecode)
    ->ArgNames({"threads", "prefetch"})
    ->Args({0, 4})
    ->Args({0, 0})
    ->Args({1, 4})
    ->Args({1, 0})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_VideoWriterEncode720p(benchmark::State& state) {
  coplanar::SynthOptions synth;
  synth.frames = 30;
  const coplanar::SynthTruth truth = coplanar::GenerateTruth(synth);
  coplanar::SynthRenderer renderer(truth, synth);
  std::vector<cv::Mat> frames;
  for (int i = 0; i < 30; ++i) frames.push_back(renderer.Render(i));
  const std::string path =
      (std::filesystem::temp_directory_path() / "coplanar-bench-encode.mp4")
          .string();
  long n = 0;
  for (auto _ : state) {
    coplanar::VideoWriter writer(path, synth.width, synth.height, synth.fps);
    for (const cv::Mat& f : frames) writer.Write(f);
    writer.Close();
    n += frames.size();
  }
  std::filesystem::remove(path);
  state.SetItemsProcessed(n);
}
BENCHMARK(BM_VideoWriterEncode720p)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
