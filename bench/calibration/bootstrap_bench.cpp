// Wall and CPU time of `calibrate --bootstrap N` (the full calibration, then N resampled refits on
// all hardware threads) on data/rod/base_law_paper_values.csv (14 tests, 7,028 samples) with m
// fixed, as docs/calibration.md runs it. Target: N = 200 under 5 s on 2 cores. Prints the CPU model,
// the threads and the load average, since a shared machine stretches the wall time.
//   bootstrap_bench [N=200]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>

#include "../machine.hpp"
#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/dataset.hpp"

namespace {

using bondlab::bench::cpu_seconds;
using bondlab::bench::first_line_with;

}  // namespace

int main(int argc, char** argv) {
  namespace cal = bondlab::calibration;
  const int resamples = argc > 1 ? std::atoi(argv[1]) : 200;
  const auto data =
      cal::load_rod_csv(std::filesystem::path(BONDLAB_SOURCE_DIR) / "data/rod/base_law_paper_values.csv");
  cal::CalibrationOptions options;
  options.fix["m"] = 1.0;
  options.bootstrap = resamples;
  const double cpu_start = cpu_seconds();
  const auto start = std::chrono::steady_clock::now();
  const auto result = cal::calibrate(data, options);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = cpu_seconds() - cpu_start;
  const auto threads = std::thread::hardware_concurrency();
  std::printf("%s; %u hardware threads; load average %s\n",
              first_line_with("/proc/cpuinfo", "model name").c_str(), threads,
              first_line_with("/proc/loadavg", "").c_str());
  std::printf(
      "calibrate --bootstrap %d: %zu samples, %d resamples fitted (%d failed), %.2f s wall, %.2f s CPU "
      "(%.1f ms CPU per resample; CPU / %u threads = %.2f s)\n",
      resamples, data.sample_count(), result.bootstrap->replicates, result.bootstrap->failed, wall, cpu,
      1e3 * cpu / std::max(resamples, 1), threads, cpu / std::max(threads, 1u));
  return 0;
}
