#include "coplanar/solve/genetic.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <numeric>
#include <sstream>
#include <utility>
#include <vector>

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

namespace {

// One-point crossover at bit `cut` of the concatenated chromosome.
void Crossover(const std::vector<GeneRange>& ranges, uint32_t* a, uint32_t* b,
               int cut) {
  int offset = 0;
  for (size_t g = 0; g < ranges.size(); ++g) {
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
}

// One run of the search: the population (individual-major, genes codes
// each) and its costs, the random stream, and in the summary the best
// genes seen and the best ones distinct from them.
class Evolution {
 public:
  Evolution(const GeneticCost& cost, const GeneticOptions& options,
            std::vector<GeneRange> ranges, unsigned long long seed,
            const GeneticDistinct& distinct, GeneticSummary* summary)
      : cost_(cost),
        options_(options),
        ranges_(std::move(ranges)),
        distinct_(distinct),
        summary_(*summary),
        rng_(seed),
        n_(options.population_size),
        genes_(static_cast<int>(ranges_.size())) {
    for (const GeneRange& r : ranges_) total_bits_ += r.bits;
    summary_.best.assign(genes_, 0.0);
    summary_.best_cost = kInf;
    summary_.second_cost = kInf;
    second_.assign(genes_, 0.0);
    decoded_.resize(genes_);
  }

  // The random first generation, evaluated and sorted.
  void Populate() {
    population_.resize(static_cast<size_t>(n_) * genes_);
    costs_.resize(n_);
    for (int i = 0; i < n_; ++i) {
      for (int g = 0; g < genes_; ++g) {
        population_[i * genes_ + g] = RandomCode(g);
      }
      costs_[i] = Evaluate(&population_[i * genes_]);
    }
    summary_.initial_cost = summary_.best_cost;
    order_.resize(n_);
    SortPopulation();
    pool_size_ = options_.mating_pool_size > 0 ? options_.mating_pool_size : n_;
    pool_.resize(pool_size_);
    next_.resize(population_.size());
    next_costs_.resize(n_);
    child_a_.resize(genes_);
    child_b_.resize(genes_);
  }

  // The next generation: the elites, then pairs of children of a
  // tournament-chosen mating pool (crossover, mutation), evaluated.
  void Breed() {
    int filled = 0;
    for (; filled < options_.elite_count; ++filled) {
      const int src = order_[filled];
      std::copy_n(&population_[src * genes_], genes_, &next_[filled * genes_]);
      next_costs_[filled] = costs_[src];
    }
    // Mating pool.
    for (int p = 0; p < pool_size_; ++p) pool_[p] = Tournament();
    int p = 0;
    while (filled < n_) {
      if (p + 1 >= pool_size_) {
        // Reshuffle the pool's order for the next pairs.
        for (int i = pool_size_ - 1; i > 0; --i) {
          std::swap(pool_[i], pool_[rng_.Below(i + 1)]);
        }
        p = 0;
      }
      const int ma = pool_[p++], pa = pool_[p++];
      std::copy_n(&population_[ma * genes_], genes_, child_a_.data());
      std::copy_n(&population_[pa * genes_], genes_, child_b_.data());
      if (total_bits_ > 1 && rng_.Uniform() < options_.crossover_probability) {
        Crossover(ranges_, child_a_.data(), child_b_.data(),
                  1 + static_cast<int>(rng_.Below(total_bits_ - 1)));
      }
      Mutate(child_a_.data());
      Mutate(child_b_.data());
      std::copy_n(child_a_.data(), genes_, &next_[filled * genes_]);
      next_costs_[filled] = Evaluate(child_a_.data());
      ++filled;
      if (filled < n_) {
        std::copy_n(child_b_.data(), genes_, &next_[filled * genes_]);
        next_costs_[filled] = Evaluate(child_b_.data());
        ++filled;
      }
    }
    population_.swap(next_);
    costs_.swap(next_costs_);
    SortPopulation();
  }

  // The summary's second-best genes, when a distinct one was seen.
  void Finish() {
    if (have_second_) {
      summary_.second = second_;
    } else {
      summary_.second_cost = kInf;
    }
  }

 private:
  void Decode(const uint32_t* code, double* out) const {
    for (int g = 0; g < genes_; ++g) {
      const uint32_t c = options_.gray_code ? GrayToBinary(code[g]) : code[g];
      const double top = static_cast<double>((1u << ranges_[g].bits) - 1u);
      out[g] = ranges_[g].min + (ranges_[g].max - ranges_[g].min) * (c / top);
    }
  }

  // By default genes apart by more than a tenth of a range are distinct.
  bool IsDistinct(const double* a, const double* b) const {
    if (distinct_) return distinct_(a, b);
    for (int g = 0; g < genes_; ++g) {
      if (std::abs(a[g] - b[g]) > 0.1 * (ranges_[g].max - ranges_[g].min)) {
        return true;
      }
    }
    return false;
  }

  // The cost of `code` (NaN = inf), kept as the best or the second best.
  double Evaluate(const uint32_t* code) {
    Decode(code, decoded_.data());
    double c = cost_(decoded_.data());
    ++summary_.evaluations;
    if (std::isnan(c)) c = kInf;
    if (c < summary_.best_cost) {
      const bool was_best = std::isfinite(summary_.best_cost);
      if (was_best && IsDistinct(summary_.best.data(), decoded_.data())) {
        second_ = summary_.best;
        summary_.second_cost = summary_.best_cost;
        have_second_ = true;
      } else if (have_second_ && !IsDistinct(second_.data(), decoded_.data())) {
        have_second_ = false;
        summary_.second_cost = kInf;
      }
      summary_.best.assign(decoded_.begin(), decoded_.end());
      summary_.best_cost = c;
    } else if (c < summary_.second_cost &&
               IsDistinct(summary_.best.data(), decoded_.data())) {
      second_.assign(decoded_.begin(), decoded_.end());
      summary_.second_cost = c;
      have_second_ = std::isfinite(c);
    }
    return c;
  }
  uint32_t RandomCode(int g) {
    return static_cast<uint32_t>(rng_.Next() >> (64 - ranges_[g].bits));
  }

  void SortPopulation() {
    std::iota(order_.begin(), order_.end(), 0);
    std::stable_sort(order_.begin(), order_.end(),
                     [&](int a, int b) { return costs_[a] < costs_[b]; });
  }

  int Tournament() {
    int winner = static_cast<int>(rng_.Below(n_));
    for (int t = 1; t < options_.tournament_size; ++t) {
      const int other = static_cast<int>(rng_.Below(n_));
      if (costs_[other] < costs_[winner]) winner = other;
    }
    return winner;
  }

  void Mutate(uint32_t* code) {
    if (options_.mutation_probability <= 0.0) return;
    for (int g = 0; g < genes_; ++g) {
      for (int b = 0; b < ranges_[g].bits; ++b) {
        if (rng_.Uniform() < options_.mutation_probability) code[g] ^= 1u << b;
      }
    }
  }

  const GeneticCost& cost_;
  const GeneticOptions& options_;
  const std::vector<GeneRange> ranges_;
  const GeneticDistinct& distinct_;
  GeneticSummary& summary_;
  SplitMix64 rng_;
  const int n_, genes_;
  int total_bits_ = 0;
  std::vector<double> second_;  // distinct from summary_.best
  bool have_second_ = false;
  std::vector<double> decoded_;
  std::vector<uint32_t> population_, next_;
  std::vector<double> costs_, next_costs_;
  std::vector<int> order_;  // population by cost
  int pool_size_ = 0;
  std::vector<int> pool_;
  std::vector<uint32_t> child_a_, child_b_;
};

}  // namespace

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
  Evolution evolution(cost, options, std::move(ranges), seed, distinct,
                      &summary);
  evolution.Populate();

  double last_best = summary.best_cost;
  int stall = 0;
  summary.termination = GeneticTermination::kGenerationLimit;
  for (int generation = 1; generation <= options.max_generations;
       ++generation) {
    if (summary.best_cost <= options.cost_threshold) {
      summary.termination = GeneticTermination::kCostThreshold;
      break;
    }
    evolution.Breed();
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
  evolution.Finish();
  return summary;
}

}  // namespace coplanar
