#pragma once
// The diagnosis as JSON (`bondlab diagnose --json FILE`):
//   {"base": {"rmse_N", "noise_N", ...}, "segments": [{"test_type", "normal_force_N", "branch", "n",
//    "rmse_N", "bias_N", "systematic", ...}], "candidates": [{"effect", "description", "delta_bic",
//    "delta_aic", "rmse_N", "params": {}, ...}], "verdict": {"missing_effects": [...],
//    "unexplained_segments": [...], "outlier_tests": [test_id...], "text": "..."},
//    "outlier_tests": [{"test_id", "feature", "value", "replicates_median", "robust_z", ...}],
//    "degenerate": ["..."]}
// Envelope segments (branch "envelope_peak") are in "segments" with the curves' segments.
// Extra keys (noise units, runs z, selection steps) follow the required ones.

#include <nlohmann/json.hpp>

#include "bondlab/diagnosis/diagnose.hpp"

namespace bondlab::diagnosis {

[[nodiscard]] nlohmann::json to_json(const Diagnosis& diagnosis);
[[nodiscard]] nlohmann::json to_json(const SegmentStats& segment);

}  // namespace bondlab::diagnosis
