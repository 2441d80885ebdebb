#pragma once
// The misfit's segments as JSON, one object per σ3 and segment (private to bondlab::specimen): the
// generations' evaluations.json and report.json write them alike.
#include <nlohmann/json.hpp>

#include "bondlab/specimen/misfit.hpp"

namespace bondlab::specimen {

inline nlohmann::json segments_json(const Misfit& m) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& s : m.segments)
    out.push_back({{"sigma3_Pa", s.sigma3},
                   {"segment", campaign::to_string(s.segment)},
                   {"points", s.points},
                   {"rmse_q_Pa", s.rmse_q},
                   {"rmse_volumetric_strain", s.rmse_volumetric},
                   {"z2_q", s.z2_q},
                   {"z2_volumetric_strain", s.z2_volumetric}});
  return out;
}

}  // namespace bondlab::specimen
