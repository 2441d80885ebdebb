#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "bondlab/contactlaw/paper_values.hpp"
#include "bondlab/contactlaw/rod_csv.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::contactlaw {
namespace {

TEST(RodTest, PaperSuiteReproducesEq1) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  const auto suite = paper_suite(p);
  ASSERT_EQ(suite.size(), 7u);
  for (const auto& spec : suite) {
    const auto run = run_rod_test(law, spec);
    const auto summary = summarize(run);
    ASSERT_TRUE(summary.failure.has_value()) << spec.test_id;
    switch (spec.type) {
      case TestType::tension:
        EXPECT_NEAR(summary.peak_force, p.R_tb, 1e-9 * p.R_tb);
        EXPECT_NEAR(summary.stiffness, p.k_t, 1e-6 * p.k_t);
        EXPECT_EQ(*summary.failure, BondStatus::broken_tension);
        EXPECT_EQ(summary.residual_force, 0.0);
        break;
      case TestType::compression:
        EXPECT_NEAR(summary.peak_force, p.R_cb, 1e-9 * p.R_cb);
        EXPECT_NEAR(summary.stiffness, p.k_c, 1e-6 * p.k_c);
        EXPECT_EQ(*summary.failure, BondStatus::crushed);
        break;
      case TestType::shear: {
        const double expected = p.R_s0 * std::pow(1.0 + p.m * spec.normal_force / p.R_tb, p.n);
        EXPECT_NEAR(summary.peak_force, expected, 1e-9 * expected) << spec.test_id;
        EXPECT_NEAR(summary.peak_displacement, expected / p.k_s, 1e-9 * expected / p.k_s);
        EXPECT_NEAR(summary.stiffness, p.k_s, 1e-6 * p.k_s);
        EXPECT_NEAR(summary.residual_force, p.mu * spec.normal_force, 1e-9);
        EXPECT_EQ(*summary.failure, BondStatus::broken_shear);
        break;
      }
      case TestType::torsion:
      case TestType::shear_torsion:
        ADD_FAILURE() << spec.test_id << ": the paper suite has no rotation tests";
        break;
    }
  }
}

TEST(RodTest, CurvesAreInTheDataContract) {
  const BondLaw law(paper_rod());
  const auto run = run_rod_test(law, {"S3", TestType::shear, 4000.0, 0.3e-3, 1e-6});
  const auto& c = run.curve;
  ASSERT_EQ(c.displacement.size(), c.force.size());
  EXPECT_EQ(c.displacement.front(), 0.0);
  EXPECT_DOUBLE_EQ(c.displacement.back(), 0.3e-3);
  EXPECT_TRUE(std::is_sorted(c.displacement.begin(), c.displacement.end()));
  EXPECT_EQ(c.normal_force, 4000.0);
  // 300 increments plus the inserted failure sample.
  EXPECT_EQ(c.force.size(), 302u);
  ASSERT_EQ(run.changes.size(), 1u);
  EXPECT_EQ(c.force[run.changes[0].sample], run.changes[0].force);
}

TEST(RodTest, ShearUnderHeldTensionSeparatesAfterTheBreak) {
  const BondLaw law(paper_rod());
  const auto& p = law.parameters();
  const auto run = run_rod_test(law, {"S0", TestType::shear, -1000.0, 0.2e-3, 0.5e-6});
  const auto summary = summarize(run);
  EXPECT_NEAR(summary.peak_force, p.R_s0, 1e-9 * p.R_s0);  // -R_tb < F_n <= 0: R_s0
  ASSERT_TRUE(run.separated_at.has_value());
  EXPECT_NEAR(*run.separated_at, p.R_s0 / p.k_s, 1e-6);
  EXPECT_EQ(run.curve.force.back(), 0.0);
  // A held tension above R_tb breaks the bond before any shear.
  const auto pulled_apart = run_rod_test(law, {"S0", TestType::shear, -3000.0, 0.1e-3, 1e-6});
  EXPECT_TRUE(pulled_apart.separated_at.has_value());
  EXPECT_EQ(*std::max_element(pulled_apart.curve.force.begin(), pulled_apart.curve.force.end()), 0.0);
}

