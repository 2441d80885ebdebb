// Coverage of the calibration's 95 % intervals under specimen scatter: N seeded datasets of the
// lab-like kind "specimen-scatter" (base law, 4 % strength and 1 % stiffness scatter between
// specimens, two replicates at F_n = 0, 2, 4, 6, 8 kN, noise 15 N + 0.5 %), each calibrated; prints,
// per parameter, how often the interval held the true value, the mean fitted value and the CPU.
//   coverage_bench [DATASETS=50] [SAMPLES_PER_TEST=500] [misses]   ("misses": print each miss)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <map>
#include <string>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace {

std::string cpu_model() {
  std::ifstream in("/proc/cpuinfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("model name", 0) == 0) return line.substr(line.find(':') + 2);
  }
  return "unknown CPU";
}

}  // namespace

int main(int argc, char** argv) {
  namespace cal = bondlab::calibration;
  namespace cl = bondlab::contactlaw;
  const int datasets = argc > 1 ? std::atoi(argv[1]) : 50;
  const int samples = argc > 2 ? std::atoi(argv[2]) : 500;
  const bool print_misses = argc > 3 && std::string(argv[3]) == "misses";
  std::printf("interval coverage under specimen scatter: %d datasets, %d samples per test, %s\n", datasets,
              samples, cpu_model().c_str());
  std::map<std::string, int> covered, estimated;
  std::map<std::string, double> mean_value;
  const auto start = std::chrono::steady_clock::now();
  for (int k = 0; k < datasets; ++k) {
    auto options = cal::lab_like_options("specimen-scatter", static_cast<std::uint64_t>(1000 + k));
    options.samples_per_test = samples;
    const auto truth = options.law;
    const auto result = cal::calibrate(cal::make_base_dataset(options));
    for (const auto& p : result.uncertainty.parameters) {
      if (p.fixed) continue;
      mean_value[p.name] += p.value / datasets;
      if (!p.ci95_low) continue;
      ++estimated[p.name];
      const double t = cl::get_parameter(truth, p.name);
      if (*p.ci95_low <= t && t <= *p.ci95_high) {
        ++covered[p.name];
      } else if (print_misses) {
        std::printf("  seed %d: %s = %.6g, 95 %% [%.6g, %.6g] (dof %zu), true %.6g\n", 1000 + k,
                    p.name.c_str(), p.value, *p.ci95_low, *p.ci95_high, p.degrees_of_freedom, t);
      }
    }
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%-6s %12s %10s %14s %14s\n", "param", "covered", "share", "mean value", "true value");
  for (const auto name : cl::kParameterNames) {
    const std::string n(name);
    if (!mean_value.contains(n)) continue;
    const int e = estimated[n];
    std::printf("%-6s %6d/%-5d %9.0f%% %14.6g %14.6g\n", n.c_str(), covered[n], e,
                e > 0 ? 100.0 * covered[n] / e : 0.0, mean_value[n],
                cl::get_parameter(cl::paper_rod(), name));
  }
  std::printf("(%d datasets, %.1f s wall; the target is >= 90 %% for every parameter)\n", datasets, seconds);
  return 0;
}
