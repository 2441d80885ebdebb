#include "bondlab/contactlaw/test_type.hpp"

#include <array>
#include <utility>

namespace bondlab::contactlaw {
namespace {

constexpr std::array<std::pair<TestType, std::string_view>, 5> kTestNames{
    {{TestType::tension, "tension"},
     {TestType::compression, "compression"},
     {TestType::shear, "shear"},
     {TestType::torsion, "torsion"},
     {TestType::shear_torsion, "shear_torsion"}}};
constexpr std::array<std::pair<CurveBranch, std::string_view>, 7> kBranchNames{
    {{CurveBranch::pre_peak, "pre_peak"},
     {CurveBranch::peak, "peak"},
     {CurveBranch::post_peak, "post_peak"},
     {CurveBranch::residual, "residual"},
     {CurveBranch::elastic, "elastic"},
     {CurveBranch::post_crush, "post_crush"},
     {CurveBranch::envelope_peak, "envelope_peak"}}};

template <class Enum, std::size_t N>
std::string_view name_of(const std::array<std::pair<Enum, std::string_view>, N>& names, Enum value) {
  for (const auto& [v, name] : names)
    if (v == value) return name;
  return "unknown";
}
template <class Enum, std::size_t N>
std::optional<Enum> parse(const std::array<std::pair<Enum, std::string_view>, N>& names,
                          std::string_view text) {
  for (const auto& [v, name] : names)
    if (name == text) return v;
  return std::nullopt;
}

}  // namespace

std::string_view to_string(TestType type) { return name_of(kTestNames, type); }
std::optional<TestType> parse_test_type(std::string_view text) { return parse(kTestNames, text); }
std::string_view to_string(CurveBranch branch) { return name_of(kBranchNames, branch); }
std::optional<CurveBranch> parse_curve_branch(std::string_view text) { return parse(kBranchNames, text); }

}  // namespace bondlab::contactlaw
