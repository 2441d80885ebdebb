#pragma once
// Laboratory curves for `bondlab campaign --measured FILE.csv`: columns sigma3_Pa (or _kPa, _MPa),
// axial_strain, q_Pa (or _kPa, _MPa), volumetric_strain (dilation > 0, as bondlab's series); one
// curve per sigma3 value, rows in loading order. Each run at a measured sigma3 is compared with
// the curve at the measured axial strains (the simulation interpolated linearly), by segment of
// the measured curve, with ε_p its peak's axial strain and ε_end its last:
//   pre_peak  ε_a <= 0.8 ε_p;  peak  0.8 ε_p < ε_a <= 1.2 ε_p;
//   softening 1.2 ε_p < ε_a < ε_end − w;  residual  ε_a >= ε_end − w  (w: the residual window),
// the first matching segment counting; measured points beyond the simulated strain are left out.

#include <array>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "bondlab/dem/biaxial.hpp"

namespace bondlab::campaign {

struct MeasuredCurve {
  double sigma3 = 0.0;  // [Pa]
  std::vector<double> axial_strain, q, volumetric_strain;
};

// InputError (file:line:column) for a missing column (or one with an unknown unit), a non-numeric
// or non-finite cell, an empty file, sigma3 <= 0, a stress beyond 1 GPa, an axial strain outside
// [0, 1) or a volumetric strain outside (-1, 1) (strains are fractions), and an axial strain that
// runs backwards within a curve.
[[nodiscard]] std::vector<MeasuredCurve> read_measured(const std::filesystem::path& csv);
// The same on text in memory (`source` names it in errors).
[[nodiscard]] std::vector<MeasuredCurve> parse_measured(std::string text, const std::string& source);

// The segments of a measured curve by the rule above, in order, and `all`: the whole curve.
enum class TriaxialSegment : std::uint8_t { pre_peak, peak, softening, residual, all };
inline constexpr std::array<TriaxialSegment, 4> kCurveSegments{
    TriaxialSegment::pre_peak, TriaxialSegment::peak, TriaxialSegment::softening, TriaxialSegment::residual};
[[nodiscard]] std::string_view to_string(TriaxialSegment segment);
[[nodiscard]] std::optional<TriaxialSegment> parse_triaxial_segment(std::string_view name);

struct SegmentError {
  TriaxialSegment segment = TriaxialSegment::all;
  std::size_t points = 0;
  double rmse_q = 0.0, rmse_volumetric_strain = 0.0;  // [Pa], [-]
};

// Each measured point's segment by the rule above.
[[nodiscard]] std::vector<TriaxialSegment> measured_segments(const MeasuredCurve& measured,
                                                             double residual_window);

// q or ε_v of a simulated series at an axial strain (linear interpolation between its records;
// the end values beyond them).
[[nodiscard]] double series_at(const std::vector<dem::SeriesRow>& series, double axial_strain,
                               bool volumetric);

// The largest axial strain at which a series is read without going past its end: its last record
// plus a hundredth of its mean record interval (and its rounding). Runs of one protocol stop at the
// first step past their end strain, so they end some steps apart (at 800 discs to 10 %, 1e-7
// apart against records every 5e-4): a measured point at the end of another such run is read at
// this one's last record, not dropped. −∞ for an empty series.
[[nodiscard]] double series_reach(const std::vector<dem::SeriesRow>& series);

[[nodiscard]] std::vector<SegmentError> compare_with_measured(const MeasuredCurve& measured,
                                                              const std::vector<dem::SeriesRow>& series,
                                                              double residual_window);

}  // namespace bondlab::campaign
