#pragma once
// The collected results of a campaign, written by one process after its runs (docs/campaign.md):
// campaign.csv (one row per run), envelopes.csv (Mohr-Coulomb c and φ per family of runs at
// several σ3, peak and residual), campaign_replicates.csv and envelopes_replicates.csv (mean and
// standard deviation over seeds and law samples, when there are several), campaign.h5 (every
// series), trends.json (the paper's six findings as checks) and figures/.

#include <filesystem>
#include <iosfwd>

#include "campaign_plan.hpp"

namespace bondlab::app::campaign {

struct CollectSummary {
  std::size_t done = 0, failed = 0;
};

// Reads every run's directory under `out`, writes the collected files and prints the run table,
// the envelopes and the trends table to `report`.
CollectSummary collect(const Plan& plan, const std::filesystem::path& out, bool plots, std::ostream& report);

}  // namespace bondlab::app::campaign
