#include "bondlab/dem/convergence_check.hpp"

#include <fmt/format.h>

#include <charconv>
#include <cmath>

namespace bondlab::dem {
namespace {

// The shortest text that reads back as the same double: `--set` with it reruns the halved test
// bit for bit.
std::string setting(const char* key, double value) {
  char text[64];
  const auto end = std::to_chars(text, text + sizeof text, value).ptr;
  return std::string(key) + "=" + std::string(text, end);
}

std::string percent(double fraction) { return fmt::format("{:+.2f} %", 100.0 * fraction); }

}  // namespace

std::string_view halving_name(Halving h) {
  switch (h) {
    case Halving::rate: return "rate";
    case Halving::damping: return "damping";
    case Halving::time_step: return "time_step";
  }
  return "?";
}

std::optional<Halving> parse_halving(std::string_view name) {
  for (const Halving h : {Halving::rate, Halving::damping, Halving::time_step}) {
    if (name == halving_name(h)) return h;
  }
  return std::nullopt;
}

HalvedConfig halved(const Config& config, Halving h) {
  HalvedConfig out{config, {}};
  Config& c = out.config;
  const auto halve = [&out](double& value, const char* key) {
    value /= 2.0;
    out.settings.push_back(setting(key, value));
  };
  switch (h) {
    case Halving::rate:
      // The rate the test runs at: an explicit strain rate wins over the inertial number.
      if (c.strain_rate > 0.0)
        halve(c.strain_rate, "biaxial.strain_rate");
      else
        halve(c.inertial_number, "biaxial.inertial_number");
      break;
    case Halving::damping:
      // Both kinds of numerical damping: halving one while the other stays would test a mix.
      halve(c.local_damping, "dem.local_damping");
      if (c.contact_damping > 0.0) halve(c.contact_damping, "dem.contact_damping");
      break;
    case Halving::time_step:
      if (c.time_step > 0.0)
        halve(c.time_step, "dem.time_step");
      else
        halve(c.time_step_safety, "dem.time_step_safety");
      break;
  }
  return out;
}

ConvergenceChange compare(const BiaxialSummary& base, const BiaxialSummary& halved_run, Halving h,
                          std::vector<std::string> settings) {
  ConvergenceChange c;
  c.halving = h;
  c.settings = std::move(settings);
  c.figures = halved_run;
  // Relative changes of q; a zero base (an unloaded run) has no relative change and is reported
  // as infinite rather than passing.
  const auto relative = [](double value, double reference) {
    return reference != 0.0 ? value / reference - 1.0 : (value == 0.0 ? 0.0 : INFINITY);
  };
  c.peak_q_change = relative(halved_run.peak_q, base.peak_q);
  c.residual_q_change = relative(halved_run.residual_q, base.residual_q);
  c.max_dilation_change = halved_run.max_dilation - base.max_dilation;
  c.within_tolerance = std::abs(c.peak_q_change) < kConvergenceToleranceQ &&
                       std::abs(c.residual_q_change) < kConvergenceToleranceQ &&
                       std::abs(c.max_dilation_change) < kConvergenceToleranceDilation;
  return c;
}

std::vector<std::string> convergence_violations(const ConvergenceChange& c) {
  std::vector<std::string> out;
  const std::string what =
      "half the " +
      std::string(halving_name(c.halving) == "time_step" ? "time step" : halving_name(c.halving));
  const std::string q_tolerance = fmt::format(" (tolerance {:g} %)", 100.0 * kConvergenceToleranceQ);
  if (!(std::abs(c.peak_q_change) < kConvergenceToleranceQ)) {
    out.push_back(what + " moves the peak q by " + percent(c.peak_q_change) + q_tolerance);
  }
  if (!(std::abs(c.residual_q_change) < kConvergenceToleranceQ)) {
    out.push_back(what + " moves the residual q by " + percent(c.residual_q_change) + q_tolerance);
  }
  if (!(std::abs(c.max_dilation_change) < kConvergenceToleranceDilation)) {
    out.push_back(what + fmt::format(" moves the maximum dilation by {:+.3f} % strain (tolerance {:g} %)",
                                     100.0 * c.max_dilation_change, 100.0 * kConvergenceToleranceDilation));
  }
  return out;
}

}  // namespace bondlab::dem
