#pragma once
// Macroscopic results of biaxial tests, computed from their time series alone (so that any
// series, from this process or read back from series.csv, gives the same numbers):
//  * per test: peak q (of the smoothed curve, biaxial_summary.hpp) and ε_a at it, residual q (mean q over the
//  last `residual_window` of axial
//    strain), volumetric extremes, fraction of the bonds broken;
//  * per family of tests at several σ3: the Mohr-Coulomb envelope in s–t space (paper Section 3.3,
//    Fig. 18), s = p = (σ1+σ3)/2, t = q = (σ1−σ3)/2, fitted by least squares on
//        t = a + b·s,   b = sin φ,   a = c·cos φ,
//    with 95 % intervals from the regression (Student t with n−2 degrees of freedom) carried to c
//    and φ by the delta method. Two points give the line through them and no interval.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "bondlab/common/distributions.hpp"
#include "bondlab/dem/biaxial.hpp"

namespace bondlab::dem {

struct SeriesScalars {
  double peak_q = 0, axial_strain_at_peak = 0, p_at_peak = 0;  // [Pa], [-], [Pa]
  double residual_q = 0, residual_p = 0;                       // means over the residual window [Pa]
  double min_volumetric_strain = 0, axial_strain_at_min_volumetric = 0;
  double final_volumetric_strain = 0, final_axial_strain = 0;
  std::int64_t bonds_formed = 0, bonds_broken = 0;  // bonds formed: intact + broken at the first row
  double bonds_broken_fraction = 0;                 // 0 when no bond was formed
};

// Throws std::invalid_argument for an empty series or a non-positive window.
[[nodiscard]] SeriesScalars analyse_series(const std::vector<SeriesRow>& series,
                                           double residual_window = 0.02);

// Quantile of Student's t distribution, the t with P(T <= t) = probability: bondlab's one
// (Boost.Math), named here too for the envelope intervals below.
using distributions::student_t_quantile;

struct EnvelopeFit {
  std::size_t points = 0;
  double a = 0, b = 0;  // t = a + b s  [Pa], [-]
  double se_a = 0, se_b = 0, cov_ab = 0;
  double c = 0, phi_deg = 0;                                        // cohesion [Pa], friction angle [deg]
  double c_low = 0, c_high = 0, phi_low_deg = 0, phi_high_deg = 0;  // 95 %; NaN without interval
  bool has_interval = false;                                        // points >= 3
  bool valid = false;                                               // a line was fitted and |b| < 1
  std::string note;                                                 // why not valid / why no interval
};

// Least squares of t on s. Fewer than two points or all s equal: valid = false, with a note.
[[nodiscard]] EnvelopeFit fit_envelope(const std::vector<double>& s, const std::vector<double>& t);

}  // namespace bondlab::dem
