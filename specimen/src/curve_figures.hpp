#pragma once
// The figures the specimen pages share (fit_html.cpp, diagnosis_html.cpp; private to
// bondlab::specimen): a σ3's q–ε_a or ε_v–ε_a plot with the measured points and models' mean curves,
// and under it a strip of its segments per model, coloured by the segment's misfit in noise units.
#include <cstddef>
#include <string>
#include <vector>

#include "bondlab/campaign/measured.hpp"
#include "bondlab/common/svg_plot.hpp"
#include "bondlab/specimen/forward_model.hpp"
#include "bondlab/specimen/misfit.hpp"

namespace bondlab::specimen::figures {

// The colour scale of a segment's misfit z = √z² (rms difference over the noise's σ): green within
// the noise (z ≤ 1), then yellow → dark red from 1 σ to 10 σ and beyond.
inline constexpr double kWithinNoise = 1.0, kScaleHigh = 10.0;
inline constexpr const char* kWithinColour = "#66bb6a";

[[nodiscard]] std::string z_colour(double z);
[[nodiscard]] double z_of(double z2);  // √z², NaN where z² is not a finite non-negative number
[[nodiscard]] std::string swatch(double z);
[[nodiscard]] const SegmentMisfit* find_segment(const Misfit& m, double sigma3,
                                                campaign::TriaxialSegment segment);

// A model on the plots: its replicate curves per measured curve and its misfit.
struct ModelCurves {
  std::string label;  // the plots' legend ("start point", "fitted", "base law", ...)
  std::string row;    // the strip's row ("start", "fitted", "base", ...)
  std::string point;  // the strip segments' data-point attribute and tooltip
  std::string colour;
  svg::Style style = svg::Style::line;
  std::string css;  // the series' class on the plots
  const std::vector<CurveSet>* curves = nullptr;
  const Misfit* misfit = nullptr;
};

// Measured curve `c` of `measured` with every model's mean curve over its replicates.
[[nodiscard]] std::string curve_plot(const std::vector<campaign::MeasuredCurve>& measured, std::size_t c,
                                     const std::vector<ModelCurves>& models, bool volumetric);
// Under that plot: the curve's segments along ε_a, a row per model.
[[nodiscard]] std::string misfit_strip(const campaign::MeasuredCurve& m, double residual_window,
                                       const std::vector<ModelCurves>& models, bool volumetric);
// The legend of the colour scale.
[[nodiscard]] std::string z_scale_legend();

}  // namespace bondlab::specimen::figures
