// The specimen library's pieces without the DEM: free parameters as typed, the noise-weighted
// misfit on curves with a known answer, the replay of CMA-ES that a resumed fit rests on, and the
// intervals from a quadratic objective with a known covariance.
#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <memory>
#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include <random>
#include <string>
#include <vector>

#include "bondlab/common/input_error.hpp"
#include "bondlab/specimen/fit.hpp"
#include "bondlab/specimen/free_parameter.hpp"
#include "bondlab/specimen/misfit.hpp"
#include "bondlab/specimen/uncertainty.hpp"
#include "triaxial_curves.hpp"

namespace {

namespace sp = bondlab::specimen;
namespace cp = bondlab::campaign;

std::string error_of(const std::string& text) {
  try {
    (void)sp::parse_free_parameter(text);
  } catch (const bondlab::InputError& e) {
    return e.what();
  }
  return "";
}

// Found by free_spec_fuzz: blanks around a configuration key were accepted by the configuration
// and then not found when its SI value was read back (an uncaught out_of_range).
TEST(SpecimenFreeParameters, BlanksAroundAKeyAreTheKey) {
  const auto p = sp::parse_free_parameter("contact.k_n\t\t=1e4:8e4");
  EXPECT_EQ(p.key, "contact.k_n");
  EXPECT_DOUBLE_EQ(p.low, 1e4);
  EXPECT_DOUBLE_EQ(p.high, 8e4);
  EXPECT_EQ(sp::parse_free_parameter(" contact.mu =0.3:0.7").key, "contact.mu");
}

// Found by free_spec_fuzz: `--set rtb=infkN` was taken as an infinite hidden strength.
TEST(SpecimenFreeParameters, AHiddenValueMustBeFinite) {
  EXPECT_THROW((void)sp::parse_parameter_value("rtb=infkN"), bondlab::InputError);
  EXPECT_THROW((void)sp::parse_parameter_value("contact.mu=inf"), bondlab::InputError);
  EXPECT_DOUBLE_EQ(sp::parse_parameter_value("rtb=1.5kN").low, 1500.0);
}

TEST(SpecimenFreeParameters, KeysUnitsAndBoxes) {
  const auto rtb = sp::parse_free_parameter("rtb=0.5kN:3kN");
  EXPECT_EQ(rtb.key, "rtb");
  EXPECT_DOUBLE_EQ(rtb.low, 500.0);
  EXPECT_DOUBLE_EQ(rtb.high, 3000.0);
  EXPECT_EQ(rtb.unit, "N");
  EXPECT_TRUE(rtb.sets_strength());
  const auto mu = sp::parse_free_parameter("contact.mu=0.3:0.7");
  EXPECT_DOUBLE_EQ(mu.high, 0.7);
  EXPECT_FALSE(mu.integer);
  const auto steps = sp::parse_free_parameter("equilibrium.max_steps=100:5000");
  EXPECT_TRUE(steps.integer);
  EXPECT_DOUBLE_EQ(steps.settable(1234.6), 1235.0);
  EXPECT_FALSE(sp::parse_free_parameter("dem.local_damping=0.1:0.7").sets_strength());
  EXPECT_DOUBLE_EQ(sp::parse_free_parameter("effects.rolling_friction.mu_r=0:0.2").high, 0.2);
  // The value written into a campaign file reads back to the same double.
  EXPECT_EQ(mu.toml_value(0.1 + 0.2), "\"0.30000000000000004\"");

  EXPECT_NE(error_of("contact.muu=0.3:0.7").find("contact.muu"), std::string::npos);
  EXPECT_NE(error_of("contact.mu=0.7:0.3").find("must be below"), std::string::npos);
  EXPECT_NE(error_of("contact.mu=0.5:0.5").find("must be below"), std::string::npos);
  EXPECT_NE(error_of("sample.n_discs=100:200").find("preparation"), std::string::npos);
  EXPECT_NE(error_of("sigma3=1kPa:2kPa").find("measured curves"), std::string::npos);
  EXPECT_NE(error_of("rtb=1kPa:2kPa").find("--free rtb"), std::string::npos);
  EXPECT_NE(error_of("effects.no_such.x=0:1").find("unknown effect"), std::string::npos);
  EXPECT_NE(error_of("effects.rolling_friction.mu_r=0:1e9").find("bounds"), std::string::npos);
  EXPECT_NE(error_of("contact.mu").find("KEY=LO:HI"), std::string::npos);
  EXPECT_THROW((void)sp::parse_free_parameters({"contact.mu=0.3:0.7", "contact.mu=0.2:0.6"}),
               bondlab::InputError);
}

using bondlab::testing::measured_curve;
using bondlab::testing::series_of;

TEST(SpecimenMisfit, ReplicateScatterWeightsTheSegments) {
  const auto curve = measured_curve(100e3);
  // Two replicates a = ±2 kPa and ±1e-4 about the measured curve: variance 2 a² each point.
  const double a = 2e3, b = 1e-4;
  sp::CurveSet start{100e3, {series_of(curve, a, b), series_of(curve, -a, -b)}};
  const auto noise = sp::estimate_noise({curve}, {start}, 0.02);
  ASSERT_EQ(noise.replicates, 2u);
  const auto* pre = noise.find(100e3, bondlab::campaign::TriaxialSegment::pre_peak);
  ASSERT_NE(pre, nullptr);
  EXPECT_NEAR(pre->replicate_q, std::sqrt(2.0) * a, 1e-6 * a);
  EXPECT_NEAR(pre->replicate_volumetric, std::sqrt(2.0) * b, 1e-9 * b);
  EXPECT_NEAR(pre->floor_q, 0.005 * 100e3, 1e-9);
  // The measured curve is piecewise linear: its second differences vanish but at the kink of the
  // peak, q(1.9 %) − 2 q(2 %) + q(2.1 %) = (0.95 − 2 + 0.995) σ3 = −0.055 σ3, over 48 differences; ε_v is a
  // straight line.
  EXPECT_NEAR(pre->measurement_q, 0.055 * 100e3 / std::sqrt(6.0 * 48.0), 1e-6);
  EXPECT_NEAR(pre->measurement_volumetric, 0.0, 1e-12);
  const double v = pre->replicate_q * pre->replicate_q * 1.5 + pre->measurement_q * pre->measurement_q +
                   pre->floor_q * pre->floor_q;
  EXPECT_NEAR(pre->total_q, std::sqrt(v), 1e-9 * std::sqrt(v));

  // The model's mean is the replicates' mean: the measured curve itself, misfit 0.
  const auto exact = sp::misfit({curve}, {start}, noise, 0.02);
  EXPECT_NEAR(exact.objective, 0.0, 1e-18);
  EXPECT_EQ(exact.terms, 2u * 4u);  // q and eps_v in the four segments
  // A model offset by d in q: every segment's z²_q is d² / V, its rmse d.
  const double d = 3e3;
  sp::CurveSet off{100e3, {series_of(curve, d + a, 0.0), series_of(curve, d - a, 0.0)}};
  const auto m = sp::misfit({curve}, {off}, noise, 0.02);
  double sum = 0.0;
  for (const auto& s : m.segments) {
    EXPECT_NEAR(s.rmse_q, d, 1e-6 * d) << to_string(s.segment);
    if (s.segment == bondlab::campaign::TriaxialSegment::all) continue;
    const auto* t = noise.find(100e3, s.segment);
    ASSERT_NE(t, nullptr);
    EXPECT_NEAR(s.z2_q, d * d / (t->total_q * t->total_q), 1e-9) << to_string(s.segment);
    sum += s.z2_q + s.z2_volumetric;
  }
  EXPECT_NEAR(m.objective, sum, 1e-12 * sum);
}

// Replicates stop at the first step past the end strain, so they end a little apart, and before or
// after the measured curve's last point: that point is read at their last records, not dropped
// (which gave a model fewer z² terms than another and objectives that do not compare); a point a
// whole record interval past a replicate's end is beyond it.
TEST(SpecimenMisfit, ReplicatesEndingAStepApartKeepTheMeasuredCurvesLastPoint) {
  auto curve = measured_curve(100e3);  // records every 0.001, the last at 0.05
  auto early = series_of(curve, 0.0, 0.0), late = series_of(curve, 0.0, 0.0);
  early.back().axial_strain -= 1e-7;
  late.back().axial_strain += 1e-7;
  const sp::CurveSet model{100e3, {early, late}};
  const auto noise = sp::estimate_noise({curve}, {model}, 0.02);
  const auto all = [](const sp::Misfit& m) {
    for (const auto& s : m.segments)
      if (s.segment == cp::TriaxialSegment::all) return s.points;
    return std::size_t{0};
  };
  EXPECT_EQ(all(sp::misfit({curve}, {model}, noise, 0.02)), curve.q.size());
  EXPECT_EQ(cp::compare_with_measured(curve, early, 0.02).back().points, curve.q.size());
  // A measured point one record interval past the replicates' end is not read.
  curve.axial_strain.push_back(0.051);
  curve.q.push_back(curve.q.back());
  curve.volumetric_strain.push_back(curve.volumetric_strain.back());
  EXPECT_EQ(all(sp::misfit({curve}, {model}, noise, 0.02)), curve.q.size() - 1);
  EXPECT_EQ(cp::compare_with_measured(curve, early, 0.02).back().points, curve.q.size() - 1);
  EXPECT_LT(cp::series_reach(early), 0.0501);
  EXPECT_GT(cp::series_reach(early), 0.05);
}

// The Rosenbrock function in the unit box, as a pagmo problem that records its calls.
struct Recorded {
  std::shared_ptr<std::vector<std::pair<std::vector<double>, double>>> calls;
  [[nodiscard]] pagmo::vector_double fitness(const pagmo::vector_double& u) const {
    const double x = 4 * u[0] - 2, y = 4 * u[1] - 2;
    const double f = (1 - x) * (1 - x) + 100 * (y - x * x) * (y - x * x);
    calls->emplace_back(u, f);
    return {f};
  }
  [[nodiscard]] std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {{0.0, 0.0}, {1.0, 1.0}};
  }
};

