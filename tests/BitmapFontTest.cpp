// BitmapFont: glyph coverage and uniqueness, lowercase mapping, clipping, exact pixel
// counts of drawn text and the GPU packing.
#include <bit>
#include <set>
#include <vector>

#include <doctest/doctest.h>

#include "image/BitmapFont.h"

using namespace lantern::platform;

namespace {

constexpr uint32_t kWhite = 0xFFFFFFFFu;

struct Canvas {
    uint32_t width, height;
    std::vector<uint8_t> rgba;
    Canvas(uint32_t w, uint32_t h) : width(w), height(h), rgba(size_t{w} * h * 4, 0) {}
    uint32_t pixel(uint32_t x, uint32_t y) const {
        const uint8_t* p = &rgba[(size_t{y} * width + x) * 4];
        return uint32_t{p[0]} << 24 | uint32_t{p[1]} << 16 | uint32_t{p[2]} << 8 | p[3];
    }
    size_t count(uint32_t colour) const {
        size_t n = 0;
        for (uint32_t y = 0; y < height; ++y)
            for (uint32_t x = 0; x < width; ++x) n += pixel(x, y) == colour;
        return n;
    }
    size_t changed() const { return width * height - count(0); }
};

int litPixels(const std::array<uint8_t, 7>& rows) {
    int n = 0;
    for (const uint8_t row : rows) n += std::popcount(static_cast<unsigned>(row));
    return n;
}

// Pixels a glyph and its shadow (one pixel down-right) cover together, at scale 1.
int glyphAndShadowPixels(const std::array<uint8_t, 7>& rows) {
    int n = 0;
    for (int y = 0; y < kGlyphHeight; ++y) {
        for (int x = 0; x < kGlyphWidth; ++x) {
            const auto lit = [&rows](int gx, int gy) {
                if (gx < 0 || gy < 0 || gx >= kGlyphPixelsX || gy >= kGlyphPixelsY) return false;
                return (rows[static_cast<size_t>(gy)] >> (kGlyphPixelsX - 1 - gx) & 1u) != 0;
            };
            n += lit(x, y) || lit(x - 1, y - 1);
        }
    }
    return n;
}

}  // namespace

TEST_CASE("BitmapFont: every printable glyph 33..95 has pixels, space has none") {
    CHECK(litPixels(*glyphRows(' ')) == 0);
    for (int c = 33; c <= 95; ++c) {
        INFO("char ", c);
        CHECK(litPixels(*glyphRows(static_cast<char>(c))) > 0);
        for (const uint8_t row : *glyphRows(static_cast<char>(c))) CHECK(row < 32);
    }
}

TEST_CASE("BitmapFont: glyphs 32..95 and the box are pairwise different") {
    std::set<std::array<uint8_t, 7>> seen;
    for (int c = 32; c <= 95; ++c) {
        INFO("char ", c);
        CHECK(seen.insert(*glyphRows(static_cast<char>(c))).second);
    }
    const std::array<uint8_t, 7> box = *glyphRows('\x01');
    CHECK(seen.count(box) == 0);
}

TEST_CASE("BitmapFont: lowercase maps to uppercase, unknown characters to the box") {
    CHECK(*glyphRows('a') == *glyphRows('A'));
    for (char c = 'a'; c <= 'z'; ++c) CHECK(glyphRows(c) == glyphRows(static_cast<char>(c - 32)));
    const auto* box = glyphRows('~');
    for (const char c : {'`', '{', '|', '}', '~', '\x7f', '\t', '\0', '\xff', '\x80'}) {
        CHECK(glyphRows(c) == box);
    }
    CHECK(glyphRows('A') != box);
}

