#pragma once
// Which law a biaxial test runs, as its user chose it (`bondlab biaxial`, campaigns, the
// specimen-level fit): a law file as written (R_tb optionally replaced), or the paper's DEM law
// (Table 1, Eq. 2) at R_tb, optionally with the envelope shape of a calibrated rod law (R_s0/R_tb,
// m, n; the paper's step from Eq. 1 to Eq. 2). Each choice comes with a sentence saying where the
// law came from, recorded in every output.

#include <optional>
#include <string>
#include <utility>

#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/dem/config.hpp"

namespace bondlab::dem {

struct LawChoice {
  std::string law_file;        // a law file used as written (may be empty)
  std::optional<double> R_tb;  // R_tb [N]: replaces the file's, or makes the paper-dem law
  std::string envelope_from;   // a rod law whose envelope shape the paper-dem law takes (may be empty)
};

struct ChosenLaw {
  contactlaw::LawFile law;
  std::string origin;  // "law file x.toml (as written)", "paper-dem: ...", ...
};

// Throws InputError naming the option (--rtb, --envelope-from) or the file for a choice that
// cannot be made (no R_tb, a rod law without bond or with effects that would be lost), and for
// parameters outside their physical range.
[[nodiscard]] ChosenLaw choose_law(const LawChoice& choice, const Config& config);

}  // namespace bondlab::dem