TEST(SpecimenSearch, ReplayingTheRecordAsksForWhatTheUninterruptedSearchEvaluated) {
  // The uninterrupted search: CMA-ES for 5 generations on an analytic function, every call recorded.
  const int population = 6, generations = 5;
  const unsigned seed = 7;
  std::vector<std::vector<double>> zero{{0.5, 0.5}};
  std::mt19937_64 engine(3);
  while (zero.size() < population)
    zero.push_back(
        {static_cast<double>(engine() >> 11) * 0x1.0p-53, static_cast<double>(engine() >> 11) * 0x1.0p-53});
  auto calls = std::make_shared<std::vector<std::pair<std::vector<double>, double>>>();
  pagmo::population pop{pagmo::problem{Recorded{calls}}, 0u, seed};
  for (const auto& u : zero) pop.push_back(u);
  (void)pagmo::cmaes(generations, -1, -1, -1, -1, 0.3, 0.0, 0.0, false, true, seed).evolve(pop);
  ASSERT_EQ(calls->size(), static_cast<std::size_t>(population * (generations + 1)));
  // Generation by generation, from the record of the earlier ones, whatever fitness the asked points get.
  for (int g = 1; g <= generations; ++g) {
    const std::vector<std::pair<std::vector<double>, double>> record(calls->begin(),
                                                                     calls->begin() + population * g);
    for (const double placeholder : {0.0, 1e30}) {
      const auto asked = sp::asked_candidates(2, population, seed, 0.3, zero, record, g, placeholder);
      ASSERT_EQ(asked.size(), static_cast<std::size_t>(population)) << "generation " << g;
      for (int k = 0; k < population; ++k)
        EXPECT_EQ(asked[k], (*calls)[population * g + k].first) << "generation " << g << " candidate " << k;
    }
  }
}