TEST_CASE("BitmapFont: drawText writes only inside the image") {
    // A guard band around a small image catches any write past its edges.
    constexpr uint32_t kW = 20, kH = 12, kGuard = 256;
    struct Placement {
        int x, y, scale;
    };
    for (const auto& [x, y, scale] :
         {Placement{-7, -5, 1}, Placement{15, 8, 1}, Placement{-30, 3, 2}, Placement{10, -9, 3},
          Placement{18, 10, 4}, Placement{-1000000, 0, 1}, Placement{0, 2000000000, 1},
          Placement{2000000000, 0, 5}}) {
        INFO("x ", x, " y ", y, " scale ", scale);
        std::vector<uint8_t> memory(kGuard * 2 + kW * kH * 4, 0xAB);
        uint8_t* image = memory.data() + kGuard;
        std::fill(image, image + kW * kH * 4, 0);
        drawText(image, kW, kH, x, y, "W#@8\nMB0", kWhite, scale);
        for (uint32_t i = 0; i < kGuard; ++i) {
            REQUIRE(memory[i] == 0xAB);
            REQUIRE(memory[kGuard + kW * kH * 4 + i] == 0xAB);
        }
    }
    // Partly visible text draws its visible part.
    Canvas canvas(kW, kH);
    drawText(canvas.rgba.data(), kW, kH, -3, -2, "#", kWhite);
    CHECK(canvas.count(kWhite) > 0);
    CHECK(canvas.count(kWhite) < static_cast<size_t>(litPixels(*glyphRows('#'))));
}

TEST_CASE("BitmapFont: drawn text has the pixel count its glyph bits give") {
    const std::string_view text = "P1 12 PTS 2:31";
    int lit = 0, covered = 0;
    for (const char c : text) {
        lit += litPixels(*glyphRows(c));
        covered += glyphAndShadowPixels(*glyphRows(c));
    }
    REQUIRE(lit > 0);
    for (const int scale : {1, 2, 3}) {
        INFO("scale ", scale);
        Canvas canvas(static_cast<uint32_t>(textWidth(text, scale)) + 4,
                      static_cast<uint32_t>(kGlyphHeight * scale) + 4);
        drawText(canvas.rgba.data(), canvas.width, canvas.height, 2, 2, text, kWhite, scale);
        CHECK(canvas.count(kWhite) == static_cast<size_t>(lit * scale * scale));
        CHECK(canvas.changed() == static_cast<size_t>(covered * scale * scale));
    }
    // The glyph's own pixels are where its bits say: the top row of 'P' is "####.".
    Canvas canvas(8, 10);
    drawText(canvas.rgba.data(), 8, 10, 1, 1, "P", 0xFF8000FFu);
    for (uint32_t x = 1; x <= 4; ++x) CHECK(canvas.pixel(x, 1) == 0xFF8000FFu);
    CHECK(canvas.pixel(5, 1) == 0);
    CHECK(canvas.pixel(0, 1) == 0);
    CHECK(textWidth("AB\nCDE", 2) == 3 * kGlyphWidth * 2);
}

TEST_CASE("BitmapFont: packFontForGpu matches glyphRows") {
    const std::vector<uint32_t> packed = packFontForGpu();
    REQUIRE(packed.size() == kGpuGlyphCount * kGpuRowsPerGlyph);
    for (uint32_t g = 0; g < kGpuGlyphCount; ++g) {
        INFO("glyph ", g);
        const auto& rows = *glyphRows(static_cast<char>(32 + g));
        for (uint32_t r = 0; r < 7; ++r) CHECK(packed[g * kGpuRowsPerGlyph + r] == rows[r]);
        CHECK(packed[g * kGpuRowsPerGlyph + 7] == 0u);
    }
    // The shader's fallback slot holds the box, and lowercase slots hold uppercase.
    CHECK(packed[kGpuBoxGlyph * kGpuRowsPerGlyph] == (*glyphRows('\x01'))[0]);
    CHECK(packed[('a' - 32) * kGpuRowsPerGlyph + 3] == packed[('A' - 32) * kGpuRowsPerGlyph + 3]);
}
