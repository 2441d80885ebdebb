#pragma once
// The paper's six findings (Section 3.3) evaluated on a campaign, as trends.json holds them: each
// with the numbers it rests on (means over the runs at each (R_tb, sigma3)), its tolerance, `pass`
// (null when the campaign cannot decide it) and the comparisons that failed. docs/campaign.md
// states each check.

#include <nlohmann/json.hpp>
#include <vector>

#include "bondlab/campaign/results.hpp"

namespace bondlab::campaign {

[[nodiscard]] nlohmann::json evaluate_trends(const Plan& plan, const std::vector<RunRow>& rows,
                                             const std::vector<FamilyFit>& fits);

}  // namespace bondlab::campaign
