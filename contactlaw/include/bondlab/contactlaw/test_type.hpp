#pragma once
// The kinds of rod test (paper Section 2) and the branches of their curves: the vocabulary that
// the rod data, the effects (which branches they act on) and the diagnosis (where the law fails)
// share. No driver lives here.

#include <cstdint>
#include <optional>
#include <string_view>

namespace bondlab::contactlaw {

enum class TestType : std::uint8_t {
  tension,        // opening under no shear
  compression,    // closure under no shear
  shear,          // slip under a held normal force
  torsion,        // relative rotation under a held normal force (the complete model's rolling)
  shear_torsion,  // slip and rotation together under a held normal force
};
[[nodiscard]] std::string_view to_string(TestType type);
[[nodiscard]] std::optional<TestType> parse_test_type(std::string_view text);
// Whether a test of this type records a moment and a rotation (rotation_rad, moment_Nm).
[[nodiscard]] constexpr bool has_rotation(TestType type) {
  return type == TestType::torsion || type == TestType::shear_torsion;
}

// A branch of a rod-test curve, as the curve analysis names them.
enum class CurveBranch : std::uint8_t {
  pre_peak,    // shear, torsion: loading towards the peak
  peak,        // at the failure
  post_peak,   // between the failure and the residual plateau
  residual,    // the plateau after failure
  elastic,     // tension, compression: the linear branch
  post_crush,  // compression beyond crushing
  // Not a stretch of one curve: the peaks of one test type's specimens at one normal force against
  // the law's strength for them (the diagnosis's strength-envelope segment).
  envelope_peak,
};
[[nodiscard]] std::string_view to_string(CurveBranch branch);
[[nodiscard]] std::optional<CurveBranch> parse_curve_branch(std::string_view text);

// A branch of one kind of test: where an effect acts, where the diagnosis looks.
struct CurveSegment {
  TestType test = TestType::shear;
  CurveBranch branch = CurveBranch::pre_peak;
  friend bool operator==(const CurveSegment&, const CurveSegment&) = default;
};

}  // namespace bondlab::contactlaw
