#pragma once
// Plots as inline SVG, for the self-contained HTML reports (html_report.hpp): x–y charts of lines,
// dashed lines and points on linear axes with "nice" ticks, a legend, and a colour scale for misfits
// in units of the measurement noise. No fonts, images or scripts are referenced: the SVG renders
// the same offline, in any browser, and on paper.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace bondlab::svg {

enum class Style { line, dashed, points, band };

// One data series. `band`: the area between y_low and y (same x), drawn translucent.
struct Series {
  std::string label;  // legend text (empty: not in the legend)
  std::vector<double> x, y;
  std::vector<double> y_low;  // band only
  std::string colour = "#1f77b4";
  Style style = Style::line;
  double size = 1.6;      // line width or point radius [px]
  std::string css_class;  // class of the SVG element, for styling and for tests
  std::string tooltip;    // shown on hover (SVG <title>)
};

struct Plot {
  std::string title, x_label, y_label;
  std::vector<Series> series;
  int width = 440, height = 300;  // [px] (the SVG scales with the page; this sets its aspect)
  std::optional<double> x_min, x_max, y_min, y_max;  // fixed ranges; unset: from the data
  bool include_zero_y = false;                       // extend the y range to 0
  std::string css_class = "plot";
  std::string id;  // optional element id
};

// The plot as one <svg> element. Non-finite points are left out (a gap in a line).
[[nodiscard]] std::string render(const Plot& plot);

// Tick positions between lo and hi, steps of 1, 2 or 5 × 10^k, about `target` of them.
[[nodiscard]] std::vector<double> nice_ticks(double lo, double hi, int target = 5);

// The colour of a misfit of `rmse_in_noise` σ: from yellow at `low` (the flagging threshold) through
// orange to dark red at `high` and beyond, logarithmic in between.
[[nodiscard]] std::string misfit_colour(double rmse_in_noise, double low = 3.0, double high = 30.0);
// That scale as a small horizontal SVG legend, labelled in σ.
[[nodiscard]] std::string misfit_scale(double low = 3.0, double high = 30.0);

// A number for a label: `significant` digits, no trailing zeros ("0.25", "1.2e+05"), "–" if not finite.
[[nodiscard]] std::string format_number(double value, int significant = 4);

// Escapes &, <, >, " and ' for HTML and SVG text and attributes.
[[nodiscard]] std::string escape(std::string_view text);

// A categorical colour (the ten of matplotlib's "tab10"), by index.
[[nodiscard]] std::string palette(std::size_t index);

}  // namespace bondlab::svg
