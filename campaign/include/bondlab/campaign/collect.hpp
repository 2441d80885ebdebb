#pragma once
// The collected results of a campaign, written by one process after its runs (docs/campaign.md):
// campaign.csv (one row per run), envelopes.csv (Mohr-Coulomb c and φ per family of runs at
// several σ3, peak and residual), campaign_replicates.csv and envelopes_replicates.csv (mean and
// standard deviation over seeds and law samples, when there are several), campaign.h5 (every
// series), trends.json (the paper's six findings as checks), figures/ and, with laboratory curves,
// measured_comparison.csv.

#include <filesystem>
#include <iosfwd>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/campaign/plan.hpp"

namespace bondlab::campaign {

struct CollectSummary {
  std::size_t done = 0, failed = 0;
};

// Reads every run's directory under `out`, writes the collected files and prints the run table,
// the envelopes and the trends table to `report`. With `measured` curves: measured_comparison.csv
// (rmse per run and segment) and the curves overlaid on the figures. With `html` (a file name): the
// collected results as one HTML page there (campaign_html.hpp).
CollectSummary collect(const Plan& plan, const std::filesystem::path& out, bool plots,
                       const std::vector<MeasuredCurve>& measured, std::ostream& report,
                       const std::filesystem::path& html = {});

}  // namespace bondlab::campaign
