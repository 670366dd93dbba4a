#include "render/font.h"

#include <gtest/gtest.h>

namespace mrsim::render {
namespace {

int Ink(char c) {
  int n = 0;
  for (auto row : Glyph(c)) n += __builtin_popcount(row);
  return n;
}

TEST(Font, EveryPrintableCharacterButSpaceHasInkInsideTheCell) {
  for (int c = 33; c <= 126; ++c) {
    EXPECT_GT(Ink(static_cast<char>(c)), 0) << "char " << c;
    for (auto row : Glyph(static_cast<char>(c))) EXPECT_LT(row, 1 << kGlyphWidth);
  }
  EXPECT_EQ(Ink(' '), 0);
}

TEST(Font, GlyphsAreDistinctAndUnknownCharactersShowQuestionMark) {
  for (int a = 33; a <= 126; ++a)
    for (int b = a + 1; b <= 126; ++b) EXPECT_NE(Glyph(static_cast<char>(a)), Glyph(static_cast<char>(b))) << a << " " << b;
  EXPECT_EQ(Glyph('\x01'), Glyph('?'));
  EXPECT_EQ(Glyph(static_cast<char>(200)), Glyph('?'));
}

TEST(Font, DescendersUseTheLastRowOnly) {
  for (char c : std::string("gjpqy_")) EXPECT_NE(Glyph(c)[7], 0) << c;
  for (char c : std::string("ABCabc0123")) EXPECT_EQ(Glyph(c)[7], 0) << c;
}

TEST(Font, TextSizeCountsAdvanceAndLines) {
  EXPECT_EQ(TextSize("", 2), (std::array<int, 2>{0, 0}));
  EXPECT_EQ(TextSize("A", 1), (std::array<int, 2>{5, 8}));
  EXPECT_EQ(TextSize("ugv1", 2), (std::array<int, 2>{(4 * 6 - 1) * 2, 16}));
  EXPECT_EQ(TextSize("ab\nabc", 1), (std::array<int, 2>{17, 18}));
}

}  // namespace
}  // namespace mrsim::render
