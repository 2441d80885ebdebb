#pragma once
// From a Config to the engine's settings and to the frictional (unbonded) law used before bonding.

#include "bondlab/contactlaw/parameters.hpp"
#include "bondlab/dem/config.hpp"
#include "bondlab/dem/engine.hpp"

namespace bondlab::dem {

[[nodiscard]] EngineSettings engine_settings(const Config& config);
// Table 1 stiffnesses and μ from the config, no bond (R_tb = 0): the preparation's contacts.
[[nodiscard]] contactlaw::BondParameters frictional_parameters(const Config& config);
// The law of a test: Table 1 stiffnesses with the Eq. 2 envelope and the given R_tb.
[[nodiscard]] contactlaw::BondParameters dem_parameters(const Config& config, double R_tb);
// Sets the OpenMP thread count when config.threads > 0.
void apply_threads(const Config& config);

}  // namespace bondlab::dem
