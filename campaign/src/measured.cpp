#include "bondlab/campaign/measured.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <optional>

#include "bondlab/common/csv_table.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"

namespace bondlab::campaign {
namespace {

// Column index (in the header) and SI scale of a quantity column named NAME_UNIT (pressure) or
// NAME (strain).
std::optional<std::pair<std::size_t, double>> find_column(const std::vector<csv::HeaderCell>& header,
                                                          const std::string& name, bool pressure) {
  for (std::size_t k = 0; k < header.size(); ++k) {
    const auto& h = header[k].name;
    if (!pressure && h == name) return std::pair{k, 1.0};
    if (pressure && h.size() > name.size() + 1 && h.rfind(name + "_", 0) == 0) {
      if (const auto scale = units::scale_to_si(h.substr(name.size() + 1), units::Dimension::pressure))
        return std::pair{k, *scale};
    }
  }
  return std::nullopt;
}

// Beyond any soil or rock test: a value above it was written in another unit than its column says.
constexpr double kMaxStress = 1e9;  // [Pa]

// A column NAME_UNIT whose unit is not a pressure: named, instead of "missing column".
void refuse_unknown_unit(const csv::Table& table, const std::string& name) {
  for (const auto& h : table.header()) {
    if (h.name.rfind(name + "_", 0) == 0) {
      throw InputError({table.source(), table.header_line(), h.column},
                       "column " + h.name + ": unknown pressure unit '" + h.name.substr(name.size() + 1) +
                           "' (expected " + name + "_Pa, " + name + "_kPa or " + name + "_MPa)");
    }
  }
}

double interpolate(const std::vector<dem::SeriesRow>& series, double strain, double dem::SeriesRow::*field) {
  const auto after = std::lower_bound(series.begin(), series.end(), strain,
                                      [](const dem::SeriesRow& r, double e) { return r.axial_strain < e; });
  if (after == series.begin()) return (*after).*field;
  if (after == series.end()) return series.back().*field;
  const auto before = after - 1;
  const double span = after->axial_strain - before->axial_strain;
  const double w = span > 0.0 ? (strain - before->axial_strain) / span : 1.0;
  return (1.0 - w) * ((*before).*field) + w * ((*after).*field);
}

}  // namespace

namespace {

std::vector<MeasuredCurve> curves_of(csv::Table& table) {
  if (!table.has_header()) throw InputError({table.source(), 1, 1}, "empty file: expected a header row");
  const auto& header = table.header();
  // Selected in this order: sigma3, axial strain, q, volumetric strain.
  const std::optional<std::pair<std::size_t, double>> found[] = {
      find_column(header, "sigma3", true), find_column(header, "axial_strain", false),
      find_column(header, "q", true), find_column(header, "volumetric_strain", false)};
  const char* expected[] = {"sigma3_Pa (or _kPa, _MPa)", "axial_strain", "q_Pa (or _kPa, _MPa)",
                            "volumetric_strain"};
  std::vector<csv::Column> columns;
  for (std::size_t k = 0; k < 4; ++k) {
    if (!found[k] && (k == 0 || k == 2)) refuse_unknown_unit(table, k == 0 ? "sigma3" : "q");
    if (!found[k]) throw InputError(table.header_end(), std::string("missing column ") + expected[k]);
    columns.push_back({header[found[k]->first].name, false});
  }
  table.select(columns);
  enum : std::size_t { sigma3, strain, q, volumetric };
  std::map<double, MeasuredCurve> curves;
  std::vector<double> order;
  csv::Row row;
  while (table.next(row)) {
    const auto value = [&](std::size_t k) {
      const auto number = row.number(k);
      if (!number || !std::isfinite(*number))
        row.fail(k, columns[k].name + ": expected a finite number, got '" + std::string(row[k]) + "'");
      return *number * found[k]->second;
    };
    // Physical ranges: stresses within 1 GPa, strains as fractions (a percentage is refused).
    const auto stress = [&](std::size_t k) {
      const double v = value(k);
      if (std::fabs(v) > kMaxStress)
        row.fail(k, columns[k].name + ": " + std::string(row[k]) +
                        " is beyond 1 GPa; is the unit in the column name the file's?");
      return v;
    };
    const auto fraction = [&](std::size_t k, double low) {
      const double v = value(k);
      if (!(v >= low && v < 1.0) || v == -1.0)
        row.fail(
            k, columns[k].name + ": " + std::string(row[k]) + " is not a strain " +
                   (low == 0.0 ? "in [0, 1)" : "in (-1, 1)") +
                   (std::fabs(v) >= 1.0 ? " (a percentage? give 0.05 for 5 %)" : " (compression positive)"));
      return v;
    };
    const double s3 = stress(sigma3);
    if (!(s3 > 0.0)) row.fail(sigma3, "sigma3 must be positive");
    auto& curve = curves[s3];
    if (curve.axial_strain.empty()) order.push_back(s3);
    curve.sigma3 = s3;
    const double e = fraction(strain, 0.0);
    if (!curve.axial_strain.empty() && e < curve.axial_strain.back())
      row.fail(strain, "axial_strain runs backwards within the curve at this sigma3");
    curve.axial_strain.push_back(e);
    curve.q.push_back(stress(q));
    curve.volumetric_strain.push_back(fraction(volumetric, -1.0));
  }
  if (curves.empty()) throw InputError({table.source(), table.header_line() + 1, 1}, "no rows");
  std::vector<MeasuredCurve> out;
  for (const double s3 : order) out.push_back(curves[s3]);
  return out;
}

}  // namespace

std::vector<MeasuredCurve> read_measured(const std::filesystem::path& file) {
  auto table = csv::Table::read_file(file);
  return curves_of(table);
}

std::vector<MeasuredCurve> parse_measured(std::string text, const std::string& source) {
  csv::Table table(std::move(text), source);
  return curves_of(table);
}

std::string_view to_string(TriaxialSegment segment) {
  switch (segment) {
    case TriaxialSegment::pre_peak: return "pre_peak";
    case TriaxialSegment::peak: return "peak";
    case TriaxialSegment::softening: return "softening";
    case TriaxialSegment::residual: return "residual";
    case TriaxialSegment::all: return "all";
  }
  return "unknown";
}

std::optional<TriaxialSegment> parse_triaxial_segment(std::string_view name) {
  for (const auto segment : {TriaxialSegment::pre_peak, TriaxialSegment::peak, TriaxialSegment::softening,
                             TriaxialSegment::residual, TriaxialSegment::all})
    if (to_string(segment) == name) return segment;
  return std::nullopt;
}

std::vector<TriaxialSegment> measured_segments(const MeasuredCurve& measured, double residual_window) {
  using S = TriaxialSegment;
  std::vector<TriaxialSegment> out;
  if (measured.q.empty()) return out;
  const auto peak = std::max_element(measured.q.begin(), measured.q.end()) - measured.q.begin();
  const double e_peak = measured.axial_strain[static_cast<std::size_t>(peak)];
  const double e_end = measured.axial_strain.back();
  for (const double e : measured.axial_strain) {
    out.push_back(e <= 0.8 * e_peak             ? S::pre_peak
                  : e <= 1.2 * e_peak           ? S::peak
                  : e < e_end - residual_window ? S::softening
                                                : S::residual);
  }
  return out;
}

double series_at(const std::vector<dem::SeriesRow>& series, double axial_strain, bool volumetric) {
  return interpolate(series, axial_strain,
                     volumetric ? &dem::SeriesRow::volumetric_strain : &dem::SeriesRow::q);
}

double series_reach(const std::vector<dem::SeriesRow>& series) {
  if (series.empty()) return -std::numeric_limits<double>::infinity();
  const double first = series.front().axial_strain, last = series.back().axial_strain;
  const double mean_interval =
      series.size() > 1 ? std::max(0.0, (last - first) / static_cast<double>(series.size() - 1)) : 0.0;
  return last + 1e-9 * std::fabs(last) + 1e-12 + 0.01 * mean_interval;
}

std::vector<SegmentError> compare_with_measured(const MeasuredCurve& measured,
                                                const std::vector<dem::SeriesRow>& series,
                                                double residual_window) {
  std::vector<SegmentError> out;
  for (const auto segment : kCurveSegments) out.push_back({segment, 0, 0.0, 0.0});
  out.push_back({TriaxialSegment::all, 0, 0.0, 0.0});
  if (series.empty() || measured.q.empty()) return out;
  const auto segments = measured_segments(measured, residual_window);
  const double reach = series_reach(series);
  for (std::size_t k = 0; k < measured.q.size(); ++k) {
    const double e = measured.axial_strain[k];
    if (e > reach) continue;                                     // beyond the simulation
    const auto segment = static_cast<std::size_t>(segments[k]);  // out is in the enum's order
    const double dq = interpolate(series, e, &dem::SeriesRow::q) - measured.q[k];
    const double dv =
        interpolate(series, e, &dem::SeriesRow::volumetric_strain) - measured.volumetric_strain[k];
    for (const std::size_t s : {segment, std::size_t{4}}) {
      out[s].points += 1;
      out[s].rmse_q += dq * dq;
      out[s].rmse_volumetric_strain += dv * dv;
    }
  }
  for (auto& s : out) {
    if (s.points == 0) {
      s.rmse_q = s.rmse_volumetric_strain = std::numeric_limits<double>::quiet_NaN();
      continue;
    }
    s.rmse_q = std::sqrt(s.rmse_q / static_cast<double>(s.points));
    s.rmse_volumetric_strain = std::sqrt(s.rmse_volumetric_strain / static_cast<double>(s.points));
  }
  return out;
}

}  // namespace bondlab::campaign
