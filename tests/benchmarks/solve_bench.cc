// Solver speed: one 30-frame two-link window (GA + LM), the unit of work the
// pipeline repeats for every window of both legs. Target: <= 5 ms.
#include <benchmark/benchmark.h>

#include "coplanar/solve/solver.h"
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

}  // namespace
}  // namespace coplanar

BENCHMARK_MAIN();
