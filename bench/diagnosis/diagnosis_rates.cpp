// How often `diagnose` gets lab-like data right, over seeds: for each kind (calibration::lab_like_options,
// `bondlab synth --kind KIND`), the datasets of seeds FIRST ... FIRST + N - 1 are made and diagnosed
// with every registered effect, and the verdict is compared with what the generator put in:
//   outliers found   datasets whose defective specimen was named an outlier / datasets with one
//   false outliers   datasets with a sound test named an outlier (and how many such tests in all)
//   effects found    effects of the generator that were named / effects put in (and datasets with all)
//   false effects    datasets naming an effect the generator did not use (and how many in all)
// Prints one line per dataset, then the table, with the CPU model, the date and the load average.
//   diagnosis_rates [--seeds N] [--first SEED] [--samples S] [--replicates R] [--strength-scatter S]
//                   [--outliers-only] KIND...
// (--outliers-only: only calibration::find_outliers, in a fraction of the time.)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <thread>
#include <vector>

#include "../machine.hpp"
#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/diagnosis/diagnose.hpp"

namespace {

namespace cal = bondlab::calibration;

struct Settings {
  int seeds = 50;
  std::uint64_t first = 1;
  int samples = 0;                 // 0: the preset's
  int replicates = 0;              // 0: the preset's
  double strength_scatter = -1.0;  // < 0: the preset's
  bool outliers_only = false;      // only the outlier search (calibration::find_outliers), no diagnosis
  std::vector<std::string> kinds;
};

struct Tally {
  int datasets = 0, with_defect = 0, defect_found = 0, false_outlier_datasets = 0, false_outliers = 0;
  int effects_put_in = 0, effects_found = 0, all_found = 0, with_effects = 0;
  int false_effect_datasets = 0, false_effects = 0;
  double seconds = 0.0;
};

bool contains(const std::vector<std::string>& list, const std::string& item) {
  return std::find(list.begin(), list.end(), item) != list.end();
}

std::string joined(const std::vector<std::string>& list) {
  std::string s;
  for (const auto& item : list) s += (s.empty() ? "" : ", ") + item;
  return s.empty() ? "none" : s;
}

cal::SyntheticOptions options_for(const Settings& settings, const std::string& kind, std::uint64_t seed) {
  auto options = cal::lab_like_options(kind, seed);
  if (settings.samples > 0) options.samples_per_test = settings.samples;
  if (settings.replicates > 0) options.replicates = settings.replicates;
  if (settings.strength_scatter >= 0.0) options.strength_scatter = settings.strength_scatter;
  return options;
}

// One dataset: diagnosed, compared with the generator's truth, counted.
void run_one(const Settings& settings, const std::string& kind, std::uint64_t seed, Tally& tally) {
  const auto options = options_for(settings, kind, seed);
  std::vector<std::string> truth;
  for (const auto& e : options.effects) truth.emplace_back(e.effect->name());
  const std::string defect = options.defect ? options.defect->test_id : "";
  const auto data = cal::make_base_dataset(options);
  bondlab::diagnosis::Diagnosis d;
  if (settings.outliers_only) {
    d.outliers = cal::find_outliers(data, cal::analyse_dataset(data));
  } else {
    d = bondlab::diagnosis::diagnose(data);
  }
  std::vector<std::string> outliers;
  for (const auto& o : d.outliers) outliers.push_back(o.test_id);
  ++tally.datasets;
  tally.seconds += d.seconds;
  if (!defect.empty()) {
    ++tally.with_defect;
    tally.defect_found += contains(outliers, defect) ? 1 : 0;
  }
  const auto wrong_outliers =
      std::count_if(outliers.begin(), outliers.end(), [&](auto& o) { return o != defect; });
  tally.false_outliers += static_cast<int>(wrong_outliers);
  tally.false_outlier_datasets += wrong_outliers > 0 ? 1 : 0;
  int found = 0;
  for (const auto& e : truth) found += contains(d.missing_effects, e) ? 1 : 0;
  const auto wrong_effects = std::count_if(d.missing_effects.begin(), d.missing_effects.end(),
                                           [&](auto& e) { return !contains(truth, e); });
  tally.effects_put_in += static_cast<int>(truth.size());
  tally.effects_found += found;
  tally.with_effects += truth.empty() ? 0 : 1;
  tally.all_found += !truth.empty() && found == static_cast<int>(truth.size()) ? 1 : 0;
  tally.false_effects += static_cast<int>(wrong_effects);
  tally.false_effect_datasets += wrong_effects > 0 ? 1 : 0;
  std::printf("%-20s seed %4llu  defect %-8s outliers: %-18s effects: %s%s  (%.1f s)\n", kind.c_str(),
              static_cast<unsigned long long>(seed), defect.empty() ? "-" : defect.c_str(),
              joined(outliers).c_str(), joined(d.missing_effects).c_str(),
              d.verdict.find("still unexplained") != std::string::npos ? "  [still unexplained]" : "",
              d.seconds);
  std::fflush(stdout);
}

void print_table(const std::vector<std::pair<std::string, Tally>>& tallies) {
  std::printf("\n%-20s %9s %16s %16s %18s %16s %9s\n", "kind", "datasets", "outliers found", "false outliers",
              "effects found", "false effects", "s/dataset");
  for (const auto& [kind, t] : tallies) {
    char found[32] = "-", wrong[32], effects[32] = "-", false_effects[32];
    if (t.with_defect > 0) std::snprintf(found, sizeof found, "%d/%d", t.defect_found, t.with_defect);
    std::snprintf(wrong, sizeof wrong, "%d/%d (%d)", t.false_outlier_datasets, t.datasets, t.false_outliers);
    if (t.effects_put_in > 0)
      std::snprintf(effects, sizeof effects, "%d/%d (all %d/%d)", t.effects_found, t.effects_put_in,
                    t.all_found, t.with_effects);
    std::snprintf(false_effects, sizeof false_effects, "%d/%d (%d)", t.false_effect_datasets, t.datasets,
                  t.false_effects);
    std::printf("%-20s %9d %16s %16s %18s %16s %9.1f\n", kind.c_str(), t.datasets, found, wrong, effects,
                false_effects, t.datasets > 0 ? t.seconds / t.datasets : 0.0);
  }
  std::printf("(false outliers, false effects: datasets with any / datasets (how many in all))\n");
}

Settings parse(int argc, char** argv) {
  Settings s;
  for (int i = 1; i < argc; ++i) {
    const std::string arg = argv[i];
    const bool has_value = i + 1 < argc;
    if (arg == "--seeds" && has_value) {
      s.seeds = std::atoi(argv[++i]);
    } else if (arg == "--first" && has_value) {
      s.first = std::strtoull(argv[++i], nullptr, 10);
    } else if (arg == "--samples" && has_value) {
      s.samples = std::atoi(argv[++i]);
    } else if (arg == "--replicates" && has_value) {
      s.replicates = std::atoi(argv[++i]);
    } else if (arg == "--outliers-only") {
      s.outliers_only = true;
    } else if (arg == "--strength-scatter" && has_value) {
      s.strength_scatter = std::atof(argv[++i]);
    } else {
      s.kinds.push_back(arg);
    }
  }
  if (s.kinds.empty()) s.kinds = {"defective-single", "defective-pair", "specimen-scatter", "three-effects"};
  return s;
}

}  // namespace

