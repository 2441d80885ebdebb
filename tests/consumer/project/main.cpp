// A program outside the bondlab tree: runs one virtual shear test with the installed library.
#include <bondlab/contactlaw/rod_test.hpp>
#include <cmath>
#include <cstdio>

int main() {
  const bondlab::contactlaw::BondLaw law(bondlab::contactlaw::paper_rod());
  const auto run = bondlab::contactlaw::run_rod_test(
      law, {"S3", bondlab::contactlaw::TestType::shear, 4000.0, 0.3e-3, 1e-6});
  const double peak = bondlab::contactlaw::summarize(run).peak_force;
  std::printf("peak %.6f N\n", peak);
  if (std::fabs(peak - 3500.0 * std::pow(1.0 + 4000.0 / 2100.0, 0.216)) > 1e-6) return 1;
  std::printf("consumer ok\n");
  return 0;
}
