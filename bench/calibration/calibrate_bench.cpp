// Wall time of the whole calibration (stages 1-3 and the covariance) of dataset (a):
// data/rod/base_law_paper_values.csv, 14 tests, about 7,000 samples. Target: < 1 s.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cstdio>
#include <filesystem>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/dataset.hpp"

namespace {

namespace cal = bondlab::calibration;

const cal::Dataset& dataset_a() {
  static const cal::Dataset data =
      cal::load_rod_csv(std::filesystem::path(BONDLAB_SOURCE_DIR) / "data/rod/base_law_paper_values.csv");
  return data;
}

void BM_LoadDatasetA(benchmark::State& state) {
  const auto path = std::filesystem::path(BONDLAB_SOURCE_DIR) / "data/rod/base_law_paper_values.csv";
  for (auto _ : state) benchmark::DoNotOptimize(cal::load_rod_csv(path));
}
BENCHMARK(BM_LoadDatasetA)->Unit(benchmark::kMillisecond);

void BM_CalibrateDatasetA(benchmark::State& state) {
  const auto& data = dataset_a();
  for (auto _ : state) benchmark::DoNotOptimize(cal::calibrate(data));
  state.counters["samples"] = static_cast<double>(data.sample_count());
  state.counters["tests"] = static_cast<double>(data.tests.size());
}
BENCHMARK(BM_CalibrateDatasetA)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace

int main(int argc, char** argv) {
  // The headline figure first, measured once end to end (load + calibrate), as a user would see it.
  const auto start = std::chrono::steady_clock::now();
  const auto data =
      cal::load_rod_csv(std::filesystem::path(BONDLAB_SOURCE_DIR) / "data/rod/base_law_paper_values.csv");
  const auto result = cal::calibrate(data);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf(
      "calibrate dataset (a): %zu tests, %zu samples, load + calibrate %.3f s wall (target < 1 s), %d "
      "iterations, %s\n",
      data.tests.size(), data.sample_count(), seconds, result.joint.iterations,
      seconds < 1.0 ? "OK" : "TOO SLOW");
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return seconds < 1.0 ? 0 : 1;
}
