#include "coplanar/solve/genetic.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <set>

#include "coplanar/core/error.h"
#include "coplanar/solve/geometry.h"
#include "solve/synthetic_leg.h"

namespace coplanar {
namespace {

// Two wells: the global one at (1, 2) with cost 0, a local one at (-2, -1)
// with cost 0.3.
double TwoWells(const double* g) {
  const double a = (g[0] - 1) * (g[0] - 1) + (g[1] - 2) * (g[1] - 2);
  const double b = 0.3 + (g[0] + 2) * (g[0] + 2) + (g[1] + 1) * (g[1] + 1);
  return std::min(a, b);
}

constexpr double kWellTol = 0.02;  // gene units (range 6, 16 bits)

TEST(Genetic, FindsGlobalWellAndKeepsTheOtherAsSecond) {
  GeneticOptions options;
  options.cost_threshold = 0.0;
  const GeneticSummary s = RunGenetic(TwoWells, 2, options, 42);
  ASSERT_EQ(s.best.size(), 2u);
  EXPECT_NEAR(s.best[0], 1.0, kWellTol);
  EXPECT_NEAR(s.best[1], 2.0, kWellTol);
  EXPECT_LT(s.best_cost, kWellTol * kWellTol);
  ASSERT_EQ(s.second.size(), 2u);
  // The second is distinct from the best (default: > 10% of the range).
  EXPECT_GT(std::max(std::abs(s.second[0] - s.best[0]),
                     std::abs(s.second[1] - s.best[1])),
            0.6);
  EXPECT_GE(s.second_cost, s.best_cost);
  EXPECT_LE(s.best_cost, s.initial_cost);
  EXPECT_GT(s.evaluations, options.population_size);
}

TEST(Genetic, SameSeedSameRunDifferentSeedDifferentRun) {
  GeneticOptions options;
  const GeneticSummary a = RunGenetic(TwoWells, 2, options, 7);
  const GeneticSummary b = RunGenetic(TwoWells, 2, options, 7);
  const GeneticSummary c = RunGenetic(TwoWells, 2, options, 8);
  EXPECT_EQ(a.best, b.best);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.best_cost, b.best_cost);
  EXPECT_TRUE(a.best != c.best || a.evaluations != c.evaluations);
}

TEST(Genetic, StopsAtCostThreshold) {
  GeneticOptions options;
  options.cost_threshold = 0.05;
  options.stall_generations = 0;
  const GeneticSummary s = RunGenetic(TwoWells, 2, options, 1);
  EXPECT_EQ(s.termination, GeneticTermination::kCostThreshold);
  EXPECT_LE(s.best_cost, 0.05);
  EXPECT_LT(s.generations, options.max_generations);
}

TEST(Genetic, StopsAtGenerationLimitWithElitesNotReevaluated) {
  GeneticOptions options;
  options.cost_threshold = -1.0;
  options.stall_generations = 0;
  options.max_generations = 5;
  options.population_size = 20;
  options.elite_count = 3;
  int calls = 0;
  const GeneticSummary s = RunGenetic(
      [&](const double* g) {
        ++calls;
        return TwoWells(g);
      },
      2, options, 3);
  EXPECT_EQ(s.termination, GeneticTermination::kGenerationLimit);
  EXPECT_EQ(s.generations, 5);
  EXPECT_EQ(s.evaluations, 20 + 5 * (20 - 3));
  EXPECT_EQ(calls, s.evaluations);
}

TEST(Genetic, StopsWhenStalled) {
  GeneticOptions options;
  options.cost_threshold = -1.0;
  options.stall_generations = 3;
  options.max_generations = 1000;
  const GeneticSummary s =
      RunGenetic([](const double*) { return 1.0; }, 2, options, 3);
  EXPECT_EQ(s.termination, GeneticTermination::kStalled);
  EXPECT_EQ(s.generations, 3);
}

TEST(Genetic, DecodesGenesWithinRangeAtTheirResolution) {
  GeneticOptions options;
  options.gene_ranges = {{0.0, 7.0, 3}, {-1.0, 1.0, 1}};
  options.max_generations = 3;
  std::set<double> first, second;
  RunGenetic(
      [&](const double* g) {
        first.insert(g[0]);
        second.insert(g[1]);
        return g[0] + g[1];
      },
      2, options, 5);
  for (double v : first) {
    EXPECT_GE(v, 0.0);
    EXPECT_LE(v, 7.0);
    EXPECT_DOUBLE_EQ(v, std::round(v));  // 3 bits over 0..7: integers
  }
  EXPECT_LE(second.size(), 2u);
  for (double v : second) EXPECT_TRUE(v == -1.0 || v == 1.0);
}

TEST(Genetic, InfeasibleIndividualsNeverWin) {
  GeneticOptions options;
  const GeneticSummary s = RunGenetic(
      [](const double* g) {
        if (g[0] < 0.5) return std::numeric_limits<double>::infinity();
        if (g[0] < 1.0) return std::nan("");
        return (g[0] - 2.0) * (g[0] - 2.0);
      },
      1, options, 9);
  EXPECT_GE(s.best[0], 1.0);
  EXPECT_NEAR(s.best[0], 2.0, kWellTol);
}

TEST(Genetic, NoGenesEvaluatesOnce) {
  int calls = 0;
  const GeneticSummary s = RunGenetic(
      [&](const double*) {
        ++calls;
        return 0.25;
      },
      0, GeneticOptions(), 1);
  EXPECT_EQ(calls, 1);
  EXPECT_EQ(s.termination, GeneticTermination::kNoGenes);
  EXPECT_EQ(s.best_cost, 0.25);
}

TEST(GeneticOptions, CheckNamesTheBadFieldAndValue) {
  auto message = [](GeneticOptions o) {
    try {
      o.Check();
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  GeneticOptions o;
  o.population_size = 2;
  EXPECT_NE(message(o).find("population_size = 2"), std::string::npos);
  o = GeneticOptions();
  o.mutation_probability = 1.5;
  EXPECT_NE(message(o).find("mutation_probability = 1.5"), std::string::npos);
  o = GeneticOptions();
  o.elite_count = 40;
  EXPECT_NE(message(o).find("elite_count"), std::string::npos);
  o = GeneticOptions();
  o.bits_per_gene = 31;
  EXPECT_NE(message(o).find("bits"), std::string::npos);
  o = GeneticOptions();
  o.gene_min = 3;
  EXPECT_NE(message(o).find("gene_min"), std::string::npos);
  EXPECT_EQ(message(GeneticOptions()), "");
}

// Exhaustive search of xi2 over [-3, 3]^2: a 121 x 121 grid (step 0.05),
// then every one of the five best grid minima zoomed in six times (to a
// step of about 1e-5).
Plane GridSearch(const LengthCriterionEvaluator& xi2) {
  const int n = 121;
  const double range = 3.0, step = 2 * range / (n - 1);
  std::vector<double> cost(n * n);
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      cost[i * n + j] = xi2(Plane{-range + i * step, -range + j * step});
    }
  }
  std::vector<std::pair<double, int>> minima;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      const double c = cost[i * n + j];
      bool minimum = std::isfinite(c);
      for (int di = -1; di <= 1 && minimum; ++di) {
        for (int dj = -1; dj <= 1; ++dj) {
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= n || b >= n) continue;
          if (cost[a * n + b] < c) minimum = false;
        }
      }
      if (minimum) minima.push_back({c, i * n + j});
    }
  }
  std::sort(minima.begin(), minima.end());
  Plane best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (size_t k = 0; k < std::min<size_t>(5, minima.size()); ++k) {
    Plane centre{-range + (minima[k].second / n) * step,
                 -range + (minima[k].second % n) * step};
    double c = minima[k].first, s = step;
    for (int level = 0; level < 6; ++level, s /= 4) {
      Plane level_best = centre;
      for (int i = -10; i <= 10; ++i) {
        for (int j = -10; j <= 10; ++j) {
          const Plane p{centre.nx + i * s / 5, centre.ny + j * s / 5};
          const double v = xi2(p);
          if (v < c) {
            c = v;
            level_best = p;
          }
        }
      }
      centre = level_best;
    }
    if (c < best_cost) {
      best_cost = c;
      best = centre;
    }
  }
  return best;
}

