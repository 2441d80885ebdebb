// Text inputs handed to third-party parsers are checked first: toml11 3.7 read past its buffer on
// the fuzzer's input below (fuzz/corpus/law_toml/regression_toml11_overflow_invalid_utf8.toml).
#include <gtest/gtest.h>

#include <string>

#include "bondlab/common/input_error.hpp"
#include "bondlab/common/utf8.hpp"
#include "bondlab/contactlaw/law_file.hpp"
#include "bondlab/dem/config.hpp"

namespace {

TEST(Utf8, AcceptsWellFormedTextAndLocatesTheFirstBadByte) {
  EXPECT_FALSE(bondlab::first_invalid_utf8("d_min = \"6µm\" # é, €, 𝜎\n"));
  const auto truncated = bondlab::first_invalid_utf8("a = 1\nb = 'z-\xE9");
  ASSERT_TRUE(truncated);
  EXPECT_EQ(truncated->line, 2u);
  EXPECT_EQ(truncated->column, 8u);
  EXPECT_TRUE(bondlab::first_invalid_utf8("\xC0\xAF"));          // overlong '/'
  EXPECT_TRUE(bondlab::first_invalid_utf8("\xED\xA0\x80"));      // a UTF-16 surrogate
  EXPECT_TRUE(bondlab::first_invalid_utf8("\xF4\x90\x80\x80"));  // above U+10FFFF
  EXPECT_TRUE(bondlab::first_invalid_utf8("\x80"));              // a lone continuation byte
}

TEST(Utf8, TomlReadersRefuseInvalidUtf8WithItsPosition) {
  const std::string crash = "'z-\xE9\xB0'z-\xE9";  // the fuzzer's finding
  try {
    (void)bondlab::contactlaw::parse_law(crash, "law.toml");
    FAIL() << "accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(error.where().line, 1u);
    EXPECT_EQ(error.where().column, 4u);
    EXPECT_NE(std::string(error.what()).find("not valid UTF-8"), std::string::npos) << error.what();
  }
  try {
    (void)bondlab::dem::parse_config("[sample]\nn_discs = 60 # \xFF\n", "config.toml");
    FAIL() << "accepted";
  } catch (const bondlab::InputError& error) {
    EXPECT_EQ(error.where().line, 2u);
    EXPECT_EQ(error.where().column, 16u);
  }
}

}  // namespace
