#include "bondlab/dem/convergence_run.hpp"

#include <algorithm>

#include "bondlab/common/atomic_file.hpp"
#include "bondlab/common/input_error.hpp"
#include "bondlab/dem/biaxial_summary.hpp"
#include "bondlab/dem/results.hpp"
#include "bondlab/dem/validate.hpp"

namespace bondlab::dem {

std::vector<Halving> parse_halvings(const std::vector<std::string>& names, const std::string& option) {
  std::vector<Halving> out;
  for (const auto& name : names) {
    const auto h = parse_halving(name);
    if (!h)
      throw InputError({option, 0, 0},
                       "unknown halving '" + name + "' (expected rate, damping or time_step)");
    if (std::find(out.begin(), out.end(), *h) == out.end()) out.push_back(*h);
  }
  return out;
}

std::filesystem::path halved_checkpoint(const std::filesystem::path& dir, Halving h) {
  return dir / ("checkpoint_half_" + std::string(halving_name(h)) + ".h5");
}

std::string halved_series_name(Halving h) { return "series_half_" + std::string(halving_name(h)) + ".csv"; }

std::vector<ConvergenceChange> run_convergence_check(const Sample& sample, const BiaxialRun& test,
                                                     const BiaxialResult& result,
                                                     const std::vector<Halving>& halvings,
                                                     const ConvergenceRunOptions& options) {
  std::vector<ConvergenceChange> changes;
  if (halvings.empty()) return changes;
  const auto& config = test.config;
  const auto base = summarize(result, config.max_inertial_number, config.max_unbalanced_force_ratio);
  for (const auto h : halvings) {
    auto [halved_config, settings] = halved(config, h);
    validate_config(halved_config);
    if (options.announce) options.announce(settings);
    BiaxialRun again = test;
    again.config = halved_config;
    again.checkpoint = halved_checkpoint(options.checkpoint_dir, h);
    again.resume = options.resume && std::filesystem::exists(again.checkpoint);
    again.kill_at_step = -1;
    again.progress = options.make_progress ? options.make_progress() : nullptr;
    const auto other = run_biaxial(sample, again);
    check_series_is_physical(other.series);
    write_file_atomically(options.series_dir / halved_series_name(h),
                          [&](std::ostream& out) { out << series_csv(other.series); });
    changes.push_back(compare(
        base, summarize(other, halved_config.max_inertial_number, halved_config.max_unbalanced_force_ratio),
        h, settings));
  }
  return changes;
}

}  // namespace bondlab::dem
