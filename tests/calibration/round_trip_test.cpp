// Virtual rod tests written in the CSV contract read back as measured tests, sample for sample:
// a virtual test and a measured one are interchangeable.
#include <gtest/gtest.h>

#include <sstream>

#include "bondlab/calibration/dataset.hpp"
#include "bondlab/contactlaw/rod_csv.hpp"
#include "bondlab/contactlaw/rod_test.hpp"

namespace bondlab::calibration {
namespace {

TEST(RodCsvRoundTrip, VirtualSuiteReadsBackExactly) {
  namespace cl = bondlab::contactlaw;
  const cl::BondLaw law(cl::paper_rod());
  std::vector<cl::RodCurve> curves;
  for (const auto& spec : cl::paper_suite(law.parameters(), 200)) curves.push_back(cl::run_rod_test(law, spec).curve);
  std::ostringstream out;
  cl::write_rod_csv(out, curves);
  const auto data = parse_rod_csv(out.str(), "virtual.csv");
  ASSERT_EQ(data.tests.size(), curves.size());
  EXPECT_TRUE(data.unknown_columns.empty());
  for (std::size_t t = 0; t < curves.size(); ++t) {
    const auto& back = data.tests[t].curve;
    EXPECT_EQ(back.test_id, curves[t].test_id);
    EXPECT_EQ(back.type, curves[t].type);
    EXPECT_EQ(back.normal_force, curves[t].normal_force);
    EXPECT_EQ(back.displacement, curves[t].displacement);  // %.17g: exact
    EXPECT_EQ(back.force, curves[t].force);
  }
}

}  // namespace
}  // namespace bondlab::calibration
