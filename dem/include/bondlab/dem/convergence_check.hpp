#pragma once
// A biaxial test's own convergence check: the same test run again from the same sample with one
// numerical setting halved (the loading rate, the damping or the time step), and the change of
// the figures a result is judged by (peak q, residual q, maximum dilation) against stated
// tolerances. A physical result counts only when halving these leaves it unchanged; this makes
// that check part of any run, on the user's own law and sample, not only of the study in
// scripts/dem_convergence.py.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/dem/biaxial_summary.hpp"
#include "bondlab/dem/config.hpp"

namespace bondlab::dem {

// The tolerances of the quasi-static criterion (docs/dem.md, "Convergence study"): a halving may
// move peak and residual q by less than this fraction...
inline constexpr double kConvergenceToleranceQ = 0.03;
// ...and the maximum dilation by less than this much volumetric strain.
inline constexpr double kConvergenceToleranceDilation = 1.0e-3;

enum class Halving {
  rate,       // biaxial.strain_rate, or biaxial.inertial_number when the rate follows from it
  damping,    // dem.local_damping and dem.contact_damping together: all the numerical damping
  time_step,  // dem.time_step, or dem.time_step_safety: no physics; the scatter between two runs
};

[[nodiscard]] std::string_view halving_name(Halving h);  // "rate", "damping", "time_step"
[[nodiscard]] std::optional<Halving> parse_halving(std::string_view name);

// The configuration with the halving applied, and the settings it changed ("key=value", ...).
struct HalvedConfig {
  Config config;
  std::vector<std::string> settings;
};
[[nodiscard]] HalvedConfig halved(const Config& config, Halving h);

// One halving's figures against the test's own.
struct ConvergenceChange {
  Halving halving{};
  std::vector<std::string> settings;
  BiaxialSummary figures;
  double peak_q_change = 0;        // relative: figures.peak_q / base.peak_q - 1
  double residual_q_change = 0;    // relative
  double max_dilation_change = 0;  // absolute, strain
  bool within_tolerance = false;
};
[[nodiscard]] ConvergenceChange compare(const BiaxialSummary& base, const BiaxialSummary& halved_run,
                                        Halving h, std::vector<std::string> settings);

// Sentences naming each figure beyond its tolerance (empty when within).
[[nodiscard]] std::vector<std::string> convergence_violations(const ConvergenceChange& change);

}  // namespace bondlab::dem
