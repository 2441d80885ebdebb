// Wall time of `diagnose` with every registered effect on the shipped ~7,000-sample datasets
// (target < 10 s on 2 cores). Prints one line per dataset: samples, seconds, verdict.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/diagnosis/diagnose.hpp"

int main(int argc, char** argv) {
  using namespace bondlab;
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) files.emplace_back(argv[i]);
  if (files.empty()) {
    for (const char* name :
         {"base_law_paper_values.csv", "paper_like_synthetic.csv", "unknown_effect_synthetic.csv"}) {
      files.push_back(std::string(BONDLAB_SOURCE_DIR) + "/data/rod/" + name);
    }
  }
  std::printf("diagnose benchmark, %u hardware threads\n", std::thread::hardware_concurrency());
  for (const auto& file : files) {
    const auto data = calibration::load_rod_csv(file);
    const auto start = std::chrono::steady_clock::now();
    const auto d = diagnosis::diagnose(data);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    std::string effects;
    for (const auto& e : d.missing_effects) effects += (effects.empty() ? "" : ", ") + e;
    std::printf("%-40s %6zu samples  %6.2f s  missing: %s\n", file.substr(file.rfind('/') + 1).c_str(),
                data.sample_count(), seconds, effects.empty() ? "none" : effects.c_str());
  }
  return 0;
}
