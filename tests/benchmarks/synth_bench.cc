// Synthesiser speed: truth generation, frame rendering (720p / 1080p) and
// whole clips (render + H.264 encode), in frames per second.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "coplanar/synth/synth.h"

namespace {

coplanar::SynthOptions Options(int height) {
  coplanar::SynthOptions o;
  o.height = height;
  o.width = height * 16 / 9;
  return o;
}

void BM_SynthGenerateTruth(benchmark::State& state) {
  const coplanar::SynthOptions o = Options(720);
  long frames = 0;
  for (auto _ : state) {
    const coplanar::SynthTruth t = coplanar::GenerateTruth(o);
    frames += t.truth2d.num_frames();
  }
  state.SetItemsProcessed(frames);
}
BENCHMARK(BM_SynthGenerateTruth)->Unit(benchmark::kMillisecond);

void BM_SynthRenderFrame(benchmark::State& state) {
  coplanar::SynthOptions o = Options(static_cast<int>(state.range(0)));
  o.clutter = "all";
  const coplanar::SynthTruth t = coplanar::GenerateTruth(o);
  coplanar::SynthRenderer renderer(t, o);
  int f = 0;
  for (auto _ : state) {
    cv::Mat img = renderer.Render(f);
    benchmark::DoNotOptimize(img.data);
    f = (f + 1) % t.truth2d.num_frames();
  }
  state.SetItemsProcessed(state.iterations());  // items_per_second = fps
}
BENCHMARK(BM_SynthRenderFrame)
    ->Arg(720)
    ->Arg(1080)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

void BM_SynthClip720p(benchmark::State& state) {
  const coplanar::SynthOptions o = Options(720);
  const std::string dir =
      (std::filesystem::temp_directory_path() / "coplanar-bench-synth")
          .string();
  long frames = 0;
  for (auto _ : state) {
    const coplanar::SynthClipSummary s = coplanar::WriteSynthClip(o, dir);
    frames += s.frames;
  }
  std::filesystem::remove_all(dir);
  state.SetItemsProcessed(frames);  // synth frames per second, encode included
}
BENCHMARK(BM_SynthClip720p)
    ->Unit(benchmark::kMillisecond)
    ->Iterations(2)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
