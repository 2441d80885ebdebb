#include "bondlab/campaign/measured.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <optional>

#include "bondlab/common/input_error.hpp"
#include "bondlab/common/units.hpp"

namespace bondlab::campaign {
namespace {

struct Field {
  std::string text;
  std::size_t column = 1;  // 1-based character column
};

std::vector<Field> split(const std::string& line) {
  std::vector<Field> fields;
  std::size_t start = 0;
  while (true) {
    const auto comma = line.find(',', start);
    std::string text = line.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
    const auto first = text.find_first_not_of(" \t\r");
    const auto last = text.find_last_not_of(" \t\r");
    fields.push_back({first == std::string::npos ? "" : text.substr(first, last - first + 1), start + 1});
    if (comma == std::string::npos) return fields;
    start = comma + 1;
  }
}

// Column index and SI scale of a quantity column named NAME_UNIT (pressure) or NAME (strain).
std::optional<std::pair<std::size_t, double>> find_column(const std::vector<Field>& header,
                                                          const std::string& name, bool pressure) {
  for (std::size_t k = 0; k < header.size(); ++k) {
    const auto& h = header[k].text;
    if (!pressure && h == name) return std::pair{k, 1.0};
    if (pressure && h.size() > name.size() + 1 && h.rfind(name + "_", 0) == 0) {
      if (const auto scale = units::scale_to_si(h.substr(name.size() + 1), units::Dimension::pressure))
        return std::pair{k, *scale};
    }
  }
  return std::nullopt;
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

std::vector<MeasuredCurve> read_measured(const std::filesystem::path& csv) {
  const std::string file = csv.string();
  std::ifstream in(csv);
  if (!in) throw InputError({file, 0, 0}, "cannot open the measured curves");
  std::string line;
  if (!std::getline(in, line)) throw InputError({file, 1, 1}, "empty file: expected a header row");
  const auto header = split(line);
  const auto sigma3 = find_column(header, "sigma3", true);
  const auto strain = find_column(header, "axial_strain", false);
  const auto q = find_column(header, "q", true);
  const auto volumetric = find_column(header, "volumetric_strain", false);
  for (const auto& [found, name] :
       {std::pair{sigma3.has_value(), "sigma3_Pa (or _kPa, _MPa)"},
        std::pair{strain.has_value(), "axial_strain"}, std::pair{q.has_value(), "q_Pa (or _kPa, _MPa)"},
        std::pair{volumetric.has_value(), "volumetric_strain"}}) {
    if (!found) throw InputError({file, 1, 1}, std::string("missing column ") + name);
  }
  std::map<double, MeasuredCurve> curves;
  std::vector<double> order;
  std::size_t line_number = 1;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    const auto fields = split(line);
    const auto value = [&](const std::pair<std::size_t, double>& c) {
      if (c.first >= fields.size())
        throw InputError({file, line_number, line.size() + 1}, "missing cell for " + header[c.first].text);
      const auto number = units::parse_number(fields[c.first].text);
      if (!number || !std::isfinite(*number))
        throw InputError(
            {file, line_number, fields[c.first].column},
            header[c.first].text + ": expected a finite number, got '" + fields[c.first].text + "'");
      return *number * c.second;
    };
    const double s3 = value(*sigma3);
    if (!(s3 > 0.0))
      throw InputError({file, line_number, fields[sigma3->first].column}, "sigma3 must be positive");
    auto& curve = curves[s3];
    if (curve.axial_strain.empty()) order.push_back(s3);
    curve.sigma3 = s3;
    const double e = value(*strain);
    if (!curve.axial_strain.empty() && e < curve.axial_strain.back())
      throw InputError({file, line_number, fields[strain->first].column},
                       "axial_strain runs backwards within the curve at this sigma3");
    curve.axial_strain.push_back(e);
    curve.q.push_back(value(*q));
    curve.volumetric_strain.push_back(value(*volumetric));
  }
  if (curves.empty()) throw InputError({file, 2, 1}, "no rows");
  std::vector<MeasuredCurve> out;
  for (const double s3 : order) out.push_back(curves[s3]);
  return out;
}

std::vector<SegmentError> compare_with_measured(const MeasuredCurve& measured,
                                                const std::vector<dem::SeriesRow>& series,
                                                double residual_window) {
  const std::vector<std::string> names{"pre_peak", "peak", "softening", "residual", "all"};
  std::vector<SegmentError> out;
  for (const auto& n : names) out.push_back({n, 0, 0.0, 0.0});
  if (series.empty() || measured.q.empty()) return out;
  const auto peak = std::max_element(measured.q.begin(), measured.q.end()) - measured.q.begin();
  const double e_peak = measured.axial_strain[static_cast<std::size_t>(peak)];
  const double e_end = measured.axial_strain.back();
  const double e_max = series.back().axial_strain;
  for (std::size_t k = 0; k < measured.q.size(); ++k) {
    const double e = measured.axial_strain[k];
    if (e > e_max * (1.0 + 1e-9) + 1e-12) continue;  // beyond the simulation (allowing for rounding)
    const std::size_t segment = e <= 0.8 * e_peak             ? 0
                                : e <= 1.2 * e_peak           ? 1
                                : e < e_end - residual_window ? 2
                                                              : 3;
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
