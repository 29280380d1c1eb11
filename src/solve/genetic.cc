#include "coplanar/solve/genetic.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>

#include "coplanar/core/error.h"
#include "random.h"

namespace coplanar {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

template <typename T>
[[noreturn]] void Bad(const std::string& field, const T& value,
                      const std::string& rule) {
  ThrowBadOption("GeneticOptions." + field, value, rule);
}

uint32_t GrayToBinary(uint32_t g) {
  g ^= g >> 16;
  g ^= g >> 8;
  g ^= g >> 4;
  g ^= g >> 2;
  g ^= g >> 1;
  return g;
}

}  // namespace

void GeneticOptions::Check() const {
  auto check_range = [](const std::string& name, double lo, double hi,
                        int bits) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(hi > lo)) {
      std::ostringstream v;
      v << "[" << lo << ", " << hi << "]";
      Bad(name, v.str(), "needs finite min < max");
    }
    if (bits < 1 || bits > 30) Bad(name + ".bits", bits, "must be 1..30");
  };
  check_range("gene_min/gene_max", gene_min, gene_max, bits_per_gene);
  for (size_t i = 0; i < gene_ranges.size(); ++i) {
    check_range("gene_ranges[" + std::to_string(i) + "]", gene_ranges[i].min,
                gene_ranges[i].max, gene_ranges[i].bits);
  }
  if (population_size < 4)
    Bad("population_size", population_size, "must be >= 4");
  if (elite_count < 0 || elite_count >= population_size) {
    Bad("elite_count", elite_count, "must be 0 .. population_size-1");
  }
  if (mating_pool_size < 0)
    Bad("mating_pool_size", mating_pool_size, "must be >= 0");
  if (mating_pool_size == 1) {
    Bad("mating_pool_size", mating_pool_size, "needs at least 2 parents");
  }
  if (tournament_size < 1)
    Bad("tournament_size", tournament_size, "must be >= 1");
  if (!(crossover_probability >= 0.0 && crossover_probability <= 1.0)) {
    Bad("crossover_probability", crossover_probability, "must be in [0, 1]");
  }
  if (!(mutation_probability >= 0.0 && mutation_probability <= 1.0)) {
    Bad("mutation_probability", mutation_probability, "must be in [0, 1]");
  }
  if (max_generations < 1)
    Bad("max_generations", max_generations, "must be >= 1");
  if (std::isnan(cost_threshold))
    Bad("cost_threshold", cost_threshold, "is NaN");
  if (stall_generations < 0) {
    Bad("stall_generations", stall_generations, "must be >= 0");
  }
  if (!(stall_relative_improvement >= 0.0)) {
    Bad("stall_relative_improvement", stall_relative_improvement,
        "must be >= 0");
  }
}

const char* ToString(GeneticTermination termination) {
  switch (termination) {
    case GeneticTermination::kCostThreshold:
      return "cost threshold reached";
    case GeneticTermination::kGenerationLimit:
      return "generation limit";
    case GeneticTermination::kStalled:
      return "stalled";
    case GeneticTermination::kNoGenes:
      return "no free genes";
  }
  return "?";
}

std::string GeneticSummary::BriefReport() const {
  std::ostringstream s;
  s << "GA: " << generations << " generations, " << evaluations
    << " evaluations, cost " << initial_cost << " -> " << best_cost << " ("
    << ToString(termination) << ")";
  if (!best.empty()) {
    s << " at (";
    for (size_t i = 0; i < best.size(); ++i) s << (i ? ", " : "") << best[i];
    s << ")";
  }
  if (!second.empty()) s << ", best distinct " << second_cost;
  return s.str();
}

