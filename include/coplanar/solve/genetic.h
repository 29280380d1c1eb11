#pragma once
// The genetic algorithm of Pan & Ma (section 3): a binary-coded chromosome
// of real genes, fitness from a cost (lower is fitter), an initial random
// population, elitism of the best m, a mating pool filled by tournaments,
// one-point crossover and bitwise mutation with their probabilities, and
// termination at a cost threshold, a generation limit or a stall. Seeded: a
// run is reproducible on any platform. Besides the best individual it keeps
// the best one that is `distinct` from it (the mirror ambiguity of the
// plane: docs/reference.md "Ambiguities").
#include <functional>
#include <string>
#include <vector>

namespace coplanar {

// One gene's range and code length.
struct GeneRange {
  double min = -3.0;  // smallest value, gene units
  double max = 3.0;   // largest value, gene units
  int bits = 16;      // code length, bits (1..30)
};

struct GeneticOptions {
  // Range of every gene unless `gene_ranges` is given. For the plane genes
  // nx, ny (dimensionless) +-3 covers normals up to 71.6 deg from the
  // optical axis per component (a leg walking at up to 71 deg to the image
  // plane).
  double gene_min = -3.0;              // gene units
  double gene_max = 3.0;               // gene units
  int bits_per_gene = 16;              // bits (1..30): resolution range/2^bits
  std::vector<GeneRange> gene_ranges;  // per gene; empty = the above
  bool gray_code = true;     // Gray-coded genes (fewer Hamming cliffs)
  int population_size = 40;  // individuals, >= 4
  int elite_count = 2;       // best m copied unchanged, < population
  int mating_pool_size = 0;  // parents per generation; 0 = population
  int tournament_size = 2;   // individuals per selection tournament
  double crossover_probability = 0.85;  // per pair, 0..1
  double mutation_probability = 0.03;   // per bit, 0..1
  int max_generations = 80;             // generation limit, >= 1
  double cost_threshold = 1e-12;  // stop when best cost <= this (cost units)
  int stall_generations = 20;     // stop after this many generations
                                  // without improvement; 0 = never
  double stall_relative_improvement = 1e-6;  // smaller gains count as none
  // Throws InputError naming the bad field and value.
  void Check() const;
};

enum class GeneticTermination {
  kCostThreshold,    // best cost reached cost_threshold
  kGenerationLimit,  // max_generations done
  kStalled,          // no improvement for stall_generations
  kNoGenes,          // nothing to search: the cost was evaluated once
};
const char* ToString(GeneticTermination termination);

struct GeneticSummary {
  int generations = 0;        // generations bred after the initial population
  int evaluations = 0;        // cost evaluations
  double initial_cost = 0.0;  // best cost in the initial population
  double best_cost = 0.0;
  std::vector<double> best;  // best genes
  // Best individual `distinct` from `best` (empty when none was seen).
  std::vector<double> second;
  double second_cost = 0.0;
  GeneticTermination termination = GeneticTermination::kGenerationLimit;
  std::string BriefReport() const;
};

// cost(genes) -> lower is better; +inf or NaN marks an infeasible
// individual. distinct(a, b): whether two gene vectors belong to different
// minima; empty = more than 10% of every range apart in some gene.
using GeneticCost = std::function<double(const double* genes)>;
using GeneticDistinct = std::function<bool(const double* a, const double* b)>;

GeneticSummary RunGenetic(const GeneticCost& cost, int num_genes,
                          const GeneticOptions& options,
                          unsigned long long seed,
                          const GeneticDistinct& distinct = {});

}  // namespace coplanar
