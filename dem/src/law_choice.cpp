#include "bondlab/dem/law_choice.hpp"

#include <fmt/printf.h>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/any_law.hpp"
#include "bondlab/dem/setup.hpp"

namespace bondlab::dem {
namespace {

namespace cl = bondlab::contactlaw;

ChosenLaw from_law_file(const LawChoice& c) {
  auto law = cl::read_law_file(c.law_file);
  (void)cl::make_law(law, c.law_file);  // its [effects] must all be known (exit 2 naming the one that is not)
  std::string origin = "law file " + c.law_file + " (as written";
  if (c.R_tb) {
    law.parameters.R_tb = *c.R_tb;
    cl::validate(law.parameters);
    origin += fmt::sprintf("; R_tb replaced by --rtb = %g N", *c.R_tb);
  }
  return {law, origin + ")"};
}

ChosenLaw with_rod_envelope(const LawChoice& c, cl::BondParameters p) {
  const auto rod = cl::read_law_file(c.envelope_from);
  if (!(rod.parameters.R_tb > 0.0)) {
    throw InputError({c.envelope_from, 0, 0},
                     "--envelope-from needs a bonded law (R_tb > 0) to take R_s0/R_tb from");
  }
  // The specimens' strength scatter the calibration measured goes with the envelope; any other
  // effect would be dropped: refuse rather than run another law.
  for (const auto& [name, values] : rod.effects) {
    if (name == "strength_scatter") continue;
    throw InputError(
        {c.envelope_from, 0, 0},
        "--envelope-from takes only R_s0/R_tb, m, n and the strength scatter; the file's effect " + name +
            " would be lost: use --law with a DEM law file that has it");
  }
  const double ratio = rod.parameters.R_s0 / rod.parameters.R_tb;
  p = with_envelope_shape(p, rod.parameters);
  const std::string text = fmt::sprintf(
      "envelope shape from %s (R_s0/R_tb = %.6g, m = %.6g, n = %.6g) with the DEM's stiffnesses "
      "(k_n %g N/m, k_s %g N/m), mu %g and R_tb = %g N (paper Eq. 1 -> Eq. 2)",
      c.envelope_from, ratio, p.m, p.n, p.k_c, p.k_s, p.mu, p.R_tb);
  cl::LawFile law{"dem-envelope-from-rod", text, p, {}, {{"envelope_from", c.envelope_from}}};
  if (rod.effects.count("strength_scatter")) {
    law.effects["strength_scatter"] = rod.effects.at("strength_scatter");
    law.description += " and the rods' strength scatter";
  }
  return {law, law.description};
}

ChosenLaw choose_unchecked(const LawChoice& c, const Config& config) {
  if (!c.law_file.empty()) return from_law_file(c);
  if (!c.R_tb)
    throw InputError("--rtb is required (0, 1kN or 2kN in the paper) unless --law gives the whole law");
  const auto p = dem_parameters(config, *c.R_tb);
  if (!c.envelope_from.empty()) return with_rod_envelope(c, p);
  cl::validate(p);
  const std::string text = fmt::sprintf(
      "paper-dem: Table 1 stiffnesses (k_n %g N/m, k_s %g N/m), mu %g, Eq. 2 envelope, R_tb = %g N", p.k_c,
      p.k_s, p.mu, p.R_tb);
  return {cl::LawFile{"paper-dem", text, p, {}, {}}, text};
}

}  // namespace

ChosenLaw choose_law(const LawChoice& choice, const Config& config) {
  auto chosen = choose_unchecked(choice, config);
  if (const auto problem = cl::implausible_parameters(chosen.law.parameters)) {
    throw InputError({choice.law_file.empty() ? "--rtb" : choice.law_file, 0, 0}, *problem);
  }
  return chosen;
}

}  // namespace bondlab::dem
