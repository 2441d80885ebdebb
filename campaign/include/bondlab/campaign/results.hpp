#pragma once
// What `bondlab campaign` collects from its runs, shared by the collected files, the trends and the
// figures: one row per run (its scalars and series) and the families of runs that differ only in
// sigma3, with their envelope fits.

#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include "bondlab/campaign/plan.hpp"
#include "bondlab/dem/analysis.hpp"

namespace bondlab::campaign {

inline constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// One run as collected: its scalars and series when it finished, else why not.
struct RunRow {
  const RunSpec* spec = nullptr;
  bool ok = false;
  std::string reason;
  double wall_time_s = kNaN;
  dem::SeriesScalars scalars;
  std::vector<dem::SeriesRow> series;
};

// A family of runs that differ only in σ3 (and, for replicate statistics, in seed and law sample).
struct Family {
  std::vector<std::size_t> values;  // value index per non-σ3 axis (σ3 position: 0)
  std::size_t seed_index = 0;
  std::size_t law = 0;
  auto operator<=>(const Family&) const = default;
};

// The family of a run (with or without its seed and law sample).
[[nodiscard]] Family family_of(const Plan& plan, const RunSpec& run, bool with_replicate);
// "rtb 1kN seed 3", for legends and tables.
[[nodiscard]] std::string family_label(const Plan& plan, const Family& family, bool with_replicate);

struct FamilyFit {
  Family family;
  dem::EnvelopeFit peak, residual;
};

// Mean (NaN when empty) and sample standard deviation (NaN below two values).
[[nodiscard]] double mean(const std::vector<double>& values);
[[nodiscard]] double standard_deviation(const std::vector<double>& values);

}  // namespace bondlab::campaign
