#include "bondlab/common/svg_plot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <limits>
#include <sstream>

namespace bondlab::svg {
namespace {

// Margins of the plotting area inside the SVG [px]: room for tick labels and axis titles.
constexpr double kLeft = 62, kRight = 12, kTop = 26, kBottom = 42;

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  // A range of zero width (one point, a constant) is widened so that the axis has a scale.
  void settle() {
    if (!std::isfinite(lo)) lo = 0.0, hi = 1.0;
    if (hi - lo <= 1e-12 * std::max(std::fabs(lo), std::fabs(hi))) {
      const double half = lo == 0.0 ? 1.0 : 0.05 * std::fabs(lo);
      lo -= half;
      hi += half;
    }
  }
};

std::string px(double v) { return fmt::format("{:.1f}", v); }

struct Frame {
  double x0, x1, y0, y1;  // data range
  double left, right, top, bottom;
  [[nodiscard]] double sx(double x) const { return left + (x - x0) / (x1 - x0) * (right - left); }
  [[nodiscard]] double sy(double y) const { return bottom - (y - y0) / (y1 - y0) * (bottom - top); }
};

// Polylines of the finite points; a non-finite point ends one and starts the next.
std::vector<std::string> polylines(const Frame& f, const std::vector<double>& x,
                                   const std::vector<double>& y) {
  std::vector<std::string> out;
  std::string current;
  for (std::size_t i = 0; i < std::min(x.size(), y.size()); ++i) {
    if (!std::isfinite(x[i]) || !std::isfinite(y[i])) {
      if (!current.empty()) out.push_back(std::move(current));
      current.clear();
      continue;
    }
    current += (current.empty() ? "" : " ") + px(f.sx(x[i])) + "," + px(f.sy(y[i]));
  }
  if (!current.empty()) out.push_back(std::move(current));
  return out;
}

std::string draw_series(const Frame& f, const Series& s) {
  std::ostringstream out;
  out << "<g class=\"series " << escape(s.css_class) << "\">";
  if (!s.tooltip.empty()) out << "<title>" << escape(s.tooltip) << "</title>";
  switch (s.style) {
    case Style::points:
      for (std::size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
        out << "<circle cx=\"" << px(f.sx(s.x[i])) << "\" cy=\"" << px(f.sy(s.y[i])) << "\" r=\""
            << px(s.size) << "\" fill=\"" << escape(s.colour) << "\"/>";
      }
      break;
    case Style::band: {
      std::string points;
      for (std::size_t i = 0; i < s.x.size() && i < s.y.size(); ++i)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y[i]))
          points += px(f.sx(s.x[i])) + "," + px(f.sy(s.y[i])) + " ";
      for (std::size_t i = std::min(s.x.size(), s.y_low.size()); i-- > 0;)
        if (std::isfinite(s.x[i]) && std::isfinite(s.y_low[i]))
          points += px(f.sx(s.x[i])) + "," + px(f.sy(s.y_low[i])) + " ";
      out << "<polygon points=\"" << points << "\" fill=\"" << escape(s.colour)
          << "\" fill-opacity=\"0.22\" stroke=\"none\"/>";
      break;
    }
    case Style::line:
    case Style::dashed:
      for (const auto& line : polylines(f, s.x, s.y)) {
        out << "<polyline points=\"" << line << "\" fill=\"none\" stroke=\"" << escape(s.colour)
            << "\" stroke-width=\"" << px(s.size) << "\" stroke-linejoin=\"round\""
            << (s.style == Style::dashed ? " stroke-dasharray=\"6 4\"" : "") << "/>";
      }
      break;
  }
  out << "</g>";
  return out.str();
}

