#include "bondlab/campaign/results.hpp"

#include <cmath>

namespace bondlab::campaign {

double mean(const std::vector<double>& v) {
  if (v.empty()) return kNaN;
  double s = 0.0;
  for (const double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double standard_deviation(const std::vector<double>& v) {
  if (v.size() < 2) return kNaN;
  const double m = mean(v);
  double s = 0.0;
  for (const double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

Family family_of(const Plan& plan, const RunSpec& run, bool with_replicate) {
  Family f;
  f.values = run.values;
  if (const auto s = plan.axis_index("biaxial.sigma3")) f.values[*s] = 0;
  if (with_replicate) {
    f.seed_index = run.seed_index;
    f.law = run.law_sample.value_or(0);
  }
  return f;
}

std::string family_label(const Plan& plan, const Family& f, bool with_replicate) {
  std::string label;
  for (std::size_t a = 0; a < plan.axes.size(); ++a) {
    if (plan.axes[a].is_sigma3()) continue;
    label += (label.empty() ? "" : " ") + plan.axes[a].label + " " + plan.axes[a].values[f.values[a]].text;
  }
  if (with_replicate && plan.seeds.size() > 1)
    label += (label.empty() ? "" : " ") + std::string("seed ") + std::to_string(plan.seeds[f.seed_index]);
  if (with_replicate && !plan.law_samples.empty())
    label += (label.empty() ? "" : " ") + std::string("law ") + std::to_string(f.law);
  return label.empty() ? "all" : label;
}

}  // namespace bondlab::campaign
