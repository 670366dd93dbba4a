#pragma once
/// @file
/// A built-in 5 x 8 pixel bitmap font for printable ASCII (drawn for this
/// project). Rows 0..6 hold capitals and digits (baseline under row 6); row
/// 7 holds descenders.

#include <array>
#include <cstdint>
#include <string_view>

namespace mrsim::render {

inline constexpr int kGlyphWidth = 5;
inline constexpr int kGlyphHeight = 8;
inline constexpr int kGlyphAdvance = 6;  ///< Horizontal step per character [font pixels].
inline constexpr int kLineAdvance = 10;  ///< Vertical step per line [font pixels].

/// The rows of the glyph of `c`, top row first; bit 4 is the leftmost
/// column. Characters outside 32..126 give the glyph of '?'.
std::array<std::uint8_t, kGlyphHeight> Glyph(char c);

/// Width and height [pixels] of `text` drawn at integer `scale` (lines split at '\n').
std::array<int, 2> TextSize(std::string_view text, int scale);

}  // namespace mrsim::render
