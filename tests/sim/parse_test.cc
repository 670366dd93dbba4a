#include "sim/parse.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <string>

namespace mrsim::sim {
namespace {

TEST(ParseFinite, AcceptsDecimalAndExponentNotation) {
  EXPECT_EQ(ParseFinite("0"), 0.0);
  EXPECT_EQ(ParseFinite("42"), 42.0);
  EXPECT_EQ(ParseFinite("-3.25"), -3.25);
  EXPECT_EQ(ParseFinite("0.5"), 0.5);
  EXPECT_EQ(ParseFinite("1e3"), 1000.0);
  EXPECT_EQ(ParseFinite("2.5E-2"), 0.025);
  EXPECT_EQ(ParseFinite("-1e+2"), -100.0);
}

TEST(ParseFinite, AcceptsOneLeadingPlusAsWrittenInSdfFiles) {
  EXPECT_EQ(ParseFinite("+1.5"), 1.5);
  EXPECT_EQ(ParseFinite("+0"), 0.0);
  EXPECT_FALSE(ParseFinite("++1"));
  EXPECT_FALSE(ParseFinite("+-1"));
  EXPECT_FALSE(ParseFinite("+"));
}

TEST(ParseFinite, TrimsSurroundingWhiteSpace) {
  EXPECT_EQ(ParseFinite("  7.5\t"), 7.5);
  EXPECT_EQ(ParseFinite("\n-2\r\n"), -2.0);
}

TEST(ParseFinite, RejectsEmptyAndBlankText) {
  EXPECT_FALSE(ParseFinite(""));
  EXPECT_FALSE(ParseFinite("   "));
  EXPECT_FALSE(ParseFinite("\t\n"));
}

TEST(ParseFinite, RejectsNonFiniteSpellings) {
  for (const char* t : {"nan", "NaN", "-nan", "inf", "-inf", "+inf", "INF", "infinity", "Infinity"})
    EXPECT_FALSE(ParseFinite(t)) << t;
}

TEST(ParseFinite, RejectsValuesOutsideTheDoubleRange) {
  EXPECT_FALSE(ParseFinite("1e999"));
  EXPECT_FALSE(ParseFinite("-1e999"));
  EXPECT_FALSE(ParseFinite("1e309"));
  // The largest finite double is still accepted.
  EXPECT_EQ(ParseFinite("1.7976931348623157e308"), std::numeric_limits<double>::max());
}

TEST(ParseFinite, RejectsHexadecimal) {
  for (const char* t : {"0x10", "0X10", "-0x1", "0x1p3", "1p3"}) EXPECT_FALSE(ParseFinite(t)) << t;
}

TEST(ParseFinite, RejectsUnitSuffixesAndTrailingText) {
  for (const char* t : {"2.5kg", "35mm", "10deg", "1m", "3 m", "1.5.2", "1e", "1e+", "1,5", "1 2", "5-", "--1", "-", "."})
    EXPECT_FALSE(ParseFinite(t)) << t;
}

TEST(ParseFinite, RejectsLeadingTextAndNonAsciiDigits) {
  for (const char* t : {"kg2.5", "x1", "\xef\xbc\x91" /* full-width 1 */, "- 1"}) EXPECT_FALSE(ParseFinite(t)) << t;
}

TEST(ParseFinite, RoundTripsSeventeenDigitText) {
  // Text written with 17 significant digits reads back as the same double.
  const double values[] = {0.1, -2.0 / 3.0, 6.02214076e23, 1.0 / 7.0, 1e-300};
  for (double v : values) {
    char buf[64];
    std::snprintf(buf, sizeof buf, "%.17g", v);
    const auto p = ParseFinite(buf);
    ASSERT_TRUE(p) << buf;
    EXPECT_EQ(*p, v) << buf;
  }
}

TEST(ParseInteger, AcceptsSignedBaseTenIntegers) {
  EXPECT_EQ(ParseInteger("0"), 0);
  EXPECT_EQ(ParseInteger("17"), 17);
  EXPECT_EQ(ParseInteger("-42"), -42);
  EXPECT_EQ(ParseInteger("+3"), 3);
  EXPECT_EQ(ParseInteger(" 12 "), 12);
  EXPECT_EQ(ParseInteger("9223372036854775807"), std::numeric_limits<std::int64_t>::max());
  EXPECT_EQ(ParseInteger("-9223372036854775808"), std::numeric_limits<std::int64_t>::min());
}

TEST(ParseInteger, RejectsFractionsExponentsHexSuffixesAndOverflow) {
  for (const char* t : {"", " ", "1.0", "1e3", "0x10", "12abc", "5s", "1 2", "nan", "-", "+",
                        "9223372036854775808", "-9223372036854775809"})
    EXPECT_FALSE(ParseInteger(t)) << '"' << t << '"';
}

TEST(ParseFiniteList, ReturnsEveryNumberInOrder) {
  const auto v = ParseFiniteList("1 -2.5 3e2");
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, (std::vector<double>{1.0, -2.5, 300.0}));
}

TEST(ParseFiniteList, SplitsOnAnyAsciiWhiteSpace) {
  const auto v = ParseFiniteList("  0.1\t0.2\n0.3\r\n 0.4  ");
  ASSERT_TRUE(v);
  EXPECT_EQ(*v, (std::vector<double>{0.1, 0.2, 0.3, 0.4}));
}

TEST(ParseFiniteList, CountsTheNumbersSoCallersCanDemandN) {
  // A pose has 6 numbers, a size 3: the list length is what callers check.
  EXPECT_EQ(ParseFiniteList("0 0 0 0 0 1.57")->size(), 6u);
  EXPECT_EQ(ParseFiniteList("0.1 -2")->size(), 2u);
  EXPECT_EQ(ParseFiniteList("1")->size(), 1u);
}

TEST(ParseFiniteList, EmptyOrBlankTextIsAnEmptyList) {
  ASSERT_TRUE(ParseFiniteList(""));
  EXPECT_TRUE(ParseFiniteList("")->empty());
  ASSERT_TRUE(ParseFiniteList(" \t\n"));
  EXPECT_TRUE(ParseFiniteList(" \t\n")->empty());
}

TEST(ParseFiniteList, RejectsTheWholeListIfOneTokenIsBad) {
  for (const char* t : {"1 2 nan", "inf 0 0", "1 2 3kg", "0x10 1", "1,2,3", "1 1e999 2", "1 2 -"})
    EXPECT_FALSE(ParseFiniteList(t)) << t;
}

TEST(Trim, RemovesAsciiWhiteSpaceAtBothEndsOnly) {
  EXPECT_EQ(Trim("  a b \t\n"), "a b");
  EXPECT_EQ(Trim("\v\fx\r"), "x");
  EXPECT_EQ(Trim("abc"), "abc");
  EXPECT_EQ(Trim("   "), "");
  EXPECT_EQ(Trim(""), "");
}

}  // namespace
}  // namespace mrsim::sim
