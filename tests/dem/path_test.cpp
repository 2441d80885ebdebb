// The loading-path driver through the DEM's contact code: two discs driven along shear-torsion and
// cyclic paths give the single-contact driver's forces and moments to 1e-9 of each channel's scale,
// for the base law and for the rolling effects.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "bondlab/contactlaw/effect_registry.hpp"
#include "bondlab/contactlaw/extended_law.hpp"
#include "bondlab/contactlaw/path_csv.hpp"
#include "bondlab/contactlaw/rod_path.hpp"
#include "bondlab/dem/rod_engine.hpp"
#include "effect_helpers.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;

using test::effect;

void expect_agreement(const cl::AnyLaw& law, const std::string& file, const std::string& what) {
  const auto path = cl::read_path_file(std::string(BONDLAB_SOURCE_DIR) + "/data/rod/paths/" + file);
  const auto rod = std::visit([&](const auto& l) { return cl::run_path(l, path); }, law);
  const TwoDiscRod discs(law, path.mean_radius);
  const auto in_dem = cl::run_path(discs, path);
  const std::vector<cl::PathRun> a{rod}, b{in_dem};
  const auto agreement = cl::compare_paths(a, b);
  EXPECT_TRUE(agreement.consistent) << what << " " << file << ": " << agreement.where;
  std::string detail;
  for (std::size_t k = 0; k < std::min(rod.samples.size(), in_dem.samples.size()); ++k) {
    const auto &x = rod.samples[k], &y = in_dem.samples[k];
    if (std::fabs(x.f_s - y.f_s) + std::fabs(x.moment - y.moment) + std::fabs(x.f_n - y.f_n) > 1e-6 &&
        detail.size() < 2000)
      detail += "\n  sample " + std::to_string(k) + ": rod (theta " + std::to_string(x.theta) + ", F_n " +
                std::to_string(x.f_n) + ", F_s " + std::to_string(x.f_s) + ", M " + std::to_string(x.moment) +
                ", " + std::string(cl::to_string(x.status)) + ") dem (theta " + std::to_string(y.theta) +
                ", F_n " + std::to_string(y.f_n) + ", F_s " + std::to_string(y.f_s) + ", M " +
                std::to_string(y.moment) + ", " + std::string(cl::to_string(y.status)) + ")";
  }
  EXPECT_LE(agreement.worst_relative, 1e-9) << what << " " << file << ": " << agreement.where << detail;
  EXPECT_FALSE(rod.changes.empty()) << what << " " << file << ": the bond fails on the path";
}

TEST(DemPaths, TwoDiscsFollowTheRodDriverOnShearTorsionAndCyclicPaths) {
  const cl::ExtendedLaw rolling(
      cl::paper_rod(), {effect("bond_rolling", {{"k_r", 2e3}, {"M_b0", 5.0}, {"m_r", 1.0}, {"n_r", 0.3}}),
                        effect("rolling_friction", {{"k_r", 500.0}, {"mu_r", 0.1}})});
  for (const char* file : {"shear_torsion_4kN.toml", "torsion_4kN.toml", "cyclic_shear_2kN.toml"}) {
    expect_agreement(rolling, file, "bond_rolling + rolling_friction");
  }
  for (const char* file : {"cyclic_shear_2kN.toml", "shear_then_tension.toml", "paper_shear_4kN.toml"}) {
    expect_agreement(cl::BondLaw(cl::paper_rod()), file, "paper-rod");
  }
}

}  // namespace
}  // namespace bondlab::dem
