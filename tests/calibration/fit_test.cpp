// Curve analysis, noise estimate and the staged + joint fit: recovery of the paper's values from
// dataset (a), interval coverage over seeds, odd but valid data, and a model that relies on the
// generic (simulation-based) peak.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>

#include "bondlab/calibration/bootstrap.hpp"
#include "bondlab/calibration/calibrate.hpp"
#include "bondlab/calibration/envelope_fit.hpp"
#include "bondlab/calibration/noise.hpp"
#include "bondlab/calibration/random.hpp"
#include "bondlab/calibration/segments.hpp"
#include "bondlab/calibration/synthetic.hpp"
#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/envelope.hpp"
#include "bondlab/contactlaw/paper_values.hpp"

namespace cal = bondlab::calibration;
namespace cl = bondlab::contactlaw;
namespace paper = bondlab::paper;

namespace {

double relative_error(double value, double truth) { return std::fabs(value - truth) / std::fabs(truth); }

const cal::MeasuredTest& find(const cal::Dataset& data, const std::string& id) {
  return data.tests.at(data.find(id));
}

TEST(CalibrationNoise, EstimatesTheNoiseOfAKinkedCurve) {
  cl::RodCurve curve;
  cal::SplitMix64 rng(7);
  for (int i = 0; i < 400; ++i) {
    const double u = 1e-6 * i;
    curve.displacement.push_back(u);
    const double clean = i < 200 ? 1e8 * u : (i < 210 ? 0.0 : 300.0);  // a drop and a step
    curve.force.push_back(clean + 12.0 * rng.normal());
  }
  EXPECT_NEAR(cal::estimate_noise(curve), 12.0, 1.5);
  for (double& f : curve.force) f = std::round(f);  // still fine when quantised
  EXPECT_NEAR(cal::estimate_noise(curve), 12.0, 1.5);
}

TEST(CalibrationSegments, FindsTheBranchesUnderNoise) {
  cal::SyntheticOptions options;
  options.seed = 11;
  const auto data = cal::make_base_dataset(options);
  const auto& shear = find(data, "S4kN-a");
  const auto s = cal::analyse_curve(shear.curve);
  ASSERT_TRUE(s.has_peak);
  EXPECT_TRUE(s.brittle);
  EXPECT_TRUE(s.has_residual);
  // The peak sample is the last one before the drop.
  EXPECT_GT(shear.curve.force[s.peak_index] - shear.curve.force[s.peak_index + 1], 2000.0);
  EXPECT_EQ(s.pre_peak.begin, 0u);
  EXPECT_EQ(s.pre_peak.end, s.peak.begin);
  EXPECT_EQ(s.residual.end, shear.size());
  EXPECT_GT(s.residual.size(), shear.size() / 2);
  EXPECT_EQ(s.branch_at(0), bondlab::contactlaw::CurveBranch::pre_peak);
  EXPECT_EQ(s.branch_at(shear.size() - 1), bondlab::contactlaw::CurveBranch::residual);
  // Base-law compression shows no crushing (crushing keeps k_c): one elastic branch.
  const auto c = cal::analyse_curve(find(data, "C-a").curve);
  EXPECT_FALSE(c.has_peak);
  EXPECT_EQ(c.elastic.size(), find(data, "C-a").size());
  EXPECT_TRUE(c.post_crush.empty());
  // Paper-like compression: the stiffness drop after crushing is found near R_cb.
  const auto b = cal::make_paper_like_dataset(options);
  const auto& bc = find(b, "C-a");
  const auto cb = cal::analyse_curve(bc.curve);
  ASSERT_TRUE(cb.has_peak);
  EXPECT_FALSE(cb.post_crush.empty());
  EXPECT_NEAR(bc.curve.force[cb.peak_index], paper::eq1_R_cb, 0.08 * paper::eq1_R_cb);
  EXPECT_EQ(cb.branches().back().kind, bondlab::contactlaw::CurveBranch::post_crush);
  // Paper-like shear under F_n > 0: softening (post_peak) between peak and plateau.
  const auto bs = cal::analyse_curve(find(b, "S6kN-a").curve);
  EXPECT_TRUE(bs.has_peak);
  EXPECT_FALSE(bs.brittle);
  EXPECT_GT(bs.post_peak.size(), 3u);
  EXPECT_TRUE(bs.has_residual);
}

TEST(CalibrationRecovery, NoiseFreeDataGiveThePaperValues) {
  cal::SyntheticOptions options;
  options.noise_free = true;
  const auto data = cal::make_base_dataset(options);
  const auto result = cal::calibrate(data);
  ASSERT_TRUE(result.joint.converged) << result.joint.message;
  // The true parameters make every residual zero, so the fit ends on them to the joint fit's
  // parameter tolerance (Ceres, 1e-8 relative); ten times that is the bound.
  constexpr double kTolerance = 1e-7;
  const auto& p = result.parameters;
  EXPECT_LT(relative_error(p.R_s0, paper::eq1_R_s0), kTolerance);
  EXPECT_LT(relative_error(p.m, paper::eq1_m), kTolerance);
  EXPECT_LT(relative_error(p.n, paper::eq1_n), kTolerance);
  EXPECT_LT(relative_error(p.R_tb, paper::eq1_R_tb), kTolerance);
  EXPECT_LT(relative_error(p.mu, paper::eq1_mu), kTolerance);
  EXPECT_LT(relative_error(p.k_t, paper::rod_k_t), kTolerance);
  EXPECT_LT(relative_error(p.k_c, paper::rod_k_c), kTolerance);
  EXPECT_LT(relative_error(p.k_s, paper::rod_k_s), kTolerance);
  // Base-law compression curves carry no trace of R_cb: held at the default and flagged.
  const auto& rcb = result.uncertainty.parameters[result.joint.index("R_cb")];
  EXPECT_FALSE(rcb.identified);
  EXPECT_FALSE(rcb.standard_error.has_value());
  EXPECT_NE(rcb.note.find("not identified"), std::string::npos);
  // The fitted law reproduces every sample to 1 mN but the one the generator records at the failure
  // instant (a logger triggered by the drop), which lies on the jump: k·u equals the strength to
  // rounding, and the law on the grid may fall on either side. Such a sample must be the test's
  // peak, and the fitted law just before it (u less one part in 10^12) must give it to 1 mN.
  const cl::BondLaw law(p);
  for (const auto& test : data.tests) {
    const auto& u = test.curve.displacement;
    const auto& f = test.curve.force;
    const auto model = cl::simulate_curve(law, test.type(), test.normal_force(), u);
    const double peak = *std::max_element(f.begin(), f.end());
    int off = 0;
    for (std::size_t k = 0; k < model.size(); ++k) {
      if (std::fabs(model[k] - f[k]) <= 1e-3) continue;
      ++off;
      SCOPED_TRACE(test.id() + " sample " + std::to_string(k));
      EXPECT_EQ(f[k], peak);
      auto before = std::vector<double>(u.begin(), u.begin() + static_cast<std::ptrdiff_t>(k) + 1);
      before.back() *= 1.0 - 1e-12;
      const auto approach = cl::simulate_curve(law, test.type(), test.normal_force(), before);
      EXPECT_NEAR(approach.back(), f[k], 1e-3 + 1e-12 * f[k]);
    }
    EXPECT_LE(off, 1) << test.id();
  }
}

TEST(CalibrationRecovery, JointFitMovesStrengthsOnlyWithPeakFeatures) {
  // Started 5 % off, the strengths come back with peak features and stay put without: the curve
  // residuals of a brittle law carry no gradient for them.
  cal::SyntheticOptions options;
  options.noise_free = true;
  const auto data = cal::make_base_dataset(options);
  const auto analysed = cal::analyse_dataset(data);
  auto start = cl::paper_rod();
  start.R_tb *= 1.05;
  start.R_s0 *= 0.95;
  cal::BaseLawModel model(start);
  model.fix("R_cb", start.R_cb);
  const auto with = cal::fit_joint(model, data, analysed);
  EXPECT_LT(relative_error(with.value("R_tb"), paper::eq1_R_tb), 1e-3);
  EXPECT_LT(relative_error(with.value("R_s0"), paper::eq1_R_s0), 1e-3);
  cal::JointFitOptions without_options;
  without_options.peak_features = false;
  const auto without = cal::fit_joint(model, data, analysed, without_options);
  EXPECT_GT(relative_error(without.value("R_tb"), paper::eq1_R_tb), 0.04);
}

// The fewest of `trials` independent 95 % intervals that cover their truth with a probability
// above `alpha` (the binomial lower tail): fewer is evidence at level alpha that the intervals are
// too short.
int fewest_covering(int trials, double nominal, double alpha) {
  double tail = 0.0;
  for (int k = 0; k <= trials; ++k) {
    tail += std::exp(std::lgamma(trials + 1.0) - std::lgamma(k + 1.0) - std::lgamma(trials - k + 1.0) +
                     k * std::log(nominal) + (trials - k) * std::log1p(-nominal));
    if (tail > alpha) return k;
  }
  return trials;
}

TEST(CalibrationRecovery, IntervalsCoverTheTruthAtAboutTheNominalRate) {
  const std::pair<const char*, double> truth[] = {
      {"R_s0", paper::eq1_R_s0}, {"m", paper::eq1_m},     {"n", paper::eq1_n},     {"R_tb", paper::eq1_R_tb},
      {"mu", paper::eq1_mu},     {"k_t", paper::rod_k_t}, {"k_c", paper::rod_k_c}, {"k_s", paper::rod_k_s}};
  std::map<std::string, int> covered;
  // 100 independent datasets: enough that a coverage of 80 % instead of 95 % fails (87 % of the time).
  constexpr int kSeeds = 100;
  for (int seed = 1; seed <= kSeeds; ++seed) {
    cal::SyntheticOptions options;
    options.seed = static_cast<std::uint64_t>(seed);
    const auto result = cal::calibrate(cal::make_base_dataset(options));
    ASSERT_TRUE(result.joint.converged) << "seed " << seed;
    for (const auto& [name, value] : truth) {
      const auto& e = result.uncertainty.parameters[result.joint.index(name)];
      if (e.ci95_low && *e.ci95_low <= value && value <= *e.ci95_high) ++covered[name];
    }
  }
  int all = 0;
  for (const auto& [name, value] : truth) all += covered[name];
  std::printf("95 %% interval coverage over %d seeds: %.3f of all;", kSeeds, all / (8.0 * kSeeds));
  for (const auto& [name, value] : truth) std::printf(" %s %d/%d", name, covered[name], kSeeds);
  std::printf("\n");
  // Each parameter's count against the binomial tail of nominal 95 % intervals, at 1e-3 shared by
  // the eight parameters (85 of 100).
  const int fewest = fewest_covering(kSeeds, 0.95, 1e-3 / 8.0);
  EXPECT_EQ(fewest, 85);  // P(X <= 84) = 3.7e-5 <= 1.25e-4 < P(X <= 85) for X ~ Binomial(100, 0.95)
  for (const auto& [name, value] : truth) EXPECT_GE(covered[name], fewest) << name;
}

TEST(CalibrationRecovery, NamesTheStrongMNCorrelation) {
  cal::SyntheticOptions options;
  options.seed = 5;
  const auto result = cal::calibrate(cal::make_base_dataset(options));
  ASSERT_FALSE(result.uncertainty.strongly_correlated.empty());
  const auto& top = result.uncertainty.strongly_correlated.front();
  EXPECT_TRUE((top.first == "m" && top.second == "n") || (top.first == "n" && top.second == "m"));
  EXPECT_LT(top.correlation, -0.9);
}

// The profile interval of n on the shear peaks: it holds the peaks-only optimum, its ends raise the
// sum of squares by t² times the residual variance (they are found by bisection), and on the curved
// m–n ridge it is not the symmetric value ± t·stderr.
TEST(CalibrationUncertainty, ProfileIntervalOfNFollowsTheRidge) {
  auto options = cal::lab_like_options("specimen-scatter", 1039);
  const auto result = cal::calibrate(cal::make_base_dataset(options));
  const auto& peaks = result.staged.shear_peaks;
  ASSERT_GE(peaks.size(), 10u);
  const std::array<double, 3> estimate{result.joint.value("R_s0"), result.joint.value("m"),
                                       result.joint.value("n")};
  const double R_tb = result.joint.value("R_tb");
  const double mu = result.joint.value("mu");
  const auto profile = cal::envelope_profile_interval(peaks, R_tb, mu, estimate, 2, 1e3);
  ASSERT_TRUE(profile);
  EXPECT_LT(profile->low, estimate[2]);
  EXPECT_GT(profile->high, estimate[2]);
  EXPECT_GT(profile->low, 0.0);
  EXPECT_LE(profile->high, 1.0);
  // Asymmetric about the estimate by more than a tenth of its width: a banana, not an ellipse.
  const double below = estimate[2] - profile->low;
  const double above = profile->high - estimate[2];
  EXPECT_GT(std::fabs(above - below), 0.1 * (above + below));
  // The reported interval of n holds the profile one (it is widened to it where it was shorter).
  for (const auto& p : result.uncertainty.parameters) {
    if (p.name != "n" || !p.ci95_low) continue;
    EXPECT_LE(*p.ci95_low, profile->low + 1e-12);
    EXPECT_GE(*p.ci95_high, profile->high - 1e-12);
  }
  // Three peaks identify nothing beyond the fit itself.
  EXPECT_FALSE(
      cal::envelope_profile_interval({peaks.begin(), peaks.begin() + 3}, R_tb, mu, estimate, 2, 1e3));
}

// Two compression specimens whose slopes agree to 0.014 % by chance while their mean is 0.23 % off the
// truth (seed 1009): the interval of k_c comes from the specimens' stiffness scatter pooled over
// every test type, and holds the truth.
TEST(CalibrationUncertainty, StiffnessIntervalUsesThePooledSpecimenScatter) {
  auto options = cal::lab_like_options("specimen-scatter", 1009);
  const auto result = cal::calibrate(cal::make_base_dataset(options));
  bool seen = false;
  for (const auto& p : result.uncertainty.parameters) {
    if (p.name != "k_c") continue;
    seen = true;
    ASSERT_TRUE(p.ci95_low && p.ci95_high);
    EXPECT_LE(*p.ci95_low, options.law.k_c);
    EXPECT_GE(*p.ci95_high, options.law.k_c);
    EXPECT_NE(p.note.find("pooled"), std::string::npos) << p.note;
    // ... and no wider than that scatter (1 % per specimen, two specimens) makes it: a few per cent.
    EXPECT_LT(*p.ci95_high - *p.ci95_low, 0.06 * p.value);
  }
  EXPECT_TRUE(seen);
}

TEST(CalibrationRecovery, FixingMGivesTheEq2Form) {
  cal::SyntheticOptions options;
  options.seed = 2;
  cal::CalibrationOptions fit;
  fit.fix["m"] = 1.0;
  const auto result = cal::calibrate(cal::make_base_dataset(options), fit);
  EXPECT_EQ(result.parameters.m, 1.0);
  EXPECT_TRUE(result.uncertainty.parameters[result.joint.index("m")].fixed);
  EXPECT_LT(relative_error(result.parameters.n, paper::eq1_n), 0.1);
  EXPECT_EQ(result.joint.free_count, 7u);  // 9 minus m minus R_cb
}

TEST(CalibrationRecovery, TiesRs0ToRtbAsInEq2) {
  cal::SyntheticOptions options;
  options.seed = 2;
  cal::CalibrationOptions fit;
  fit.fix["m"] = 1.0;
  fit.tie["R_s0"] = {"R_tb", paper::eq2_R_s0_over_R_tb};
  const auto result = cal::calibrate(cal::make_base_dataset(options), fit);
  ASSERT_TRUE(result.joint.converged);
  EXPECT_NEAR(result.parameters.R_s0 / result.parameters.R_tb, 1.66, 1e-12);
  EXPECT_EQ(result.joint.free_count, 6u);  // m, R_cb held; R_s0 follows R_tb
  const auto& e = result.uncertainty.parameters[result.joint.index("R_s0")];
  const auto& tb = result.uncertainty.parameters[result.joint.index("R_tb")];
  ASSERT_TRUE(e.standard_error && tb.standard_error);
  EXPECT_NEAR(*e.standard_error, 1.66 * *tb.standard_error, 1e-9 * *e.standard_error);
  // The paper's rod values happen to satisfy Eq. 2 closely (3.5 / 2.1 = 1.667), so n comes back.
  EXPECT_LT(relative_error(result.parameters.n, paper::eq1_n), 0.05);
}

TEST(CalibrationRobustness, MissingTestsHoldWhatTheyWouldIdentify) {
  cal::SyntheticOptions options;
  options.seed = 3;
  const auto full = cal::make_base_dataset(options);
  cal::Dataset no_tension_no_compression;
  cal::Dataset one_shear_level;
  for (const auto& test : full.tests) {
    if (test.type() == cl::TestType::shear) no_tension_no_compression.tests.push_back(test);
    if (test.type() != cl::TestType::shear || test.normal_force() == 4000.0)
      one_shear_level.tests.push_back(test);
  }
  const auto a = cal::calibrate(no_tension_no_compression);
  EXPECT_TRUE(a.joint.converged);
  for (const char* name : {"k_t", "k_c", "R_tb", "R_cb"}) {
    const auto& e = a.uncertainty.parameters[a.joint.index(name)];
    EXPECT_FALSE(e.identified) << name;
    EXPECT_TRUE(e.fixed) << name;
    EXPECT_NE(e.note.find("no "), std::string::npos) << name << ": " << e.note;
  }
  EXPECT_DOUBLE_EQ(a.parameters.R_tb, paper::eq1_R_tb);  // the documented default
  const auto b = cal::calibrate(one_shear_level);
  EXPECT_TRUE(b.joint.converged);
  EXPECT_TRUE(b.uncertainty.parameters[b.joint.index("m")].fixed);
  EXPECT_TRUE(b.uncertainty.parameters[b.joint.index("n")].fixed);
  EXPECT_LT(relative_error(b.parameters.R_s0, paper::eq1_R_s0), 0.1);
}

TEST(CalibrationRobustness, AParameterOnABoundIsNotIdentified) {
  // A flat envelope (m = 0: the peak does not grow with F_n) puts m on its lower bound; n then has
  // no effect at all. Both must be flagged, with no standard error, and the fit must still work.
  cal::SyntheticOptions options;
  options.law.m = 0.0;
  options.noise_free = true;
  const auto result = cal::calibrate(cal::make_base_dataset(options));
  ASSERT_TRUE(result.joint.converged);
  const auto& m = result.uncertainty.parameters[result.joint.index("m")];
  const auto& n = result.uncertainty.parameters[result.joint.index("n")];
  EXPECT_TRUE(m.at_bound);
  EXPECT_FALSE(m.identified);
  EXPECT_FALSE(m.standard_error.has_value());
  EXPECT_NE(m.note.find("bound"), std::string::npos) << m.note;
  EXPECT_FALSE(n.identified);
  EXPECT_LT(relative_error(result.parameters.R_s0, paper::eq1_R_s0), 1e-3);
  EXPECT_TRUE(result.uncertainty.parameters[result.joint.index("R_s0")].identified);
}

TEST(CalibrationRobustness, OtherValuesAndNoiseLevels) {
  cal::SyntheticOptions options;
  options.law = cl::paper_rod();
  options.law.k_s = 9e7;
  options.law.R_s0 = 2500.0;
  options.law.n = 0.4;
  options.law.mu = 0.35;
  options.noise_absolute = 20.0;
  options.noise_relative = 0.01;
  options.samples_per_test = 200;
  options.seed = 9;
  const auto result = cal::calibrate(cal::make_base_dataset(options));
  ASSERT_TRUE(result.joint.converged);
  EXPECT_LT(relative_error(result.parameters.k_s, 9e7), 0.03);
  EXPECT_LT(relative_error(result.parameters.mu, 0.35), 0.03);
  EXPECT_LT(relative_error(result.parameters.R_s0, 2500.0), 0.05);
  // The envelope at 8 kN is well determined even where m and n trade off.
  EXPECT_LT(relative_error(cl::peak_shear_strength(result.parameters, 8000.0),
                           cl::peak_shear_strength(options.law, 8000.0)),
            0.03);
}

// A model that does not override peak_force: the generic, simulation-based peak must do.
class PlainLawModel final : public cal::LawModel {
 public:
  explicit PlainLawModel(const cl::BondParameters& p) : LawModel(cal::base_parameter_specs(p)) {}
  std::vector<double> simulate(std::span<const double> theta, const cal::MeasuredTest& test) const override {
    const cl::BondLaw law(cal::to_bond_parameters(theta));
    return cl::simulate_curve(law, test.type(), test.normal_force(), test.curve.displacement);
  }
};

TEST(CalibrationGenericModel, SimulatedPeakMatchesTheClosedForm) {
  cal::SyntheticOptions options;
  options.seed = 4;
  const auto data = cal::make_base_dataset(options);
  const auto staged = cal::staged_fit(data, {});
  const auto base = cal::make_base_model(staged, {});
  PlainLawModel plain(staged.parameters);
  for (const auto& spec : base.parameters()) {
    if (spec.fixed) plain.fix(spec.name, spec.initial);
  }
  const auto theta = base.initial_values();
  for (const auto& test : data.tests) {
    if (test.type() == cl::TestType::compression) continue;
    const auto closed = base.peak_force(theta, test);
    const auto simulated = plain.peak_force(theta, test);
    ASSERT_TRUE(closed && simulated) << test.id();
    EXPECT_NEAR(*simulated, *closed, 1e-6 * *closed) << test.id();
  }
  const auto a = cal::fit_joint(base, data, staged.tests);
  const auto b = cal::fit_joint(plain, data, staged.tests);
  for (const char* name : {"R_tb", "R_s0", "m", "n", "mu", "k_s"}) {
    EXPECT_NEAR(b.value(name), a.value(name), 0.02 * std::fabs(a.value(name)) + 1e-3) << name;
  }
  EXPECT_EQ(a.free_count, b.free_count);
  EXPECT_NEAR(a.aic, b.aic, 1e-3 * std::fabs(a.aic));
}

TEST(CalibrationJointFit, ReportsLikelihoodAndResiduals) {
  cal::SyntheticOptions options;
  options.seed = 6;
  const auto data = cal::make_base_dataset(options);
  const auto result = cal::calibrate(data);
  const auto& j = result.joint;
  EXPECT_EQ(j.sample_count, data.sample_count());
  ASSERT_EQ(j.tests.size(), data.tests.size());
  // Residuals: measured minus the fitted law's curve, at every sample of every test.
  const cl::BondLaw law(result.parameters);
  double weighted = 0.0, log_sigma = 0.0, squares = 0.0;
  for (std::size_t t = 0; t < data.tests.size(); ++t) {
    const auto& test = data.tests[t];
    const auto& fit = j.tests[t];
    SCOPED_TRACE(test.id());
    EXPECT_EQ(fit.test_id, test.id());
    ASSERT_EQ(fit.residual.size(), test.size());
    const auto model = cl::simulate_curve(law, test.type(), test.normal_force(), test.curve.displacement);
    for (std::size_t i = 0; i < test.size(); ++i) {
      EXPECT_NEAR(fit.residual[i], test.curve.force[i] - model[i], 1e-6 * (1.0 + std::fabs(model[i])));
      weighted += std::pow(fit.residual[i] / fit.sigma, 2);
      log_sigma += std::log(fit.sigma);
      squares += fit.residual[i] * fit.residual[i];
    }
    // Each test is weighted by its own noise, estimated from its curve.
    EXPECT_NEAR(fit.sigma, cal::estimate_noise(test.curve), 1e-9 * fit.sigma);
  }
  const auto n = static_cast<double>(data.sample_count());
  EXPECT_NEAR(j.rmse, std::sqrt(squares / n), 1e-9 * j.rmse);
  // The Gaussian log-likelihood with σ_i = σ_test·ŝ, ŝ² = Σ(r/σ_test)²/n its maximum-likelihood
  // scale; k = the free parameters (those not held) + ŝ.
  const double s2 = weighted / n;
  const double log_likelihood = -0.5 * n * (std::log(2.0 * std::numbers::pi * s2) + 1.0) - log_sigma;
  double k = 1.0;
  for (const auto& spec : j.parameters) k += spec.fixed ? 0.0 : 1.0;
  EXPECT_EQ(static_cast<double>(j.free_count) + 1.0, k);
  EXPECT_NEAR(j.log_likelihood, log_likelihood, 1e-9 * std::fabs(log_likelihood));
  EXPECT_NEAR(j.aic, 2.0 * k - 2.0 * log_likelihood, 1e-9 * std::fabs(log_likelihood));
  EXPECT_NEAR(j.bic, k * std::log(n) - 2.0 * log_likelihood, 1e-9 * std::fabs(log_likelihood));
  // Curves are weighted by their own noise: the curve variance factor stays near 1 when the
  // data are base-law curves plus noise (specimen scatter raises it somewhat).
  EXPECT_GT(j.curve_scale, 0.8);
  EXPECT_LT(j.curve_scale, 3.0);
}

// Each replicate keeps the full-data fit's weights and solves once: the same resamples and values for a
// seed whatever the threads, and intervals close to those of replicates that re-estimate the weights.
TEST(CalibrationBootstrap, WarmStartedReplicatesAreReproducibleAndAgreeWithReweightedOnes) {
  cal::SyntheticOptions synthetic;
  synthetic.seed = 8;
  const auto data = cal::make_base_dataset(synthetic);
  cal::CalibrationOptions options;
  options.fix["m"] = 1.0;
  const auto full = cal::calibrate(data, options);
  auto model = cal::make_base_model(full.staged, options);
  for (std::size_t j = 0; j < model.size(); ++j)
    model.parameter(model.parameters()[j].name).initial = full.joint.values[j];
  auto warm = options.joint;
  warm.weights = full.joint.weights;
  ASSERT_EQ(warm.weights->robust.size(), data.tests.size());
  constexpr int kReplicates = 24;
  const auto one = cal::bootstrap_tests(model, data, full.staged.tests, kReplicates, 5, warm, 1);
  const auto three = cal::bootstrap_tests(model, data, full.staged.tests, kReplicates, 5, warm, 3);
  ASSERT_EQ(one.replicates, kReplicates);
  EXPECT_EQ(one.samples, three.samples);
  const auto other_seed = cal::bootstrap_tests(model, data, full.staged.tests, kReplicates, 6, warm, 2);
  EXPECT_NE(one.samples, other_seed.samples);
  const auto reweighted =
      cal::bootstrap_tests(model, data, full.staged.tests, kReplicates, 5, options.joint, 2);
  for (const char* name : {"k_s", "R_s0", "n", "R_tb"}) {
    const std::size_t i = full.joint.index(name);
    SCOPED_TRACE(name);
    EXPECT_GT(one.standard_error[i], 0.0);
    EXPECT_NEAR(one.standard_error[i], reweighted.standard_error[i], 0.3 * reweighted.standard_error[i]);
    EXPECT_NEAR(one.mean[i], reweighted.mean[i], 0.3 * reweighted.standard_error[i]);
  }
}

TEST(CalibrationBootstrap, ResamplesTests) {
  cal::SyntheticOptions options;
  options.seed = 8;
  cal::CalibrationOptions fit;
  fit.bootstrap = 20;
  const auto result = cal::calibrate(cal::make_base_dataset(options), fit);
  ASSERT_TRUE(result.bootstrap);
  EXPECT_GE(result.bootstrap->replicates, 18);
  const std::size_t i = result.joint.index("R_s0");
  EXPECT_GT(result.bootstrap->standard_error[i], 0.0);
  EXPECT_LE(result.bootstrap->ci95_low[i], result.bootstrap->ci95_high[i]);
  EXPECT_LT(result.bootstrap->standard_error[i], 0.05 * paper::eq1_R_s0);
  // Specimen-to-specimen stiffness scatter makes a curve's residuals correlated; the reported
  // standard error, at least the test-clustered one, accounts for it, and so does the resampling of
  // tests: the two agree (a covariance counting every sample as independent is several times smaller).
  const std::size_t k = result.joint.index("k_s");
  EXPECT_GT(result.bootstrap->standard_error[k], 0.6 * *result.joint.standard_error(k));
  EXPECT_LT(result.bootstrap->standard_error[k], 1.6 * *result.joint.standard_error(k));
}

}  // namespace