std::string draw_axes(const Frame& f, const Plot& plot) {
  std::ostringstream out;
  out << "<g class=\"axes\" font-size=\"11\" fill=\"#333\">";
  for (const double t : nice_ticks(f.x0, f.x1)) {
    out << "<line x1=\"" << px(f.sx(t)) << "\" x2=\"" << px(f.sx(t)) << "\" y1=\"" << px(f.top) << "\" y2=\""
        << px(f.bottom) << "\" stroke=\"#e4e4e4\"/><text x=\"" << px(f.sx(t)) << "\" y=\""
        << px(f.bottom + 14) << "\" text-anchor=\"middle\">" << format_number(t, 6) << "</text>";
  }
  for (const double t : nice_ticks(f.y0, f.y1)) {
    out << "<line x1=\"" << px(f.left) << "\" x2=\"" << px(f.right) << "\" y1=\"" << px(f.sy(t)) << "\" y2=\""
        << px(f.sy(t)) << "\" stroke=\"#e4e4e4\"/><text x=\"" << px(f.left - 5) << "\" y=\""
        << px(f.sy(t) + 4) << "\" text-anchor=\"end\">" << format_number(t, 6) << "</text>";
  }
  if (f.y0 < 0.0 && f.y1 > 0.0)
    out << "<line x1=\"" << px(f.left) << "\" x2=\"" << px(f.right) << "\" y1=\"" << px(f.sy(0)) << "\" y2=\""
        << px(f.sy(0)) << "\" stroke=\"#999\"/>";
  out << "<rect x=\"" << px(f.left) << "\" y=\"" << px(f.top) << "\" width=\"" << px(f.right - f.left)
      << "\" height=\"" << px(f.bottom - f.top) << "\" fill=\"none\" stroke=\"#555\"/>";
  out << "<text x=\"" << px((f.left + f.right) / 2) << "\" y=\"" << px(plot.height - 6.0)
      << "\" text-anchor=\"middle\">" << escape(plot.x_label) << "</text>";
  out << "<text transform=\"translate(13," << px((f.top + f.bottom) / 2)
      << ") rotate(-90)\" text-anchor=\"middle\">" << escape(plot.y_label) << "</text>";
  out << "<text class=\"plot-title\" x=\"" << px((f.left + f.right) / 2)
      << "\" y=\"16\" text-anchor=\"middle\" font-size=\"12\" font-weight=\"bold\">" << escape(plot.title)
      << "</text></g>";
  return out.str();
}

std::string draw_legend(const Frame& f, const Plot& plot) {
  std::ostringstream out;
  double y = f.top + 12;
  out << "<g class=\"legend\" font-size=\"10\">";
  for (const auto& s : plot.series) {
    if (s.label.empty()) continue;
    const double x = f.left + 8;
    if (s.style == Style::points)
      out << "<circle cx=\"" << px(x + 8) << "\" cy=\"" << px(y - 3) << "\" r=\"3\" fill=\""
          << escape(s.colour) << "\"/>";
    else
      out << "<line x1=\"" << px(x) << "\" x2=\"" << px(x + 16) << "\" y1=\"" << px(y - 3) << "\" y2=\""
          << px(y - 3) << "\" stroke=\"" << escape(s.colour) << "\" stroke-width=\""
          << (s.style == Style::band ? "6\" stroke-opacity=\"0.3" : "2")
          << (s.style == Style::dashed ? "\" stroke-dasharray=\"5 3" : "") << "\"/>";
    out << "<text x=\"" << px(x + 21) << "\" y=\"" << px(y) << "\">" << escape(s.label) << "</text>";
    y += 13;
  }
  out << "</g>";
  return out.str();
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi)) return {};
  const double raw = (hi - lo) / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double t = std::ceil(lo / step - 1e-9) * step; t <= hi + 1e-9 * step; t += step)
    ticks.push_back(std::fabs(t) < 1e-12 * step ? 0.0 : t);
  return ticks;
}

