#pragma once
// `bondlab synth --kind triaxial`: measured-like triaxial curves (the `campaign --measured` format)
// from one specimen that no fit uses: its own sample seed (refused when it is one of C.toml's
// replicate seeds), C.toml's preparation and run settings, hidden parameter values (--set KEY=VALUE,
// the keys a calibration can free) and a hidden effect (--effect), with optional measurement noise.
// The specimen's campaign stays beside the CSV (OUT's name + ".campaign/"), and OUT's name +
// ".truth.json" records what was hidden, for checking a fit afterwards.

#include <cstdint>
#include <filesystem>
#include <iosfwd>
#include <map>
#include <string>
#include <vector>

#include "bondlab/campaign/campaign.hpp"

namespace bondlab::specimen {

struct SyntheticTriaxialOptions {
  std::filesystem::path campaign;                                // C.toml
  std::filesystem::path out;                                     // the CSV
  std::vector<double> sigma3;                                    // [Pa]; empty: C.toml's sigma3 axis
  std::vector<std::string> set;                                  // hidden values, KEY=VALUE
  std::map<std::string, std::map<std::string, double>> effects;  // hidden effects
  std::uint64_t seed = 101;                                      // the specimen's sample seed
  std::size_t points = 60;                                       // per curve, evenly spaced in axial strain
  double noise_q = 0.0;                                          // [Pa], standard deviation
  double noise_volumetric = 0.0;                                 // [−]
  campaign::CampaignOptions runs;                                // jobs, progress
};

// InputError for bad input; std::runtime_error when the specimen's run fails.
void synthesise_triaxial(const SyntheticTriaxialOptions& options, std::ostream& report);

}  // namespace bondlab::specimen
