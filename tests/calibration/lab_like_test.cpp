// Calibration on lab-like data: the bootstrap laws file (one loadable law per resample), and a fit
// whose m and n run off is reported as degenerate with the envelope it does identify.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/contactlaw/parameters.hpp"

namespace bondlab::calibration {
namespace {

namespace cl = bondlab::contactlaw;

Dataset small(std::string_view kind, std::uint64_t seed) {
  auto options = lab_like_options(kind, seed);
  options.samples_per_test = 150;
  return make_base_dataset(options);
}

TEST(BootstrapLaws, OneLawPerResampleInSiColumns) {
  CalibrationOptions options;
  options.bootstrap = 4;
  options.seed = 5;
  options.fix["m"] = 1.0;
  const auto result = calibrate(small("specimen-scatter", 2), options);
  ASSERT_TRUE(result.bootstrap);
  ASSERT_GT(result.bootstrap->replicates, 0);
  const auto path = std::filesystem::temp_directory_path() / "bondlab_bootstrap_laws_test.csv";
  write_bootstrap_laws_csv(path, *result.bootstrap);
  std::ifstream in(path);
  std::string header;
  std::getline(in, header);
  EXPECT_EQ(header, "sample,k_t_N_per_m,k_c_N_per_m,k_s_N_per_m,R_tb_N,R_cb_N,R_s0_N,m,n,mu");
  std::string line;
  int rows = 0;
  while (std::getline(in, line)) {
    std::stringstream cells(line);
    std::string cell;
    std::vector<double> values;
    std::getline(cells, cell, ',');
    EXPECT_EQ(std::stoi(cell), rows + 1);
    while (std::getline(cells, cell, ',')) values.push_back(std::stod(cell));
    ASSERT_EQ(values.size(), cl::kParameterNames.size());
    const auto law = to_bond_parameters(values);
    EXPECT_EQ(law.m, 1.0) << "a fixed parameter repeats its value";
    EXPECT_NEAR(law.k_s, result.bootstrap->samples[static_cast<std::size_t>(rows)][2], 1e-6 * law.k_s);
    EXPECT_FALSE(cl::check(law).has_value()) << line;
    ++rows;
  }
  EXPECT_EQ(rows, result.bootstrap->replicates);
  std::filesystem::remove(path);
}

TEST(Degenerate, AbsurdExponentsAreReportedWithTheIdentifiedEnvelope) {
  // Shear peaks that are flat for F_n > 0 (envelope parabola peaking at F_n = 0): Eq. 1 can only
  // match them with m -> infinity, n -> 0.
  auto options = lab_like_options("specimen-scatter", 4);
  options.samples_per_test = 150;
  options.strength_scatter = 0.01;
  options.envelope = RisingFallingEnvelope{2000.0, 4300.0};
  options.shear_normal_forces = {0.0, 2000.0, 3000.0, 4000.0};
  const auto result = calibrate(make_base_dataset(options));
  const double m = result.parameters.m;
  const double n = result.parameters.n;
  if (m > kDegenerateM || n < kDegenerateN) {
    ASSERT_FALSE(result.degenerate.empty()) << "m " << m << " n " << n;
    EXPECT_NE(result.degenerate.back().find("R_sb(2 kN)"), std::string::npos) << result.degenerate.back();
    for (const auto& p : result.uncertainty.parameters) {
      if (p.name == "m" || p.name == "n") {
        EXPECT_FALSE(p.ci95_low.has_value()) << p.name;
      }
    }
  } else {
    ADD_FAILURE() << "this envelope was meant to drive m, n off: m " << m << " n " << n;
  }
  // The paper-like base dataset is not degenerate.
  EXPECT_TRUE(calibrate(small("specimen-scatter", 2)).degenerate.empty());
}

}  // namespace
}  // namespace bondlab::calibration
