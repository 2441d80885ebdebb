// Wall and CPU time of `diagnose` with every registered effect: on the shipped ~7,000-sample
// datasets (target < 10 s on 2 cores), and on the base law and the paper-like law logged at
// ~200,000 samples next to the same laws at ~7,000 (target < 20 s on 2 cores, and the same verdict).
// Prints the CPU model and the load average, since a shared machine stretches the wall time.
//   bench_diagnose [FILE.csv ...]   (files given: only those)
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "../machine.hpp"
#include "bondlab/calibration/dataset.hpp"
#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/diagnosis/diagnose.hpp"

namespace {

namespace cal = bondlab::calibration;

using bondlab::bench::cpu_seconds;
using bondlab::bench::first_line_with;

std::string run(const std::string& name, const cal::Dataset& data) {
  const double cpu_start = cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  const auto d = bondlab::diagnosis::diagnose(data);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = cpu_seconds() - cpu_start;
  std::string effects;
  for (const auto& e : d.missing_effects) effects += (effects.empty() ? "" : ", ") + e;
  if (effects.empty()) effects = "none";
  std::printf("%-34s %7zu samples (%5zu compared)  %6.2f s wall  %6.2f s CPU  missing: %s\n", name.c_str(),
              data.sample_count(), d.samples_compared, wall, cpu, effects.c_str());
  return effects;
}

}  // namespace

int main(int argc, char** argv) {
  std::printf("diagnose benchmark: %s; %u hardware threads; load average %s\n",
              first_line_with("/proc/cpuinfo", "model name").c_str(), std::thread::hardware_concurrency(),
              first_line_with("/proc/loadavg", "").c_str());
  if (argc > 1) {
    for (int i = 1; i < argc; ++i) {
      const std::string file = argv[i];
      run(file.substr(file.rfind('/') + 1), cal::load_rod_csv(file));
    }
    return 0;
  }
  for (const char* name :
       {"base_law_paper_values.csv", "paper_like_synthetic.csv", "unknown_effect_synthetic.csv"}) {
    run(name, cal::load_rod_csv(std::string(BONDLAB_SOURCE_DIR) + "/data/rod/" + name));
  }
  // The same laws and specimens at two logging rates (`bondlab synth --samples 500` and `--samples 14286`).
  bool same = true;
  for (const bool paper_like : {false, true}) {
    cal::SyntheticOptions options;
    options.seed = 3;
    std::string verdicts[2];
    int k = 0;
    for (const int samples : {500, 14286}) {
      options.samples_per_test = samples;
      const auto data = paper_like ? cal::make_paper_like_dataset(options) : cal::make_base_dataset(options);
      verdicts[k++] = run(
          std::string(paper_like ? "paper-like" : "base law") + ", " + std::to_string(samples) + " per test",
          data);
    }
    same = same && verdicts[0] == verdicts[1];
  }
  std::printf("verdicts at the two logging rates: %s\n", same ? "the same" : "DIFFERENT");
  return same ? 0 : 1;
}
