#pragma once
// The specimen-level calibration's search: CMA-ES (pagmo2) over the free parameters, scaled to the
// unit box, one generation = one campaign of the candidates (forward_model.hpp) in
// DIR/generations/NNN/. Generation 0 is the box centre (the start point, whose replicates give the
// noise model) and population−1 points drawn uniformly in the box from the seed; generation g ≥ 1 is
// what CMA-ES, seeded, asks after the evaluations of generations 0..g−1.
//
// Resuming: pagmo's CMA-ES samples a generation's candidates before it evaluates any of them, so the
// optimiser's state after generation g−1 is reconstructed by replaying the recorded evaluations
// (evolving for g generations from the same seed, each fitness read from the record) and the
// candidates it asks for next are generation g's. A finished generation is read back from its
// evaluations.json; an unfinished one resumes its campaign (finished runs are kept). A failed run
// makes its candidate failed (the worst fitness; its parameters and cause are in the record) and the
// search goes on.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "bondlab/campaign/campaign.hpp"
#include "bondlab/specimen/forward_model.hpp"
#include "bondlab/specimen/misfit.hpp"

namespace bondlab::specimen {

// The fitness of a failed candidate: worse than any evaluated one (CMA-ES only ranks them).
inline constexpr double kFailedFitness = 1e30;

struct FitOptions {
  int generations = 6;                 // after generation 0
  std::optional<int> population;       // default max(5, 4 + floor(3 ln d)) (CMA-ES needs 5 or more)
  unsigned seed = 1;                   // of generation 0's draw and of CMA-ES
  double sigma0 = 0.3;                 // CMA-ES's initial step, in units of the box's width
  campaign::CampaignOptions runs;      // jobs, threads, progress and testing aids of every campaign
  std::optional<int> kill_generation;  // testing aid: runs.kill_* apply in this generation only
  // Generation 0's first points, in the unit box, the first of them the start point (a diagnosis's
  // candidate fit starts at the base fit's best with the effect off); empty: the box centre.
  std::vector<std::vector<double>> initial;
  // Generation 0's other points are drawn uniformly within ±spread[k] box widths of the start point
  // (clipped to the box); empty: the whole box.
  std::vector<double> spread;
  // The noise model to weigh the misfit with; none: estimated from the start point's replicates.
  std::optional<NoiseModel> noise;
  // Where the replicate samples are prepared (root/samples); empty: the fit's own directory.
  std::filesystem::path samples_root;
  // Generation 0's start point made before (a diagnosis's candidate fit starts at its model with
  // the effect off, which is that model: its best candidate's runs): those runs are taken, not
  // run again. Empty: the start point is run.
  std::optional<KnownRuns> start_runs;
};

struct Evaluation {
  int generation = 0;
  std::size_t candidate = 0;
  std::vector<double> unit;  // in the unit box (the optimiser's coordinates)
  std::vector<double> x;     // in SI, as run
  bool ok = false;
  std::string reason;
  double fitness = kFailedFitness;
  Misfit misfit;
};

struct FitResult {
  std::vector<Evaluation> evaluations;  // in generation and candidate order
  NoiseModel noise;
  std::size_t start = 0;  // the start point's evaluation (generation 0, candidate 0)
  std::size_t best = 0;   // the best evaluation
  int population = 0;
};

[[nodiscard]] int default_population(std::size_t free_parameters);
// Generation 0 in the unit box: options.initial (or the box centre), then points drawn from the seed (within
// options.spread of the start point when given).
[[nodiscard]] std::vector<std::vector<double>> generation_zero(std::size_t dimension, int population,
                                                               const FitOptions& options);
// The unit-box point of a parameter vector and back.
[[nodiscard]] std::vector<double> to_si(const SpecimenSetup& setup, const std::vector<double>& unit);

// Runs (or resumes) the search in dir/generations/. InputError for bad input or a record that does
// not match; std::runtime_error when the start point fails (no noise model); Interrupted propagates.
[[nodiscard]] FitResult run_fit(const SpecimenSetup& setup, const FitOptions& options,
                                const std::filesystem::path& dir, std::ostream& report);

// The candidates CMA-ES asks for in `generation` (≥ 1) after the recorded evaluations: exposed for
// the test that the replay does not depend on the placeholder fitness of the asked candidates.
[[nodiscard]] std::vector<std::vector<double>> asked_candidates(
    std::size_t dimension, int population, unsigned seed, double sigma0,
    const std::vector<std::vector<double>>& generation0,
    const std::vector<std::pair<std::vector<double>, double>>& record, int generation, double placeholder);

}  // namespace bondlab::specimen
