// Paper, Section 3.2: "The same bond strength was assigned to all the contacts ... the bond
// strength caused by methane hydrate in HBS is hardly the same at different contacts." Each bond's
// strengths (R_tb, R_s0, R_cb and the peak moment M_b) are one factor times the law's, drawn once
// when the bond forms, with mean 1: lognormal with a coefficient of variation, or Weibull with a
// modulus (the usual model of brittle strength). The draw is a function of the seed and of the
// contact's identity (the DEM's pair, the rod test's specimen) alone, so it is the same whatever
// the order in which bonds form and on any number of threads. Identity 0 is the nominal bond, with
// the law's strengths: a rod test of the law is of its mean specimen unless it asks for others
// (rodtest --specimens N draws specimens 1 to N).
#include <cmath>
#include <cstdint>

#include "bondlab/common/distributions.hpp"
#include "builtin.hpp"

namespace bondlab::contactlaw::builtin {
namespace {

// SplitMix64's finaliser: a bijective mix of 64 bits.
std::uint64_t mix(std::uint64_t z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

// A uniform in (0, 1) that depends on (seed, contact) alone: 53 bits, centred in their interval.
double uniform(std::uint64_t seed, std::uint64_t contact) {
  const std::uint64_t bits = mix(mix(seed + 0x9e3779b97f4a7c15ULL) ^ (contact * 0xd1b54a32d192ed03ULL + 1));
  return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53;
}

class StrengthScatter final : public Effect {
 public:
  StrengthScatter()
      : Effect("strength_scatter",
               "every bond's strengths are the law's times one factor of mean 1, drawn when the bond forms "
               "(lognormal with cv, or Weibull with a modulus)") {
    distribution_ = parameter(
        {"distribution", "", 0.0, 1.0, 0.0, 0.0, "the factor's distribution", {"lognormal", "weibull"}});
    cv_ = parameter({"cv", "", 0.0, 3.0, 0.0, 0.3, "coefficient of variation of the lognormal factor"});
    modulus_ =
        parameter({"modulus", "", 0.0, 200.0, 0.0, 0.0, "Weibull modulus of the factor (> 0 for weibull)"});
    seed_ = parameter({"seed", "", 0.0, 9007199254740992.0, 1.0, 1.0, "seed of the draws (an integer)"});
    factor_ = history({"factor", "", 1.0, "this bond's strengths over the law's"});
    acts_on(TestType::shear, CurveBranch::peak);
    acts_on(TestType::tension, CurveBranch::peak);
    scales_bond_strength();
    not_a_fit_candidate();  // one specimen's curve says nothing of a scatter between bonds
  }

  std::string check(const EffectValues& v) const override {
    if (v[seed_] != std::floor(v[seed_])) return "seed must be an integer";
    if (weibull(v) && !(v[modulus_] > 0.0)) return "modulus must be > 0 for distribution = \"weibull\"";
    if (!weibull(v) && v[modulus_] != 0.0)
      return "modulus is for distribution = \"weibull\"; use cv with lognormal";
    if (weibull(v) && v[cv_] != 0.0)
      return "cv is for distribution = \"lognormal\"; use modulus with weibull";
    return "";
  }

  void on_bond_formed(const BondFormation& at, const OwnMutable& own) const override {
    // Contact 0 is the nominal bond: the law's own strengths (the rod driver's default specimen;
    // the DEM's pairs are never 0). Every other identity draws.
    if (at.contact == 0) return;
    const auto& v = own.values;
    const double u = uniform(static_cast<std::uint64_t>(v[seed_]), at.contact);
    if (weibull(v)) {
      own.history[factor_] =
          distributions::quantile(distributions::weibull_with_mean_and_modulus(1.0, v[modulus_]), u);
    } else if (v[cv_] > 0.0) {
      own.history[factor_] =
          distributions::quantile(distributions::lognormal_with_mean_and_cv(1.0, v[cv_]), u);
    }
  }
  double strength_factor(const Own& own) const override { return own.history[factor_]; }

 private:
  [[nodiscard]] bool weibull(const EffectValues& v) const { return v[distribution_] == 1.0; }
  ParameterSlot distribution_, cv_, modulus_, seed_;
  HistorySlot factor_;
};
}  // namespace
std::unique_ptr<const Effect> strength_scatter() { return make_effect<StrengthScatter>(); }
}  // namespace bondlab::contactlaw::builtin