TEST(SpecimenUncertainty, AQuadraticObjectiveGivesItsMinimumAndCovariance) {
  // J(u) = 10 + (u − u0)ᵀ A (u − u0): H = 2A, covariance 2 H⁻¹ = A⁻¹ (in the unit box).
  sp::SpecimenSetup setup;
  setup.free = {sp::parse_free_parameter("rtb=0kN:2kN"), sp::parse_free_parameter("contact.mu=0.2:0.8")};
  const double a11 = 400, a22 = 900, a12 = -300;  // positive definite
  const std::vector<double> u0{0.4, 0.55};
  sp::FitResult fit;
  std::mt19937_64 engine(11);
  for (int k = 0; k < 40; ++k) {
    sp::Evaluation e;
    e.generation = k / 8;
    e.ok = true;
    e.unit = {u0[0] + 0.2 * (static_cast<double>(engine() >> 11) * 0x1.0p-53 - 0.5),
              u0[1] + 0.2 * (static_cast<double>(engine() >> 11) * 0x1.0p-53 - 0.5)};
    const double x = e.unit[0] - u0[0], y = e.unit[1] - u0[1];
    e.fitness = 10 + a11 * x * x + 2 * a12 * x * y + a22 * y * y;
    e.misfit.terms = 24;
    fit.evaluations.push_back(e);
  }
  for (std::size_t k = 0; k < fit.evaluations.size(); ++k)
    if (fit.evaluations[k].fitness < fit.evaluations[fit.best].fitness) fit.best = k;
  const auto est = sp::estimate_parameters(setup, fit);
  ASSERT_TRUE(est.interval) << est.method;
  EXPECT_EQ(est.estimate_from, "minimum of the quadratic");
  EXPECT_NEAR(est.value[0], 0.4 * 2000.0, 1e-6);
  EXPECT_NEAR(est.value[1], 0.2 + 0.55 * 0.6, 1e-9);
  EXPECT_DOUBLE_EQ(est.scale, 1.0);  // J* = 10 < 22 degrees of freedom
  const double det = a11 * a22 - a12 * a12;
  EXPECT_NEAR(est.sd[0], std::sqrt(a22 / det) * 2000.0, 1e-6);
  EXPECT_NEAR(est.sd[1], std::sqrt(a11 / det) * 0.6, 1e-9);
  EXPECT_NEAR(est.correlation[0][1], -a12 / std::sqrt(a11 * a22), 1e-9);
  EXPECT_NEAR(est.high95[0] - est.value[0], 1.959963984540054 * est.sd[0], 1e-9);
}

}  // namespace
