// Solver speed: one 30-frame two-link window (GA + LM), the unit of work the
// pipeline repeats for every window of both legs. Target: <= 5 ms.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>

#include "coplanar/solve/solver.h"
#include "coplanar/synth/synth.h"
#include "solve/synthetic_leg.h"

namespace coplanar {
namespace {

testing::SyntheticLeg BenchLeg() {
  testing::SyntheticLegOptions o;
  o.frames = 30;
  o.noise_px = 0.5;
  o.seed = 7;
  return testing::MakeSyntheticLeg(o);
}

// GA + LM of one window through the public entry point.
void BM_SolveTwoLinkWindow30(benchmark::State& state) {
  const testing::SyntheticLeg leg = BenchLeg();
  const Camera camera = Camera::FromFocal(1280, 720, 1000.0);
  SolveOptions options;
  options.window_mode = WindowMode::kAll;
  for (auto _ : state) {
    SolveResult result = SolveTracks(leg.tracks, camera, options);
    benchmark::DoNotOptimize(result.windows.front().normal);
  }
}
BENCHMARK(BM_SolveTwoLinkWindow30)->Unit(benchmark::kMillisecond);

ChainRays Rays(const testing::SyntheticLeg& leg, const Camera& camera,
               ChainPixels* pixels) {
  ChainRays rays;
  rays.num_joints = pixels->num_joints = 3;
  for (int f = 0; f < leg.tracks.num_frames(); ++f) {
    for (const char* joint : {"waist", "knee", "ankle"}) {
      const Eigen::Vector2d p = leg.tracks.Find("right", joint)->pixel[f];
      pixels->pixels.push_back(p);
      rays.rays.push_back(RayFromNormalised(camera.NormalisedFromPixel(p)));
    }
  }
  return rays;
}

// The parts: the GA alone, one LM from the GA's plane.
void BM_GeneticTwoLinkWindow30(benchmark::State& state) {
  const testing::SyntheticLeg leg = BenchLeg();
  const Camera camera = Camera::FromFocal(1280, 720, 1000.0);
  ChainPixels pixels;
  const ChainRays rays = Rays(leg, camera, &pixels);
  const LengthCriterionEvaluator xi2(rays);
  GeneticOptions options;
  int evaluations = 0;
  for (auto _ : state) {
    GeneticSummary s = RunGenetic(
        [&](const double* g) {
          return xi2(Plane{g[0], g[1]});
        },
        2, options, 1);
    evaluations = s.evaluations;
    benchmark::DoNotOptimize(s.best_cost);
  }
  state.counters["evaluations"] = evaluations;
}
BENCHMARK(BM_GeneticTwoLinkWindow30)->Unit(benchmark::kMillisecond);

void BM_RefineTwoLinkWindow30(benchmark::State& state) {
  const testing::SyntheticLeg leg = BenchLeg();
  const Camera camera = Camera::FromFocal(1280, 720, 1000.0);
  ChainPixels pixels;
  const ChainRays rays = Rays(leg, camera, &pixels);
  ChainModel start;
  InitialChainModel(rays, Plane{0.55, 0.03}, &start);
  int iterations = 0;
  for (auto _ : state) {
    ChainModel model = start;
    RefineSummary s = RefineChain(pixels, camera, PlaneConstraint::kGeneral,
                                  RefineOptions(), &model);
    iterations = s.iterations;
    benchmark::DoNotOptimize(model.plane.nx);
  }
  state.counters["iterations"] = iterations;
}
BENCHMARK(BM_RefineTwoLinkWindow30)->Unit(benchmark::kMillisecond);

void BM_LengthCriterion30(benchmark::State& state) {
  const testing::SyntheticLeg leg = BenchLeg();
  const Camera camera = Camera::FromFocal(1280, 720, 1000.0);
  ChainPixels pixels;
  const LengthCriterionEvaluator xi2(Rays(leg, camera, &pixels));
  double nx = 0.5;
  for (auto _ : state) {
    benchmark::DoNotOptimize(xi2(Plane{nx, 0.01}));
    nx += 1e-9;
  }
}
BENCHMARK(BM_LengthCriterion30)->Unit(benchmark::kMicrosecond);

// A whole clip, two legs: the parametric gait on a treadmill (speed 0, so
// that any length stays in the image), 720p, 0.3 px noise on the detected
// markers, hidden markers lost. range(0) = frames, range(1) = 1 with the
// clip model (--clip-model), 0 the windows alone (today's default): their
// ratio in the same run is the model's cost. The model is timed on 600
// frames only: it takes its iteration limit on this treadmill clip (time
// linear in the frames: 20000 took minutes).
Tracks2D ClipTracks(int frames, Camera* camera) {
  SynthOptions o;
  o.frames = frames;
  o.gait.speed_m_s = 0.0;
  const SynthTruth truth = GenerateTruth(o);
  *camera = truth.camera;
  Tracks2D tracks = truth.truth2d;
  uint64_t state = 12345;
  auto normal = [&]() {  // Box-Muller on a 64-bit LCG: seeded, portable
    auto uniform = [&]() {
      state = state * 6364136223846793005ULL + 1442695040888963407ULL;
      return ((state >> 11) + 0.5) / 9007199254740992.0;
    };
    return std::sqrt(-2.0 * std::log(uniform())) *
           std::cos(2.0 * M_PI * uniform());
  };
  for (MarkerTrack& m : tracks.markers) {
    for (size_t f = 0; f < m.pixel.size(); ++f) {
      const Eigen::Vector2d noise(0.3 * normal(), 0.3 * normal());
      if (m.status[f] == MarkerStatus::kDetected) {
        m.pixel[f] += noise;
      } else {
        m.status[f] = MarkerStatus::kLost;
        m.pixel[f] = Eigen::Vector2d::Constant(NAN);
      }
    }
  }
  return tracks;
}

void BM_SolveClip(benchmark::State& state) {
  Camera camera;
  const Tracks2D tracks = ClipTracks(int(state.range(0)), &camera);
  SolveOptions options;
  options.clip.enabled = state.range(1) != 0;
  for (auto _ : state) {
    SolveResult result = SolveTracks(tracks, camera, options);
    benchmark::DoNotOptimize(result.trajectories.joints.front().camera);
    state.counters["model_s"] = result.clip.seconds;
    if (result.clip.fitted) state.SetLabel(result.clip.BriefReport());
  }
}
BENCHMARK(BM_SolveClip)
    ->Args({600, 0})
    ->Args({600, 1})
    ->Args({1000, 0})
    ->Args({5000, 0})
    ->Args({20000, 0})
    ->Unit(benchmark::kMillisecond)
    ->Iterations(1);

}  // namespace
}  // namespace coplanar

BENCHMARK_MAIN();
