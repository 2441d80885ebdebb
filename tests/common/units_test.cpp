#include "bondlab/common/units.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "bondlab/common/input_error.hpp"

namespace bondlab::units {
namespace {

TEST(Units, ParsesQuantitiesWithSuffixes) {
  EXPECT_DOUBLE_EQ(parse_quantity("4kN", Dimension::force), 4000.0);
  EXPECT_DOUBLE_EQ(parse_quantity("-1 kN", Dimension::force), -1000.0);
  EXPECT_DOUBLE_EQ(parse_quantity("0.3mm", Dimension::length), 0.3e-3);
  EXPECT_DOUBLE_EQ(parse_quantity("15um", Dimension::length), 15e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("100kPa", Dimension::pressure), 100e3);
  EXPECT_DOUBLE_EQ(parse_quantity("2.1e8N/m", Dimension::stiffness), 2.1e8);
  EXPECT_DOUBLE_EQ(parse_quantity("1.5e-3 MN/m", Dimension::stiffness), 1.5e3);
  EXPECT_DOUBLE_EQ(parse_quantity("0.1%/min", Dimension::strain_rate), 0.001 / 60.0);
  EXPECT_DOUBLE_EQ(parse_quantity("2.65g/cm3", Dimension::density), 2650.0);
  EXPECT_DOUBLE_EQ(parse_quantity("50mm/s", Dimension::velocity), 0.05);
  EXPECT_DOUBLE_EQ(parse_quantity("0.1 m/s", Dimension::velocity), 0.1);
  EXPECT_THROW((void)parse_quantity("0.1kN", Dimension::velocity), InputError);
  EXPECT_DOUBLE_EQ(parse_quantity("1e3", Dimension::force), 1000.0);  // bare number: SI
  EXPECT_TRUE(std::isinf(parse_quantity("inf N", Dimension::force)));
}

TEST(Units, RejectsWrongOrMissingUnitsWithAClearMessage) {
  try {
    (void)parse_quantity("4kg", Dimension::force);
    FAIL() << "4kg accepted as a force";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("expected a force"), std::string::npos) << error.what();
    EXPECT_NE(std::string(error.what()).find("kN"), std::string::npos) << error.what();
  }
  EXPECT_THROW((void)parse_quantity("4mm", Dimension::force), InputError);
  EXPECT_THROW((void)parse_quantity("kN", Dimension::force), InputError);
  EXPECT_THROW((void)parse_quantity("", Dimension::length), InputError);
  EXPECT_THROW((void)parse_quantity("nan N", Dimension::force), InputError);
  EXPECT_THROW((void)parse_quantity("1.2.3mm", Dimension::length), InputError);
}

TEST(Units, ColumnSuffixScales) {
  EXPECT_EQ(scale_to_si("kN", Dimension::force), 1e3);
  EXPECT_EQ(scale_to_si("um", Dimension::length), 1e-6);
  EXPECT_EQ(scale_to_si("N_per_m", Dimension::stiffness), 1.0);
  EXPECT_FALSE(scale_to_si("kN", Dimension::length).has_value());
}

TEST(Units, ParseNumberIsStrict) {
  EXPECT_EQ(parse_number(" 2.5 "), 2.5);
  EXPECT_FALSE(parse_number("2.5x").has_value());
  EXPECT_FALSE(parse_number("nan").has_value());
  EXPECT_FALSE(parse_number("").has_value());
}

TEST(InputErrorFormat, ReadsLikeACompilerDiagnostic) {
  const InputError error({"data.csv", 12, 4}, "expected a number");
  EXPECT_STREQ(error.what(), "data.csv:12:4: expected a number");
  EXPECT_EQ(error.where().line, 12u);
  EXPECT_STREQ(InputError("plain").what(), "plain");
}

}  // namespace
}  // namespace bondlab::units
