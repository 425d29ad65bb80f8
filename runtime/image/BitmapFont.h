// BitmapFont: Lantern's own 5x7 pixel font for HUD text (player tags, scores, timers).
// Contract: constant data and pure functions; any thread, no allocation except
// packFontForGpu()'s result. drawText() writes into a caller-owned RGBA8 image and
// keeps no pointer to it.
//
// Coverage: ASCII 32..95 (space, punctuation, digits, uppercase). Lowercase letters
// are drawn as their uppercase glyph; every other character (control characters,
// '`', '{', '|', '}', '~', bytes >= 128) is drawn as a hollow box so a missing glyph
// is visible instead of silently blank.
//
// GPU layout (packFontForGpu(), for a storage buffer read by the tonemap shader):
//   uint glyphs[96 * 8];  glyph g is ASCII (32 + g); row r (0 = top) is glyphs[g * 8 + r].
//   Bits 0..4 of a row hold the 5 pixels, bit 4 = leftmost column, bit 0 = rightmost;
//   bits 5..31 are zero. Rows 0..6 are the glyph; row 7 is always 0 (line spacing),
//   and column 5 of the 6-pixel cell is spacing too (no bit for it).
//   Lowercase entries (g = 65..90) already hold the uppercase glyph, and g = 95 (DEL)
//   holds the box, so a shader indexes with
//     uint g = (c >= 32u && c <= 126u) ? c - 32u : 95u;   // kGpuBoxGlyph
//   and needs no mapping of its own.
#pragma once

#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

namespace lantern::platform {

// A character cell, spacing included: 5x7 glyph pixels plus one blank column and row.
constexpr int kGlyphWidth = 6;
constexpr int kGlyphHeight = 8;
// Glyph pixels inside the cell.
constexpr int kGlyphPixelsX = 5;
constexpr int kGlyphPixelsY = 7;

constexpr uint32_t kGpuGlyphCount = 96;
constexpr uint32_t kGpuRowsPerGlyph = 8;
constexpr uint32_t kGpuBoxGlyph = 95;

// The 7 rows of `c`'s glyph (top first, bit 4 = leftmost pixel). Never null: lowercase
// maps to uppercase and anything else outside 32..95 gives the box glyph.
const std::array<uint8_t, 7>* glyphRows(char c);

// Draws `text` with the top-left of its first cell at (x, y), each glyph pixel as a
// scale x scale square, into a tightly packed RGBA8 image (rows top to bottom).
// rgba_colour is 0xRRGGBBAA; its four bytes are written as they are (no blending).
// Every glyph first gets a near-black shadow one glyph pixel (scale image pixels)
// down and right, so text reads on bright and dark backgrounds alike; the shadow
// stays inside the cell's spacing column and row. '\n' starts a new line at x.
// Anything outside the image is clipped; scale < 1 draws nothing.
void drawText(uint8_t* rgba, uint32_t width, uint32_t height, int x, int y, std::string_view text,
              uint32_t rgba_colour, int scale = 1);

// Width in image pixels of the longest line of `text` at `scale` (whole cells).
int textWidth(std::string_view text, int scale = 1);

// kGpuGlyphCount * kGpuRowsPerGlyph rows in the layout described at the top.
std::vector<uint32_t> packFontForGpu();

}  // namespace lantern::platform