int main(int argc, char** argv) {
  const auto settings = parse(argc, argv);
  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
  std::printf("diagnosis rates: %s; %u hardware threads; %s; load average %s\n",
              bondlab::bench::first_line_with("/proc/cpuinfo", "model name").c_str(),
              std::thread::hardware_concurrency(), date,
              bondlab::bench::first_line_with("/proc/loadavg", "").c_str());
  std::printf(
      "seeds %llu ... %llu; samples per test %s; replicates %s; strength scatter %s\n",
      static_cast<unsigned long long>(settings.first),
      static_cast<unsigned long long>(settings.first + static_cast<std::uint64_t>(settings.seeds) - 1),
      settings.samples > 0 ? std::to_string(settings.samples).c_str() : "the preset's",
      settings.replicates > 0 ? std::to_string(settings.replicates).c_str() : "the preset's",
      settings.strength_scatter >= 0.0 ? std::to_string(settings.strength_scatter).c_str() : "the preset's");
  std::vector<std::pair<std::string, Tally>> tallies;
  try {
    for (const auto& kind : settings.kinds) {
      Tally tally;
      for (int k = 0; k < settings.seeds; ++k)
        run_one(settings, kind, settings.first + static_cast<std::uint64_t>(k), tally);
      tallies.emplace_back(kind, tally);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "diagnosis_rates: %s\n", e.what());
    return 2;
  }
  print_table(tallies);
  return 0;
}
