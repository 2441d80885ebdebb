#pragma once
// The diagnosis as JSON (`bondlab diagnose --json FILE`):
//   {"base": {"rmse_N", "noise_N", ...}, "segments": [{"test_type", "normal_force_N", "branch", "n",
//    "rmse_N", "bias_N", "systematic", ...}], "candidates": [{"effect", "description", "delta_bic",
//    "delta_aic", "rmse_N", "params": {}, ...}], "verdict": {"missing_effects": [...],
//    "unexplained_segments": [...], "outlier_tests": [test_id...], "text": "..."},
//    "outlier_tests": [{"test_id", "feature", "value", "replicates_median", "reference" (what the other
//    tests predict), "deviation", "robust_z", ...}], "outliers_kept": null or {"missing_effects",
//    "degenerate", "base_rmse_N", "noise_N", "parameter_shifts": [{"name", "unit", "without", "with",
//    "stderr_without"}]}, "degenerate": ["..."]}
// Each candidate carries "where_they_differ": null, or {"segments", "samples", "n_effective",
// "sse_candidate", "sse_refitted", "delta_bic", "supported"} (where_they_differ.hpp).
// Envelope segments (branch "envelope_peak") are in "segments" with the curves' segments.
// Extra keys (noise units, runs z, selection steps) follow the required ones.

#include <nlohmann/json.hpp>

#include "bondlab/diagnosis/diagnose.hpp"

namespace bondlab::diagnosis {

[[nodiscard]] nlohmann::json to_json(const Diagnosis& diagnosis);
[[nodiscard]] nlohmann::json to_json(const SegmentStats& segment);

}  // namespace bondlab::diagnosis
