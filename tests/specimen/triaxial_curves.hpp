#pragma once
// For the specimen tests: a measured-like triaxial curve, a simulated series offset from it, and how
// often a page holds a piece of markup.

#include <cstddef>
#include <string>
#include <vector>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/dem/biaxial.hpp"

namespace bondlab::testing {

// A measured curve with a peak at 2 % (q in Pa): every segment (pre-peak, peak, softening, residual).
inline campaign::MeasuredCurve measured_curve(double sigma3) {
  campaign::MeasuredCurve c;
  c.sigma3 = sigma3;
  for (int k = 1; k <= 50; ++k) {
    const double e = 0.001 * k;
    c.axial_strain.push_back(e);
    c.q.push_back(sigma3 * (e < 0.02 ? e / 0.02 : 1.0 - 5.0 * (e - 0.02)));
    c.volumetric_strain.push_back(0.3 * e - 0.002);
  }
  return c;
}

// The curve as a simulated series, offset by dq in q and dv in ε_v.
inline std::vector<dem::SeriesRow> series_of(const campaign::MeasuredCurve& c, double dq, double dv) {
  std::vector<dem::SeriesRow> s(c.q.size() + 1);
  for (std::size_t k = 0; k < c.q.size(); ++k) {
    s[k + 1].axial_strain = c.axial_strain[k];
    s[k + 1].q = c.q[k] + dq;
    s[k + 1].volumetric_strain = c.volumetric_strain[k] + dv;
  }
  s[0].q = s[1].q;  // at zero strain, as the first record
  s[0].volumetric_strain = s[1].volumetric_strain;
  return s;
}

// How often `what` occurs in `text` (non-overlapping).
inline std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

}  // namespace bondlab::testing
