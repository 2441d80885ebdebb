#include "bondlab/calibration/decimate.hpp"

#include <algorithm>

#include "bondlab/calibration/segments.hpp"

namespace bondlab::calibration {

bool DecimatedDataset::thinned() const noexcept {
  return std::any_of(stride.begin(), stride.end(), [](std::size_t k) { return k > 1; });
}

namespace {

MeasuredTest subset(const MeasuredTest& test, const std::vector<std::size_t>& indices) {
  MeasuredTest out;
  out.curve.test_id = test.curve.test_id;
  out.curve.type = test.curve.type;
  out.curve.normal_force = test.curve.normal_force;
  out.specimen = test.specimen;
  out.metadata = test.metadata;
  out.channel = test.channel;
  out.source_test = test.source_test;
  const auto& r = test.rotation;
  const bool rotation = !r.rotation.empty();
  out.curve.displacement.reserve(indices.size());
  out.curve.force.reserve(indices.size());
  for (const std::size_t i : indices) {
    out.curve.displacement.push_back(test.curve.displacement[i]);
    out.curve.force.push_back(test.curve.force[i]);
    if (i < test.lines.size()) out.lines.push_back(test.lines[i]);
    if (rotation) {
      out.rotation.slip.push_back(r.slip[i]);
      out.rotation.rotation.push_back(r.rotation[i]);
      out.rotation.shear_force.push_back(r.shear_force[i]);
      out.rotation.moment.push_back(r.moment[i]);
    }
  }
  return out;
}

}  // namespace

DecimatedDataset decimate(const Dataset& dataset, std::size_t samples_per_test) {
  DecimatedDataset out;
  out.data.source = dataset.source;
  out.data.unknown_columns = dataset.unknown_columns;
  out.data.warnings = dataset.warnings;
  const std::size_t target = std::max<std::size_t>(samples_per_test, kMinimumSamples);
  for (const auto& test : dataset.tests) {
    const std::size_t n = test.size();
    const std::size_t k = n >= 2 * target ? n / target : 1;
    std::vector<std::size_t> indices;
    if (k == 1) {
      indices.resize(n);
      for (std::size_t i = 0; i < n; ++i) indices[i] = i;
      out.data.tests.push_back(test);
    } else {
      for (std::size_t i = 0; i < n; i += k) indices.push_back(i);
      indices.push_back(n - 1);
      // The failure as measured: the sample before the drop and the one after it stay, so that the
      // strength read from the thinned curve is the strength read from the whole one.
      const auto segments = analyse_curve(test.curve);
      if (segments.has_peak) {
        indices.push_back(segments.peak_index);
        if (segments.peak_index + 1 < n) indices.push_back(segments.peak_index + 1);
      }
      std::sort(indices.begin(), indices.end());
      indices.erase(std::unique(indices.begin(), indices.end()), indices.end());
      out.data.tests.push_back(subset(test, indices));
    }
    out.stride.push_back(k);
    out.kept.push_back(std::move(indices));
  }
  return out;
}

}  // namespace bondlab::calibration
