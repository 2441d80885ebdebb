#include "curve_figures.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

namespace bondlab::specimen::figures {

using svg::format_number;

std::string z_colour(double z) {
  if (std::isfinite(z) && z <= kWithinNoise) return kWithinColour;
  return svg::misfit_colour(z, kWithinNoise, kScaleHigh);
}

double z_of(double z2) { return std::isfinite(z2) && z2 >= 0.0 ? std::sqrt(z2) : std::nan(""); }

std::string swatch(double z) {
  return "<span class=\"swatch\" style=\"background:" + z_colour(z) + "\"></span> " + format_number(z, 3);
}

const SegmentMisfit* find_segment(const Misfit& m, double sigma3, campaign::TriaxialSegment segment) {
  for (const auto& s : m.segments)
    if (s.segment == segment && std::fabs(s.sigma3 - sigma3) <= 1e-9 * std::fabs(sigma3)) return &s;
  return nullptr;
}

std::string curve_plot(const std::vector<campaign::MeasuredCurve>& curves, std::size_t c,
                       const std::vector<ModelCurves>& models, bool volumetric) {
  const auto& m = curves[c];
  svg::Plot plot;
  plot.title = "σ3 = " + format_number(m.sigma3 / 1e3, 4) + " kPa";
  plot.x_label = "axial strain ε_a [%]";
  plot.y_label = volumetric ? "volumetric strain ε_v [%] (dilation > 0)" : "q = (σ1 − σ3)/2 [kPa]";
  plot.css_class = volumetric ? "plot specimen-volumetric" : "plot specimen-q";
  plot.include_zero_y = true;
  const double scale = volumetric ? 100.0 : 1e-3;
  svg::Series measured{"measured", {}, {}, {}, "#000000", svg::Style::points, 2.0, "measured", ""};
  for (std::size_t k = 0; k < m.q.size(); ++k) {
    measured.x.push_back(100 * m.axial_strain[k]);
    measured.y.push_back(scale * (volumetric ? m.volumetric_strain[k] : m.q[k]));
  }
  for (const auto& model : models) {
    if (model.curves == nullptr || c >= model.curves->size()) continue;
    svg::Series s{model.label, {}, {}, {}, model.colour, model.style, 1.8, model.css, model.label};
    const auto y = mean_curve(m, (*model.curves)[c], volumetric);
    for (std::size_t k = 0; k < y.size(); ++k) {
      s.x.push_back(100 * m.axial_strain[k]);
      s.y.push_back(scale * y[k]);
    }
    plot.series.push_back(std::move(s));
  }
  plot.series.push_back(std::move(measured));
  return svg::render(plot);
}

std::string misfit_strip(const campaign::MeasuredCurve& m, double residual_window,
                         const std::vector<ModelCurves>& models, bool volumetric) {
  const auto index = campaign::measured_segments(m, residual_window);
  const double e_max = m.axial_strain.empty() ? 1.0 : std::max(m.axial_strain.back(), 1e-12);
  constexpr double kLeft = 64, kWidth = 366, kRow = 15;
  const auto x_of = [&](double strain) { return kLeft + kWidth * std::clamp(strain / e_max, 0.0, 1.0); };
  const auto rows = static_cast<double>(models.size());
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"misfit-strip\" viewBox=\"0 0 440 "
      << rows * kRow + 18 << "\" font-family=\"sans-serif\" font-size=\"10\" data-sigma3=\"" << m.sigma3
      << "\" data-quantity=\"" << (volumetric ? "volumetric" : "q") << "\">";
  int row = 0;
  for (const auto& model : models) {
    const double y = 2 + row * kRow;
    out << "<text x=\"0\" y=\"" << y + 10 << "\">" << svg::escape(model.row) << "</text>";
    for (const auto s : campaign::kCurveSegments) {
      const auto name = campaign::to_string(s);
      // The segment's extent: from midway to the point before it to midway to the point after it.
      std::optional<std::size_t> first, last;
      for (std::size_t k = 0; k < index.size(); ++k)
        if (index[k] == s) {
          if (!first) first = k;
          last = k;
        }
      if (!first) continue;
      const double lo = *first == 0 ? 0.0 : 0.5 * (m.axial_strain[*first - 1] + m.axial_strain[*first]);
      const double hi = *last + 1 >= m.axial_strain.size()
                            ? m.axial_strain[*last]
                            : 0.5 * (m.axial_strain[*last] + m.axial_strain[*last + 1]);
      const auto* seg = model.misfit != nullptr ? find_segment(*model.misfit, m.sigma3, s) : nullptr;
      const double z = seg ? z_of(volumetric ? seg->z2_volumetric : seg->z2_q) : std::nan("");
      const double x0 = x_of(lo), x1 = std::max(x_of(hi), x0 + 1.0);
      out << "<g class=\"misfit-segment\" data-point=\"" << model.point << "\" data-segment=\"" << name
          << "\" data-z=\"" << format_number(z, 6) << "\"><title>" << svg::escape(model.point) << ", " << name
          << ": z = " << format_number(z, 3) << " σ (" << (seg ? seg->points : 0)
          << " points)</title><rect x=\"" << x0 << "\" y=\"" << y << "\" width=\"" << x1 - x0
          << "\" height=\"" << kRow - 3 << "\" fill=\""
          << (std::isfinite(z) ? z_colour(z) : std::string("#dddddd")) << "\" stroke=\"#ffffff\"/>";
      if (x1 - x0 > 40)
        out << "<text x=\"" << 0.5 * (x0 + x1) << "\" y=\"" << y + 9.5 << "\" text-anchor=\"middle\">"
            << format_number(z, 2) << "</text>";
      out << "</g>";
    }
    ++row;
  }
  const double axis = 2 + rows * kRow + 10;
  out << "<text x=\"" << kLeft << "\" y=\"" << axis << "\">ε_a 0</text><text x=\"" << kLeft + kWidth
      << "\" y=\"" << axis << "\" text-anchor=\"end\">" << format_number(100 * e_max, 3)
      << " %</text><text x=\"" << kLeft + kWidth / 2 << "\" y=\"" << axis << "\" text-anchor=\"middle\">"
      << (volumetric ? "ε_v" : "q") << " misfit per segment, z [σ]</text></svg>";
  return out.str();
}

std::string z_scale_legend() {
  return std::string("<p><span class=\"swatch\" style=\"background:") + kWithinColour +
         "\"></span> z ≤ 1 σ " + svg::misfit_scale(kWithinNoise, kScaleHigh) + "</p>";
}

}  // namespace bondlab::specimen::figures
