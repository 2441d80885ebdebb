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
// `dem` with the envelope shape of a (calibrated rod) law: R_s0/R_tb, m and n from `rod`, the DEM's
// stiffnesses, μ and R_tb kept (what the paper did between Eq. 1 and Eq. 2). `rod` must be bonded.
// Validates the result (std::invalid_argument).
[[nodiscard]] contactlaw::BondParameters with_envelope_shape(contactlaw::BondParameters dem,
                                                             const contactlaw::BondParameters& rod);
// Sets the OpenMP thread count when config.threads > 0.
void apply_threads(const Config& config);

}  // namespace bondlab::dem
