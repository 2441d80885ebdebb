// libFuzzer target: the rod loading-path reader (contactlaw::parse_path, `bondlab rodtest --path`,
// format bondlab-path/1) must return a path or refuse it with an InputError naming a line of the
// file; any other exception, a crash or a sanitizer report is a finding. What is accepted must keep
// the reader's promises, and a short accepted path is run through the paper's law: every sample
// finite, whether the path ends or stops at a force the contact cannot carry.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "bondlab/common/input_error.hpp"
#include "bondlab/contactlaw/bond_law.hpp"
#include "bondlab/contactlaw/parameters.hpp"
#include "bondlab/contactlaw/rod_path.hpp"

namespace {

namespace cl = bondlab::contactlaw;

// Longer paths are only read: running ten million steps per segment is not what is fuzzed here.
constexpr std::int64_t kMaxStepsRun = 2000;

bool finite(const cl::PathSample& s) {
  for (const double v : {s.u_n, s.u_s, s.theta, s.f_n, s.f_s, s.moment})
    if (!std::isfinite(v)) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const auto path = cl::parse_path(text, "fuzz.toml");
    if (path.segments.empty()) __builtin_trap();
    if (!(std::isfinite(path.mean_radius) && path.mean_radius > 0.0)) __builtin_trap();
    std::int64_t steps = 0;
    for (const auto& segment : path.segments) {
      if (segment.steps < 1 || segment.steps > 10'000'000 || segment.line == 0) __builtin_trap();
      for (const auto& control : segment.dof)
        if (!std::isfinite(control.target)) __builtin_trap();
      steps += segment.steps;
    }
    if (steps > kMaxStepsRun) return 0;
    static const cl::BondLaw law(cl::paper_rod());
    const auto run = cl::run_path(law, path);
    for (const auto& sample : run.samples) {
      if (!finite(sample) || sample.segment >= path.segments.size()) __builtin_trap();
    }
    for (const auto& change : run.changes)
      if (change.sample >= run.samples.size()) __builtin_trap();
  } catch (const bondlab::InputError& error) {
    if (error.where().file != "fuzz.toml" || error.where().line == 0) __builtin_trap();
  }
  return 0;
}
