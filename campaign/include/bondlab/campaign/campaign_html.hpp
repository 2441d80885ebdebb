#pragma once
// The collected campaign as one self-contained HTML page (`bondlab campaign --html FILE`): q–ε_a and
// ε_v–ε_a of every run, per σ3 (laboratory curves overlaid when given), the peak and residual strength
// envelopes in s–t space with their fitted lines, the envelope table (c, φ with 95 % intervals), the
// run table and the paper's trends with pass or fail. Uses the SVG helpers of common/svg_plot.hpp.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/campaign/results.hpp"

namespace bondlab::campaign {

// `trends`: the array evaluate_trends() returns (trends.hpp).
[[nodiscard]] std::string campaign_html(const Plan& plan, const std::vector<RunRow>& rows,
                                        const std::vector<FamilyFit>& fits, const nlohmann::json& trends,
                                        const std::vector<MeasuredCurve>& measured);

}  // namespace bondlab::campaign
