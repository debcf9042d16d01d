// The text tokeniser of the readers (core/text.h): lines, tokens, fields, binary detection, whole numbers, and the
// one way messages show a number.
#include <cmath>

#include <gtest/gtest.h>

#include <grasp/core/text.h>

namespace grasp {
namespace {

TEST(Text, LinesTokensAndFields) {
  EXPECT_EQ(Lines("a\r\nb\n\nc\n"), (std::vector<std::string>{"a", "b", "", "c"}));
  EXPECT_TRUE(Lines("").empty());
  EXPECT_EQ(Tokens(" 1, 2\t3 ", ","), (std::vector<std::string>{"1", "2", "3"}));
  EXPECT_EQ(Fields(" a ;; b\t", ';'), (std::vector<std::string>{"a", "", "b"}));
  EXPECT_EQ(Trim("\t x y \r"), "x y");
  EXPECT_TRUE(LooksBinary(std::string("ab\0c", 4)));
  EXPECT_FALSE(LooksBinary("a\tb\r\n"));
}

TEST(Text, WholeNumbersOnly) {
  double v = 0;
  EXPECT_TRUE(ParseWholeDouble("-1.5e3", &v));
  EXPECT_EQ(v, -1500);
  EXPECT_FALSE(ParseWholeDouble("1.5mm", &v));
  EXPECT_FALSE(ParseWholeDouble("", &v));
  EXPECT_TRUE(ParseWholeDouble("nan", &v) && std::isnan(v));
  EXPECT_EQ(LeadingNumbers("1, 2, x 3", ","), (std::vector<double>{1, 2}));
}

TEST(Text, ShortNumberIsPrintfsG) {
  EXPECT_EQ(ShortNumber(0.0275), "0.0275");
  EXPECT_EQ(ShortNumber(1e6), "1e+06");
  EXPECT_EQ(ShortNumber(-3), "-3");
  EXPECT_EQ(ShortNumber(1.0 / 3), "0.333333");
}

}  // namespace
}  // namespace grasp
