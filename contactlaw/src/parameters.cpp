#include "bondlab/contactlaw/parameters.hpp"

#include <cmath>
#include <stdexcept>

#include "bondlab/contactlaw/paper_values.hpp"

namespace bondlab::contactlaw {
namespace {
double* field(BondParameters& p, std::string_view name) {
  if (name == "k_t") return &p.k_t;
  if (name == "k_c") return &p.k_c;
  if (name == "k_s") return &p.k_s;
  if (name == "R_tb") return &p.R_tb;
  if (name == "R_cb") return &p.R_cb;
  if (name == "R_s0") return &p.R_s0;
  if (name == "m") return &p.m;
  if (name == "n") return &p.n;
  if (name == "mu") return &p.mu;
  return nullptr;
}
}  // namespace

std::string_view parameter_unit(std::string_view name) {
  if (name == "k_t" || name == "k_c" || name == "k_s") return "N/m";
  if (name == "R_tb" || name == "R_cb" || name == "R_s0") return "N";
  if (name == "m" || name == "n" || name == "mu") return "";
  throw std::out_of_range("unknown law parameter '" + std::string(name) + "'");
}

double get_parameter(const BondParameters& p, std::string_view name) {
  auto copy = p;
  const double* value = field(copy, name);
  if (value == nullptr) throw std::out_of_range("unknown law parameter '" + std::string(name) + "'");
  return *value;
}

void set_parameter(BondParameters& p, std::string_view name, double value) {
  double* target = field(p, name);
  if (target == nullptr) throw std::out_of_range("unknown law parameter '" + std::string(name) + "'");
  *target = value;
}

std::optional<std::string> check(const BondParameters& p) {
  for (const auto name : kParameterNames) {
    const double value = get_parameter(p, name);
    if (std::isnan(value)) return std::string(name) + " is not a number";
    if (name != "R_cb" && std::isinf(value)) return std::string(name) + " must be finite";
  }
  if (!(p.k_t > 0.0)) return "k_t must be positive (N/m)";
  if (!(p.k_c > 0.0)) return "k_c must be positive (N/m)";
  if (!(p.k_s > 0.0)) return "k_s must be positive (N/m)";
  if (p.R_tb < 0.0) return "R_tb must be >= 0 (N); 0 means no bond";
  if (!(p.R_cb > 0.0)) return "R_cb must be positive (N), or inf for no compressive failure";
  if (p.R_s0 < 0.0) return "R_s0 must be >= 0 (N)";
  if (p.m < 0.0) return "m must be >= 0";
  if (p.n < 0.0 || p.n > 1.0) return "n must lie in [0, 1]";
  if (p.mu < 0.0) return "mu must be >= 0";
  return std::nullopt;
}

void validate(const BondParameters& p) {
  if (auto problem = check(p)) throw std::invalid_argument("invalid bond law: " + *problem);
}

BondParameters paper_rod() {
  return {.k_t = paper::rod_k_t,
          .k_c = paper::rod_k_c,
          .k_s = paper::rod_k_s,
          .R_tb = paper::eq1_R_tb,
          .R_cb = paper::eq1_R_cb,
          .R_s0 = paper::eq1_R_s0,
          .m = paper::eq1_m,
          .n = paper::eq1_n,
          .mu = paper::eq1_mu};
}

BondParameters with_eq2_envelope(BondParameters p, double R_s0_over_R_tb) {
  p.R_s0 = R_s0_over_R_tb * p.R_tb;
  p.m = paper::eq2_m;
  p.n = paper::eq2_n;
  return p;
}

BondParameters paper_dem(double R_tb) {
  BondParameters p{.k_t = paper::dem_k_n,
                   .k_c = paper::dem_k_n,
                   .k_s = paper::dem_k_s,
                   .R_tb = R_tb,
                   .R_cb = paper::dem_R_cb,
                   .R_s0 = 0.0,
                   .m = paper::eq2_m,
                   .n = paper::eq2_n,
                   .mu = paper::dem_mu};
  return with_eq2_envelope(p, paper::eq2_R_s0_over_R_tb);
}

}  // namespace bondlab::contactlaw