GeneticSummary RunGenetic(const GeneticCost& cost, int num_genes,
                          const GeneticOptions& options,
                          unsigned long long seed,
                          const GeneticDistinct& distinct) {
  options.Check();
  if (!options.gene_ranges.empty() &&
      static_cast<int>(options.gene_ranges.size()) != num_genes) {
    Bad("gene_ranges", options.gene_ranges.size(),
        "needs one range per gene (" + std::to_string(num_genes) + ")");
  }
  GeneticSummary summary;
  if (num_genes <= 0) {
    summary.best_cost = summary.initial_cost = cost(nullptr);
    summary.evaluations = 1;
    summary.termination = GeneticTermination::kNoGenes;
    return summary;
  }
  std::vector<GeneRange> ranges(num_genes);
  for (int g = 0; g < num_genes; ++g) {
    ranges[g] = options.gene_ranges.empty()
                    ? GeneRange{options.gene_min, options.gene_max,
                                options.bits_per_gene}
                    : options.gene_ranges[g];
  }
  int total_bits = 0;
  for (const GeneRange& r : ranges) total_bits += r.bits;

  SplitMix64 rng(seed);
  const int n = options.population_size;
  const int genes = num_genes;
  using Codes = std::vector<uint32_t>;  // individual-major, genes each

  auto decode = [&](const uint32_t* code, double* out) {
    for (int g = 0; g < genes; ++g) {
      const uint32_t c = options.gray_code ? GrayToBinary(code[g]) : code[g];
      const double top = static_cast<double>((1u << ranges[g].bits) - 1u);
      out[g] = ranges[g].min + (ranges[g].max - ranges[g].min) * (c / top);
    }
  };

  auto default_distinct = [&](const double* a, const double* b) {
    for (int g = 0; g < genes; ++g) {
      if (std::abs(a[g] - b[g]) > 0.1 * (ranges[g].max - ranges[g].min)) {
        return true;
      }
    }
    return false;
  };
  auto is_distinct = [&](const double* a, const double* b) {
    return distinct ? distinct(a, b) : default_distinct(a, b);
  };

  summary.best.assign(genes, 0.0);
  summary.best_cost = kInf;
  summary.second_cost = kInf;
  std::vector<double> second(genes, 0.0);
  bool have_second = false;
  std::vector<double> decoded(genes);

  auto evaluate = [&](const uint32_t* code) {
    decode(code, decoded.data());
    double c = cost(decoded.data());
    ++summary.evaluations;
    if (std::isnan(c)) c = kInf;
    if (c < summary.best_cost) {
      const bool was_best = std::isfinite(summary.best_cost);
      if (was_best && is_distinct(summary.best.data(), decoded.data())) {
        second = summary.best;
        summary.second_cost = summary.best_cost;
        have_second = true;
      } else if (have_second && !is_distinct(second.data(), decoded.data())) {
        have_second = false;
        summary.second_cost = kInf;
      }
      summary.best.assign(decoded.begin(), decoded.end());
      summary.best_cost = c;
    } else if (c < summary.second_cost &&
               is_distinct(summary.best.data(), decoded.data())) {
      second.assign(decoded.begin(), decoded.end());
      summary.second_cost = c;
      have_second = std::isfinite(c);
    }
    return c;
  };

  auto random_code = [&](int g) {
    return static_cast<uint32_t>(rng.Next() >> (64 - ranges[g].bits));
  };

  Codes population(static_cast<size_t>(n) * genes);
  std::vector<double> costs(n);
  for (int i = 0; i < n; ++i) {
    for (int g = 0; g < genes; ++g) population[i * genes + g] = random_code(g);
    costs[i] = evaluate(&population[i * genes]);
  }
  summary.initial_cost = summary.best_cost;

  std::vector<int> order(n);
  auto sort_population = [&]() {
    std::iota(order.begin(), order.end(), 0);
    std::stable_sort(order.begin(), order.end(),
                     [&](int a, int b) { return costs[a] < costs[b]; });
  };
  sort_population();

  const int pool_size =
      options.mating_pool_size > 0 ? options.mating_pool_size : n;
  std::vector<int> pool(pool_size);
  Codes next(population.size());
  std::vector<double> next_costs(n);
  std::vector<uint32_t> child_a(genes), child_b(genes);

  auto tournament = [&]() {
    int winner = static_cast<int>(rng.Below(n));
    for (int t = 1; t < options.tournament_size; ++t) {
      const int other = static_cast<int>(rng.Below(n));
      if (costs[other] < costs[winner]) winner = other;
    }
    return winner;
  };
  auto mutate = [&](uint32_t* code) {
    if (options.mutation_probability <= 0.0) return;
    for (int g = 0; g < genes; ++g) {
      for (int b = 0; b < ranges[g].bits; ++b) {
        if (rng.Uniform() < options.mutation_probability) code[g] ^= 1u << b;
      }
    }
  };
  // One-point crossover at bit `cut` of the concatenated chromosome.
  auto crossover = [&](uint32_t* a, uint32_t* b, int cut) {
    int offset = 0;
    for (int g = 0; g < genes; ++g) {
      const int bits = ranges[g].bits;
      if (cut <= offset) {
        std::swap(a[g], b[g]);
      } else if (cut < offset + bits) {
        // Bits are numbered from the most significant one.
        const int low = offset + bits - cut;  // bits below the cut
        const uint32_t mask = (1u << low) - 1u;
        const uint32_t ta = (a[g] & ~mask) | (b[g] & mask);
        const uint32_t tb = (b[g] & ~mask) | (a[g] & mask);
        a[g] = ta;
        b[g] = tb;
      }
      offset += bits;
    }
  };

  double last_best = summary.best_cost;
  int stall = 0;
  summary.termination = GeneticTermination::kGenerationLimit;
  for (int generation = 1; generation <= options.max_generations;
       ++generation) {
    if (summary.best_cost <= options.cost_threshold) {
      summary.termination = GeneticTermination::kCostThreshold;
      break;
    }
    // Elites.
    int filled = 0;
    for (; filled < options.elite_count; ++filled) {
      const int src = order[filled];
      std::copy_n(&population[src * genes], genes, &next[filled * genes]);
      next_costs[filled] = costs[src];
    }
    // Mating pool.
    for (int p = 0; p < pool_size; ++p) pool[p] = tournament();
    int p = 0;
    while (filled < n) {
      if (p + 1 >= pool_size) {
        // Reshuffle the pool's order for the next pairs.
        for (int i = pool_size - 1; i > 0; --i) {
          std::swap(pool[i], pool[rng.Below(i + 1)]);
        }
        p = 0;
      }
      const int ma = pool[p++], pa = pool[p++];
      std::copy_n(&population[ma * genes], genes, child_a.data());
      std::copy_n(&population[pa * genes], genes, child_b.data());
      if (total_bits > 1 && rng.Uniform() < options.crossover_probability) {
        crossover(child_a.data(), child_b.data(),
                  1 + static_cast<int>(rng.Below(total_bits - 1)));
      }
      mutate(child_a.data());
      mutate(child_b.data());
      std::copy_n(child_a.data(), genes, &next[filled * genes]);
      next_costs[filled] = evaluate(child_a.data());
      ++filled;
      if (filled < n) {
        std::copy_n(child_b.data(), genes, &next[filled * genes]);
        next_costs[filled] = evaluate(child_b.data());
        ++filled;
      }
    }
    population.swap(next);
    costs.swap(next_costs);
    sort_population();
    summary.generations = generation;

    const double gain = last_best - summary.best_cost;
    if (gain > options.stall_relative_improvement * std::abs(last_best) &&
        gain > 0.0) {
      stall = 0;
    } else {
      ++stall;
    }
    last_best = summary.best_cost;
    if (summary.best_cost <= options.cost_threshold) {
      summary.termination = GeneticTermination::kCostThreshold;
      break;
    }
    if (options.stall_generations > 0 && stall >= options.stall_generations) {
      summary.termination = GeneticTermination::kStalled;
      break;
    }
  }
  if (have_second) {
    summary.second = second;
  } else {
    summary.second_cost = kInf;
  }
  return summary;
}

}  // namespace coplanar