std::string render(const Plot& plot) {
  Range x, y;
  for (const auto& s : plot.series) {
    for (const double v : s.x) x.add(v);
    for (const double v : s.y) y.add(v);
    for (const double v : s.y_low) y.add(v);
  }
  if (plot.include_zero_y) y.add(0.0);
  x.settle();
  y.settle();
  // A little headroom above and below the data, none beyond a fixed limit.
  const double pad = 0.04 * (y.hi - y.lo);
  Frame f{plot.x_min.value_or(x.lo),
          plot.x_max.value_or(x.hi),
          plot.y_min.value_or(y.lo - pad),
          plot.y_max.value_or(y.hi + pad),
          kLeft,
          plot.width - kRight,
          kTop,
          plot.height - kBottom};
  if (!(f.x1 > f.x0)) f.x1 = f.x0 + 1.0;
  if (!(f.y1 > f.y0)) f.y1 = f.y0 + 1.0;
  std::ostringstream out;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"" << escape(plot.css_class) << "\"";
  if (!plot.id.empty()) out << " id=\"" << escape(plot.id) << "\"";
  out << " viewBox=\"0 0 " << plot.width << " " << plot.height << "\" role=\"img\" aria-label=\""
      << escape(plot.title) << "\" font-family=\"sans-serif\">";
  out << draw_axes(f, plot);
  // Clipped to the frame: fixed ranges may cut a series.
  static std::atomic<long> clip_count{0};  // ids unique within a page
  const std::string clip = "clip" + std::to_string(++clip_count);
  out << "<clipPath id=\"" << clip << "\"><rect x=\"" << px(f.left) << "\" y=\"" << px(f.top) << "\" width=\""
      << px(f.right - f.left) << "\" height=\"" << px(f.bottom - f.top)
      << "\"/></clipPath><g clip-path=\"url(#" << clip << ")\">";
  for (const auto& s : plot.series) out << draw_series(f, s);
  out << "</g>" << draw_legend(f, plot) << "</svg>";
  return out.str();
}

std::string misfit_colour(double rmse_in_noise, double low, double high) {
  // Yellow (#fdd835) → orange (#fb8c00) → dark red (#b71c1c), in log(σ) between low and high.
  static constexpr std::array<std::array<double, 3>, 3> stops{{{253, 216, 53}, {251, 140, 0}, {183, 28, 28}}};
  const double v = std::isfinite(rmse_in_noise) ? std::max(rmse_in_noise, low) : high;
  const double w = std::clamp(std::log(v / low) / std::log(high / low), 0.0, 1.0);
  const double at = 2.0 * w;
  const auto k = static_cast<std::size_t>(std::min(at, 1.0 + 1e-12));
  const double frac = at - static_cast<double>(k);
  std::array<int, 3> rgb{};
  for (std::size_t c = 0; c < 3; ++c)
    rgb[c] = static_cast<int>(
        std::lround(stops[k][c] + frac * (stops[std::min<std::size_t>(k + 1, 2)][c] - stops[k][c])));
  return fmt::format("#{:02x}{:02x}{:02x}", rgb[0], rgb[1], rgb[2]);
}

std::string misfit_scale(double low, double high) {
  std::ostringstream out;
  constexpr int kSteps = 24;
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"misfit-scale\" viewBox=\"0 0 300 34\" "
         "font-family=\"sans-serif\" font-size=\"10\">";
  for (int i = 0; i < kSteps; ++i) {
    const double v = low * std::pow(high / low, (i + 0.5) / kSteps);
    out << "<rect x=\"" << 10 + i * 10 << "\" y=\"2\" width=\"10\" height=\"12\" fill=\""
        << misfit_colour(v, low, high) << "\"/>";
  }
  for (const double label : {low, std::sqrt(low * high), high}) {
    const double x = 10 + 240 * std::log(label / low) / std::log(high / low);
    out << "<text x=\"" << px(x) << "\" y=\"27\" text-anchor=\"middle\">" << format_number(label, 2)
        << (label == high ? " σ and more" : " σ") << "</text>";
  }
  out << "</svg>";
  return out.str();
}

std::string format_number(double value, int significant) {
  if (!std::isfinite(value)) return "–";
  return fmt::format("{:.{}g}", value, significant);
}

std::string escape(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (const char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string palette(std::size_t index) {
  static constexpr std::array<const char*, 10> kTab10{"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                                      "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  return kTab10[index % kTab10.size()];
}

}  // namespace bondlab::svg
