#pragma once
// The forward model of the specimen-level calibration (and of a diagnosis on the same data): the
// measured triaxial curves, the campaign file C.toml (the samples with their replicate seeds, the
// law, the run settings) and the free parameters. A list of candidate parameter vectors runs as one
// campaign: C.toml with its paths made absolute, an axis of points (one point per candidate, key
// "candidate") and a σ3 axis from the measured curves, written to DIR/campaign.toml and run into DIR
// by campaign::run_campaign (so it resumes, runs --jobs N, and is an ordinary campaign directory:
// `bondlab campaign --config DIR/campaign.toml --out DIR --only K` runs one of its runs). The
// replicate samples are prepared once into a shared directory and linked into each campaign.

#include <cstddef>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "bondlab/campaign/campaign.hpp"
#include "bondlab/campaign/measured.hpp"
#include "bondlab/campaign/plan.hpp"
#include "bondlab/specimen/free_parameter.hpp"
#include "bondlab/specimen/misfit.hpp"

namespace bondlab::specimen {

struct SpecimenSetup {
  std::filesystem::path measured_file, campaign_file;
  std::vector<campaign::MeasuredCurve> curves;  // in the measured file's order
  std::vector<FreeParameter> free;
  campaign::Plan base;  // C.toml as validated, at the box centre
  std::string
      campaign_toml;  // C.toml with absolute paths and without axes (the candidates' campaigns start with it)
  double residual_window = 0.02;
  [[nodiscard]] std::size_t replicates() const { return base.seeds.size(); }
  [[nodiscard]] std::vector<double> centre() const;
};

// Reads and checks the measured curves, C.toml and the free parameters: InputError naming the file
// and line or the key (a curve with fewer than 3 points or whose strain does not increase, C.toml
// axes other than a σ3 axis matching the measured σ3s, a free key that an [[override]] sets too,
// one σ3 with several free strength parameters: which of them cannot be identified).
[[nodiscard]] SpecimenSetup load_setup(const std::filesystem::path& measured,
                                       const std::filesystem::path& campaign,
                                       const std::vector<std::string>& free);

// The campaign file of these candidates (parameter vectors in SI, in setup.free's order).
[[nodiscard]] std::string candidates_campaign(const SpecimenSetup& setup,
                                              const std::vector<std::vector<double>>& candidates);

struct CandidateRuns {
  bool ok = false;
  std::string reason;            // the first failed run's name and cause
  std::vector<CurveSet> curves;  // per measured curve
};

struct CandidatesOutcome {
  std::vector<CandidateRuns> candidates;
  campaign::CampaignOutcome campaign;
};

// A candidate whose runs were made before, in another campaign of the same measured curves and
// samples: candidate `candidate` of the campaign in `dir`, the same model as far as the result
// goes (`why` says how).
struct KnownRuns {
  std::filesystem::path dir;
  std::size_t candidate = 0;
  std::string why;
};

// Runs the candidates as one campaign in `dir` (resuming what is there), with `settings`' jobs,
// threads, progress and testing aids; the samples are prepared in `samples_root`/samples. A failed
// run makes its candidate failed (reason named); InputError and bondlab::Interrupted propagate.
// The candidates in `known` (by index) take the runs named there (campaign::adopt_run) instead of
// running them.
[[nodiscard]] CandidatesOutcome run_candidates(const SpecimenSetup& setup,
                                               const std::vector<std::vector<double>>& candidates,
                                               const std::filesystem::path& dir,
                                               const std::filesystem::path& samples_root,
                                               campaign::CampaignOptions settings, std::ostream& report,
                                               const std::map<std::size_t, KnownRuns>& known = {});

// The candidates' curves of a campaign `dir` that ran before (nothing is run).
[[nodiscard]] std::vector<CandidateRuns> read_candidates(const SpecimenSetup& setup,
                                                         const std::filesystem::path& dir);

struct CandidateMisfit {
  bool ok = false;
  std::string reason;
  Misfit misfit;
};

// What a diagnosis reuses: run these parameter vectors as one campaign and return each one's misfit
// per σ3 and segment against the noise model.
[[nodiscard]] std::vector<CandidateMisfit> evaluate_candidates(
    const SpecimenSetup& setup, const NoiseModel& noise, const std::vector<std::vector<double>>& candidates,
    const std::filesystem::path& dir, const std::filesystem::path& samples_root,
    const campaign::CampaignOptions& settings, std::ostream& report);

}  // namespace bondlab::specimen