TEST(Genetic, FindsTheGridSearchBasinIn99Of100NoisyLegs) {
  constexpr int kTrials = 100;
  constexpr int kRequired = 99;
  constexpr double kBasinTolDeg = 2.0;
  int found = 0;
  for (int trial = 1; trial <= kTrials; ++trial) {
    testing::TestRandom random(1000 + trial);
    testing::SyntheticLegOptions o;
    o.noise_px = 0.5;
    o.seed = trial;
    o.yaw_deg = random.Uniform(-60, 60);
    o.pitch_deg = random.Uniform(-15, 15);
    o.phase = random.Uniform(0, 2 * M_PI);
    const testing::SyntheticLeg leg = testing::MakeSyntheticLeg(o);
    ChainRays rays;
    rays.num_joints = 3;
    for (int f = 0; f < o.frames; ++f) {
      for (const char* joint : {"waist", "knee", "ankle"}) {
        rays.rays.push_back(RayFromNormalised(o.camera.NormalisedFromPixel(
            leg.tracks.Find("right", joint)->pixel[f])));
      }
    }
    const LengthCriterionEvaluator xi2(rays);
    const GeneticSummary s = RunGenetic(
        [&](const double* g) {
          return xi2(Plane{g[0], g[1]});
        },
        2, GeneticOptions(), trial);
    const Plane grid = GridSearch(xi2);
    const double angle = AngleBetweenDeg(Plane{s.best[0], s.best[1]}, grid);
    if (angle <= kBasinTolDeg) {
      ++found;
    } else {
      std::printf(
          "trial %d: GA (%.4f, %.4f) cost %.4g vs grid (%.4f, %.4f) cost "
          "%.4g: %.2f deg apart\n",
          trial, s.best[0], s.best[1], s.best_cost, grid.nx, grid.ny, xi2(grid),
          angle);
    }
  }
  std::printf("GA within %.0f deg of the grid search's best: %d of %d\n",
              kBasinTolDeg, found, kTrials);
  EXPECT_GE(found, kRequired);
}

}  // namespace
}  // namespace coplanar