TEST(RodTest, SimulateCurveMatchesTheRunAtTheSameDisplacements) {
  const BondLaw law(paper_rod());
  std::vector<double> u;
  for (int i = 0; i <= 300; ++i) u.push_back(i * 1e-6);
  const auto forces = simulate_curve(law, TestType::shear, 6000.0, u);
  const auto run = run_rod_test(law, {"S4", TestType::shear, 6000.0, 0.3e-3, 1e-6});
  ASSERT_EQ(run.changes.size(), 1u);
  std::size_t j = 0;
  for (std::size_t i = 0; i < run.curve.force.size(); ++i) {
    if (i == run.changes[0].sample) continue;  // the inserted failure sample
    EXPECT_NEAR(run.curve.force[i], forces[j], 1e-6) << "u = " << u[j];
    ++j;
  }
  EXPECT_EQ(j, u.size());
}

TEST(RodTest, RejectsBadSpecs) {
  const BondLaw law(paper_rod());
  EXPECT_THROW((void)run_rod_test(law, {"x", TestType::shear, 0.0, 0.0, 1e-6}), std::invalid_argument);
  EXPECT_THROW((void)run_rod_test(law, {"x", TestType::shear, 0.0, 1e-3, -1e-6}), std::invalid_argument);
  EXPECT_THROW((void)run_rod_test(law, {"x", TestType::shear, 0.0, 1e-3, 1e-2}), std::invalid_argument);
  EXPECT_THROW((void)run_rod_test(law, {"x", TestType::shear, NAN, 1e-3, 1e-6}), std::invalid_argument);
}

TEST(RodTest, CsvFollowsTheContract) {
  const BondLaw law(paper_rod());
  std::vector<RodCurve> curves;
  for (const auto& spec : paper_suite(law.parameters(), 20)) curves.push_back(run_rod_test(law, spec).curve);
  std::ostringstream out;
  write_rod_csv(out, curves);
  std::istringstream in(out.str());
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, "test_id,test_type,normal_force_N,displacement_m,force_N");
  std::size_t rows = 0;
  std::size_t total = 0;
  for (const auto& c : curves) total += c.force.size();
  // Every number is written with enough digits to read back exactly.
  std::size_t curve = 0;
  std::size_t sample = 0;
  while (std::getline(in, line)) {
    std::istringstream cells(line);
    std::string id, type, f_n, u, f;
    std::getline(cells, id, ',');
    std::getline(cells, type, ',');
    std::getline(cells, f_n, ',');
    std::getline(cells, u, ',');
    std::getline(cells, f, ',');
    if (sample == curves[curve].force.size()) {
      ++curve;
      sample = 0;
    }
    EXPECT_EQ(id, curves[curve].test_id);
    EXPECT_EQ(type, to_string(curves[curve].type));
    EXPECT_EQ(std::stod(u), curves[curve].displacement[sample]);
    EXPECT_EQ(std::stod(f), curves[curve].force[sample]);
    ++sample;
    ++rows;
  }
  EXPECT_EQ(rows, total);
}

TEST(RodTest, SummaryOfAMeasuredCurveUsesTheMaximum) {
  RodCurve c{"S",
             TestType::shear,
             2000.0,
             {0, 1e-5, 2e-5, 3e-5, 4e-5, 5e-5, 6e-5, 7e-5},
             {0, 600, 1200, 1800, 400, 410, 390, 400}};
  const auto s = summarize(c);
  EXPECT_EQ(s.peak_force, 1800.0);
  EXPECT_EQ(s.peak_displacement, 3e-5);
  EXPECT_NEAR(s.stiffness, 6e7, 1.0);
  EXPECT_NEAR(s.residual_force, 400.0, 1e-9);
}

}  // namespace
}  // namespace bondlab::contactlaw
