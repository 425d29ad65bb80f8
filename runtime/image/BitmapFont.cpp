#include "image/BitmapFont.h"

#include <algorithm>

namespace lantern::platform {
namespace {

constexpr int kFirstChar = 32;
constexpr int kLastChar = 95;
constexpr int kGlyphCount = kLastChar - kFirstChar + 1;
constexpr int kGlyphsPerBlock = 8;
constexpr int kBlockCount = kGlyphCount / kGlyphsPerBlock;
// One art line holds one row of 8 glyphs, 5 pixels each, separated by one space.
constexpr size_t kArtLineLength = kGlyphsPerBlock * (kGlyphPixelsX + 1) - 1;

// The glyphs as pixel art ('#' lit, '.' dark), 8 glyphs side by side per block of 7
// lines, in ASCII order from 32. Drawn for this project; kept as art rather than hex
// so a glyph can be read and fixed by eye.
// clang-format off
constexpr std::string_view kArt[kBlockCount * kGlyphPixelsY] = {
    // ' '  '!'   '"'   '#'   '$'   '%'   '&'   '''
    "..... ..#.. .#.#. .#.#. ..#.. ##... .##.. ..#..",
    "..... ..#.. .#.#. ##### .#### ##..# #..#. ..#..",
    "..... ..#.. ..... .#.#. #.#.. ...#. #.#.. .....",
    "..... ..#.. ..... .#.#. .###. ..#.. .#... .....",
    "..... ..#.. ..... ##### ..#.# .#... #.#.# .....",
    "..... ..... ..... .#.#. ####. #..## #..#. .....",
    "..... ..#.. ..... .#.#. ..#.. ...## .##.# .....",
    // '('  ')'   '*'   '+'   ','   '-'   '.'   '/'
    "...#. .#... ..... ..... ..... ..... ..... .....",
    "..#.. ..#.. ..#.. ..#.. ..... ..... ..... ....#",
    ".#... ...#. #.#.# ..#.. ..... ..... ..... ...#.",
    ".#... ...#. .###. ##### ..... ##### ..... ..#..",
    ".#... ...#. #.#.# ..#.. .##.. ..... ..... .#...",
    "..#.. ..#.. ..#.. ..#.. ..#.. ..... .##.. #....",
    "...#. .#... ..... ..... .#... ..... .##.. .....",
    // '0'  '1'   '2'   '3'   '4'   '5'   '6'   '7'
    ".###. ..#.. .###. ##### ...#. ##### ..##. #####",
    "#...# .##.. #...# ...#. ..##. #.... .#... ....#",
    "#..## ..#.. ....# ..#.. .#.#. ####. #.... ...#.",
    "#.#.# ..#.. ...#. ...#. #..#. ....# ####. ..#..",
    "##..# ..#.. ..#.. ....# ##### ....# #...# .#...",
    "#...# ..#.. .#... #...# ...#. #...# #...# .#...",
    ".###. .###. ##### .###. ...#. .###. .###. .#...",
    // '8'  '9'   ':'   ';'   '<'   '='   '>'   '?'
    ".###. .###. ..... ..... ...#. ..... .#... .###.",
    "#...# #...# .##.. .##.. ..#.. ..... ..#.. #...#",
    "#...# #...# .##.. .##.. .#... ##### ...#. ....#",
    ".###. .#### ..... ..... #.... ..... ....# ...#.",
    "#...# ....# .##.. .##.. .#... ##### ...#. ..#..",
    "#...# ...#. .##.. ..#.. ..#.. ..... ..#.. .....",
    ".###. .##.. ..... .#... ...#. ..... .#... ..#..",
    // '@'  'A'   'B'   'C'   'D'   'E'   'F'   'G'
    ".###. .###. ####. .###. ###.. ##### ##### .###.",
    "#...# #...# #...# #...# #..#. #.... #.... #...#",
    "#.### #...# #...# #.... #...# #.... #.... #....",
    "#.#.# ##### ####. #.... #...# ####. ####. #.###",
    "#.### #...# #...# #.... #...# #.... #.... #...#",
    "#.... #...# #...# #...# #..#. #.... #.... #...#",
    ".###. #...# ####. .###. ###.. ##### #.... .####",
    // 'H'  'I'   'J'   'K'   'L'   'M'   'N'   'O'
    "#...# .###. ..### #...# #.... #...# #...# .###.",
    "#...# ..#.. ...#. #..#. #.... ##.## ##..# #...#",
    "#...# ..#.. ...#. #.#.. #.... #.#.# #.#.# #...#",
    "##### ..#.. ...#. ##... #.... #.#.# #..## #...#",
    "#...# ..#.. ...#. #.#.. #.... #...# #...# #...#",
    "#...# ..#.. #..#. #..#. #.... #...# #...# #...#",
    "#...# .###. .##.. #...# ##### #...# #...# .###.",
    // 'P'  'Q'   'R'   'S'   'T'   'U'   'V'   'W'
    "####. .###. ####. .#### ##### #...# #...# #...#",
    "#...# #...# #...# #.... ..#.. #...# #...# #...#",
    "#...# #...# #...# #.... ..#.. #...# #...# #...#",
    "####. #...# ####. .###. ..#.. #...# #...# #.#.#",
    "#.... #.#.# #.#.. ....# ..#.. #...# #...# #.#.#",
    "#.... #..#. #..#. ....# ..#.. #...# .#.#. ##.##",
    "#.... .##.# #...# ####. ..#.. .###. ..#.. #...#",
    // 'X'  'Y'   'Z'   '['   '\'   ']'   '^'   '_'
    "#...# #...# ##### .###. ..... .###. ..#.. .....",
    "#...# #...# ....# .#... #.... ...#. .#.#. .....",
    ".#.#. .#.#. ...#. .#... .#... ...#. #...# .....",
    "..#.. ..#.. ..#.. .#... ..#.. ...#. ..... .....",
    ".#.#. ..#.. .#... .#... ...#. ...#. ..... .....",
    "#...# ..#.. #.... .#... ....# ...#. ..... .....",
    "#...# ..#.. ##### .###. ..... .###. ..... #####",
};
// clang-format on

using Rows = std::array<uint8_t, 7>;

// Malformed art stops the build: a throw in a constant evaluation is a compile error.
consteval std::array<Rows, kGlyphCount> parseArt() {
    std::array<Rows, kGlyphCount> glyphs{};
    for (int line = 0; line < kBlockCount * kGlyphPixelsY; ++line) {
        const std::string_view art = kArt[line];
        if (art.size() != kArtLineLength) throw "font art: a line has the wrong length";
        const int block = line / kGlyphPixelsY;
        const int row = line % kGlyphPixelsY;
        for (int column = 0; column < kGlyphsPerBlock; ++column) {
            uint8_t bits = 0;
            for (int px = 0; px < kGlyphPixelsX; ++px) {
                const char pixel = art[static_cast<size_t>(column * (kGlyphPixelsX + 1) + px)];
                if (pixel != '#' && pixel != '.') throw "font art: pixel is neither # nor .";
                if (pixel == '#') bits |= static_cast<uint8_t>(1u << (kGlyphPixelsX - 1 - px));
            }
            glyphs[static_cast<size_t>(block * kGlyphsPerBlock + column)]
                  [static_cast<size_t>(row)] = bits;
        }
    }
    return glyphs;
}

constexpr std::array<Rows, kGlyphCount> kGlyphs = parseArt();
// A hollow full-cell rectangle: no real glyph fills both the top and bottom row edge
// to edge and the sides in between, so it cannot be mistaken for one.
constexpr Rows kBox = {0x1F, 0x11, 0x11, 0x11, 0x11, 0x11, 0x1F};
// Slightly lifted from black so the shadow of dark text on black still differs.
constexpr uint32_t kShadowRgb = 0x101010u;

void putPixel(uint8_t* rgba, uint32_t width, int64_t x, int64_t y, uint32_t colour) {
    uint8_t* p = rgba + (static_cast<size_t>(y) * width + static_cast<size_t>(x)) * 4;
    p[0] = static_cast<uint8_t>(colour >> 24);
    p[1] = static_cast<uint8_t>(colour >> 16);
    p[2] = static_cast<uint8_t>(colour >> 8);
    p[3] = static_cast<uint8_t>(colour);
}

// Fills the clipped scale x scale square of every lit pixel of `rows` at (x, y).
void drawGlyph(uint8_t* rgba, uint32_t width, uint32_t height, int64_t x, int64_t y,
               const Rows& rows, uint32_t colour, int scale) {
    const int64_t x_end = std::min<int64_t>(x + int64_t{kGlyphPixelsX} * scale, width);
    const int64_t y_end = std::min<int64_t>(y + int64_t{kGlyphPixelsY} * scale, height);
    for (int64_t py = std::max<int64_t>(y, 0); py < y_end; ++py) {
        const uint8_t bits = rows[static_cast<size_t>((py - y) / scale)];
        if (bits == 0) continue;
        for (int64_t px = std::max<int64_t>(x, 0); px < x_end; ++px) {
            const int64_t column = (px - x) / scale;
            if (bits & (1u << (kGlyphPixelsX - 1 - column))) putPixel(rgba, width, px, py, colour);
        }
    }
}

}  // namespace

const std::array<uint8_t, 7>* glyphRows(char c) {
    int code = static_cast<unsigned char>(c);
    if (code >= 'a' && code <= 'z') code -= 'a' - 'A';
    if (code < kFirstChar || code > kLastChar) return &kBox;
    return &kGlyphs[static_cast<size_t>(code - kFirstChar)];
}

void drawText(uint8_t* rgba, uint32_t width, uint32_t height, int x, int y, std::string_view text,
              uint32_t rgba_colour, int scale) {
    if (rgba == nullptr || scale < 1 || width == 0 || height == 0) return;
    const uint32_t shadow = (kShadowRgb << 8) | (rgba_colour & 0xFFu);
    // Two passes over the text so a glyph's shadow never covers its neighbour's pixels.
    for (int pass = 0; pass < 2; ++pass) {
        const uint32_t colour = pass == 0 ? shadow : rgba_colour;
        const int64_t offset = pass == 0 ? scale : 0;
        int64_t pen_x = x;
        int64_t pen_y = y;
        for (const char c : text) {
            if (c == '\n') {
                pen_x = x;
                pen_y += int64_t{kGlyphHeight} * scale;
                continue;
            }
            if (c != ' ') {
                drawGlyph(rgba, width, height, pen_x + offset, pen_y + offset, *glyphRows(c),
                          colour, scale);
            }
            pen_x += int64_t{kGlyphWidth} * scale;
        }
    }
}

int textWidth(std::string_view text, int scale) {
    size_t longest = 0;
    size_t current = 0;
    for (const char c : text) {
        current = c == '\n' ? 0 : current + 1;
        longest = std::max(longest, current);
    }
    return static_cast<int>(longest) * kGlyphWidth * std::max(scale, 0);
}

std::vector<uint32_t> packFontForGpu() {
    std::vector<uint32_t> packed(size_t{kGpuGlyphCount} * kGpuRowsPerGlyph, 0u);
    for (uint32_t g = 0; g < kGpuGlyphCount; ++g) {
        // 127 (DEL) is not printable; it carries the box for the shader's fallback.
        const char c = static_cast<char>(32 + g);
        const Rows& rows = g == kGpuBoxGlyph ? kBox : *glyphRows(c);
        for (size_t r = 0; r < rows.size(); ++r) packed[g * kGpuRowsPerGlyph + r] = rows[r];
    }
    return packed;
}

}  // namespace lantern::platform
