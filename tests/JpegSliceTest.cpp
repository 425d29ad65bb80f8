#include <doctest/doctest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

#include "net/Messages.h"
#include "stream/JpegSliceDecoder.h"
#include "stream/JpegSlicer.h"

using namespace lantern::stream;

namespace {

// The rectangle a slice's FrameSlice header would name.
SliceRect rectOf(const JpegSlice& slice) {
    return {slice.x, slice.y, slice.width, slice.height};
}

struct TestFrame {
    uint32_t width = 0;
    uint32_t height = 0;
    size_t pitch = 0;
    std::vector<uint8_t> pixels;

    RgbaFrameView view() const { return {pixels.data(), width, height, pitch}; }
    RgbaFrameBuffer buffer() { return {pixels.data(), width, height, pitch}; }
};

TestFrame blankFrame(uint32_t width, uint32_t height, size_t pad = 0) {
    TestFrame frame{width, height, size_t{width} * 4 + pad, {}};
    frame.pixels.assign(frame.pitch * height, 0);
    return frame;
}

// Gradients (the bulk of a rendered view) plus detail: rings, a fine checker patch
// and mild noise, so slices of very different cost appear in one frame. `phase`
// moves everything, giving a different "next frame".
TestFrame syntheticFrame(uint32_t width, uint32_t height, uint32_t phase = 0, size_t pad = 0,
                         int grain = 3) {
    TestFrame frame = blankFrame(width, height, pad);
    uint32_t noise = 12345u + phase;
    for (uint32_t y = 0; y < height; ++y) {
        for (uint32_t x = 0; x < width; ++x) {
            uint8_t* p = &frame.pixels[y * frame.pitch + size_t{x} * 4];
            const uint32_t xs = x + phase * 7;
            double r = 255.0 * xs / (width + phase * 7), g = 255.0 * y / height;
            double b = 128.0 + 100.0 * std::sin((xs + y) * 0.02);
            const double dx = double(xs) - width * 0.3, dy = double(y) - height * 0.5;
            if (dx * dx + dy * dy < 90.0 * 90.0)
                g = 128.0 + 120.0 * std::sin(std::sqrt(dx * dx + dy * dy) * 0.15);
            if (x > width * 0.6 && x < width * 0.8 && y > height * 0.2 && y < height * 0.4)
                r = ((x / 8 + y / 8) % 2) ? 200.0 : 60.0;
            noise = noise * 1664525u + 1013904223u;
            const double n = double((noise >> 24) % uint32_t(grain)) - double(grain / 2);
            p[0] = uint8_t(std::clamp(r + n, 0.0, 255.0));
            p[1] = uint8_t(std::clamp(g + n, 0.0, 255.0));
            p[2] = uint8_t(std::clamp(b + n, 0.0, 255.0));
            p[3] = 255;
        }
    }
    return frame;
}

double psnr(const TestFrame& a, const TestFrame& b, uint32_t y0 = 0, uint32_t y1 = 0) {
    if (y1 == 0) y1 = a.height;
    double sum = 0.0;
    size_t count = 0;
    for (uint32_t y = y0; y < y1; ++y) {
        for (uint32_t x = 0; x < a.width; ++x) {
            for (int c = 0; c < 3; ++c) {
                const double d = double(a.pixels[y * a.pitch + x * 4 + c]) -
                                 double(b.pixels[y * b.pitch + x * 4 + c]);
                sum += d * d;
                ++count;
            }
        }
    }
    const double mse = sum / double(count);
    return mse == 0.0 ? 99.0 : 10.0 * std::log10(255.0 * 255.0 / mse);
}

bool bandEqual(const TestFrame& a, const TestFrame& b, uint32_t y, uint32_t height) {
    for (uint32_t row = y; row < y + height; ++row) {
        if (std::memcmp(&a.pixels[row * a.pitch], &b.pixels[row * b.pitch], size_t{a.width} * 4))
            return false;
    }
    return true;
}

void decodeAll(JpegSliceDecoder& decoder, const SlicedFrame& sliced, int quality, TestFrame& out,
               int skip = -1) {
    for (size_t i = 0; i < sliced.slices.size(); ++i) {
        if (int(i) == skip) continue;
        const JpegSlice& slice = sliced.slices[i];
        const lantern::Result<void> decoded =
            decoder.decodeSlice(quality, rectOf(slice), slice.bytes, out.buffer());
        REQUIRE_MESSAGE(decoded.ok(), (decoded.ok() ? "" : decoded.error()));
    }
}

// The geometry contract: raster order; full-width bands of whole MCU rows, or column
// tiles of one MCU row on the kTileGrid grid; every pixel covered exactly once.
void checkGeometry(const SlicedFrame& sliced, uint32_t width, uint32_t height,
                   const SliceConfig& config) {
    const uint32_t mcu = mcuHeight(config.subsampling);
    std::vector<uint8_t> covered(size_t{width} * height, 0);
    uint32_t next_x = 0;
    uint32_t next_y = 0;
    for (const JpegSlice& slice : sliced.slices) {
        REQUIRE(slice.width > 0);
        REQUIRE(slice.height > 0);
        CHECK(slice.over_budget == (slice.bytes.size() > config.byte_budget));
        if (slice.over_budget) CHECK(slice.width <= kTileGrid);
        if (slice.over_budget) CHECK(slice.height <= mcu);
        CHECK(slice.x == next_x);
        CHECK(slice.y == next_y);
        CHECK(slice.x % kTileGrid == 0);
        CHECK(slice.y % mcu == 0);
        const bool last_in_row = slice.x + slice.width == width;
        if (!last_in_row) CHECK(slice.width % kTileGrid == 0);
        if (slice.width < width) CHECK(slice.height <= mcu);  // tiles are one MCU row
        if (slice.y + slice.height < height) CHECK(slice.height % mcu == 0);
        REQUIRE(slice.x + slice.width <= width);
        REQUIRE(slice.y + slice.height <= height);
        for (uint32_t y = slice.y; y < slice.y + slice.height; ++y)
            for (uint32_t x = slice.x; x < slice.x + slice.width; ++x)
                ++covered[size_t{y} * width + x];
        next_x = last_in_row ? 0 : slice.x + slice.width;
        if (last_in_row) next_y = slice.y + slice.height;
    }
    CHECK(next_y == height);
    CHECK(std::all_of(covered.begin(), covered.end(), [](uint8_t n) { return n == 1; }));
}

// Checks the slice geometry contract and returns the total PSNR after decoding.
double roundTrip(const TestFrame& source, const SliceConfig& config, bool require_budget = true) {
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), config);
    REQUIRE(sliced.ok());
    if (require_budget) CHECK(sliced->withinBudget());
    checkGeometry(*sliced, source.width, source.height, config);
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(config.quality, sliced->tables->bytes).ok());
    TestFrame out = blankFrame(source.width, source.height);
    decodeAll(decoder, *sliced, config.quality, out);
    CHECK(decoder.stats().decoded == sliced->slices.size());
    return psnr(source, out);
}

}  // namespace

TEST_CASE("JpegSlice: 640x360 q75 slices fit the budget, decode alone and match") {
    const TestFrame source = syntheticFrame(640, 360);
    const SliceConfig config;  // q75, 4:2:0, 1100 bytes
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), config);
    REQUIRE(sliced.ok());
    REQUIRE(sliced->slices.size() > 4);
    CHECK(roundTrip(source, config) >= 30.0);

    // Each band alone, with a fresh decoder that has only the tables.
    for (const JpegSlice& slice : sliced->slices) {
        JpegSliceDecoder decoder;
        REQUIRE(decoder.setTables(75, sliced->tables->bytes).ok());
        TestFrame out = blankFrame(640, 360);
        REQUIRE(decoder.decodeSlice(75, rectOf(slice), slice.bytes, out.buffer()).ok());
        CHECK(psnr(source, out, slice.y, slice.y + slice.height) >= 30.0);
        if (slice.y > 0) CHECK(bandEqual(out, blankFrame(640, 360), 0, slice.y));
    }

    const lantern::Result<std::span<const uint8_t>> whole =
        slicer.encodeWhole(source.view(), config);
    REQUIRE(whole.ok());
    const double ratio = double(sliced->total_bytes) / double(whole->size());
    std::string bands;
    for (const JpegSlice& slice : sliced->slices)
        bands += std::to_string(slice.height) + ":" + std::to_string(slice.bytes.size()) + " ";
    MESSAGE("bands (height:bytes) " << bands);
    MESSAGE("640x360 q75: " << sliced->slices.size() << " slices, " << sliced->total_bytes
                            << " bytes (+" << sliced->tables->bytes.size() << " tables once) vs "
                            << whole->size() << " whole: ratio " << ratio << ", "
                            << sliced->trial_encodes << " band encodes");
    CHECK(ratio <= 1.15);
}

TEST_CASE("JpegSlice: a smooth frame gets tall bands, still within budget and ratio") {
    TestFrame source = blankFrame(640, 360);
    for (uint32_t y = 0; y < 360; ++y) {
        for (uint32_t x = 0; x < 640; ++x) {
            uint8_t* p = &source.pixels[y * source.pitch + x * 4];
            p[0] = uint8_t(x * 255 / 640);
            p[1] = uint8_t(y * 255 / 360);
            p[2] = uint8_t(128 + 60 * std::sin(x * 0.01));
            p[3] = 255;
        }
    }
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), {});
    REQUIRE(sliced.ok());
    CHECK(sliced->withinBudget());
    uint32_t tallest = 0;
    for (const JpegSlice& slice : sliced->slices) tallest = std::max(tallest, slice.height);
    CHECK(tallest >= 32);  // more than one MCU row a band
    lantern::Result<std::span<const uint8_t>> whole = slicer.encodeWhole(source.view(), {});
    REQUIRE(whole.ok());
    const double ratio = double(sliced->total_bytes) / double(whole->size());
    MESSAGE("smooth 640x360 q75: " << sliced->slices.size() << " slices (tallest " << tallest
                                   << " px), " << sliced->total_bytes << " bytes vs "
                                   << whole->size() << " whole: ratio " << ratio << ", "
                                   << sliced->trial_encodes << " band encodes");
    CHECK(ratio <= 1.15);
    CHECK(roundTrip(source, {}) >= 30.0);
}

// Speed is the bench's business (DESIGN: never timed tests); this checks the steady
// state does the work once: predicted band heights fit, buffers are reused.
TEST_CASE("JpegSlice: steady-state frames reuse the band prediction and the buffers") {
    const TestFrame source = syntheticFrame(640, 360);
    JpegSlicer slicer;
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(75, slicer.tables(75)->bytes).ok());
    TestFrame out = blankFrame(640, 360);
    REQUIRE(slicer.encode(source.view(), {}).ok());  // warm-up: learns the row costs
    uint32_t trials = 0;
    size_t slices = 0;
    for (int run = 0; run < 5; ++run) {
        lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), {});
        REQUIRE(sliced.ok());
        decodeAll(decoder, *sliced, 75, out);
        trials = sliced->trial_encodes;
        slices = sliced->slices.size();
    }
    CHECK(trials <= slices + slices / 4);  // prediction from the last frame mostly fits
    const uint8_t* first = slicer.encode(source.view(), {})->slices[0].bytes.data();
    CHECK(slicer.encode(source.view(), {})->slices[0].bytes.data() == first);
}

TEST_CASE("JpegSlice: a dropped slice keeps the previous frame's band") {
    const TestFrame first = syntheticFrame(640, 360, 0);
    const TestFrame second = syntheticFrame(640, 360, 5);
    JpegSlicer slicer;
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(75, slicer.tables(75)->bytes).ok());
    TestFrame shown = blankFrame(640, 360);
    {
        lantern::Result<SlicedFrame> a = slicer.encode(first.view(), {});
        REQUIRE(a.ok());
        decodeAll(decoder, *a, 75, shown);
    }
    const TestFrame previous = shown;
    lantern::Result<SlicedFrame> b = slicer.encode(second.view(), {});
    REQUIRE(b.ok());
    TestFrame complete = blankFrame(640, 360);
    decodeAll(decoder, *b, 75, complete);
    const int dropped = int(b->slices.size() / 2);
    decodeAll(decoder, *b, 75, shown, dropped);
    for (size_t i = 0; i < b->slices.size(); ++i) {
        const JpegSlice& slice = b->slices[i];
        if (int(i) == dropped) {
            CHECK(bandEqual(shown, previous, slice.y, slice.height));
            CHECK_FALSE(bandEqual(shown, complete, slice.y, slice.height));
        } else {
            CHECK(bandEqual(shown, complete, slice.y, slice.height));
        }
    }
}

TEST_CASE("JpegSlice: truncated, garbage and mis-sized slices are rejected") {
    const TestFrame source = syntheticFrame(640, 360);
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), {});
    REQUIRE(sliced.ok());
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(75, sliced->tables->bytes).ok());
    TestFrame shown = blankFrame(640, 360);
    decodeAll(decoder, *sliced, 75, shown);
    const TestFrame before = shown;
    const JpegSlice& slice = sliced->slices[1];

    const std::span<const uint8_t> truncated = slice.bytes.first(slice.bytes.size() / 2);
    const lantern::Result<void> cut =
        decoder.decodeSlice(75, rectOf(slice), truncated, shown.buffer());
    REQUIRE_FALSE(cut.ok());
    MESSAGE("truncated: " << cut.error());

    std::vector<uint8_t> garbage(700);
    uint32_t state = 99;
    for (uint8_t& byte : garbage) byte = uint8_t((state = state * 1103515245u + 12345u) >> 16);
    CHECK_FALSE(decoder.decodeSlice(75, rectOf(slice), garbage, shown.buffer()).ok());
    garbage[0] = 0xFF;  // a plausible start, then noise
    garbage[1] = 0xD8;
    CHECK_FALSE(decoder.decodeSlice(75, rectOf(slice), garbage, shown.buffer()).ok());

    // A band running past the bottom of the frame, a narrower slice running past its
    // right edge, and one that starts outside it.
    CHECK_FALSE(
        decoder.decodeSlice(75, {0, 352, slice.width, slice.height}, slice.bytes, shown.buffer())
            .ok());
    JpegSlicer other;
    lantern::Result<SlicedFrame> narrow = other.encode(syntheticFrame(320, 64).view(), {});
    REQUIRE(narrow.ok());
    CHECK_FALSE(decoder
                    .decodeSlice(75, {336, 0, 320, narrow->slices[0].height},
                                 narrow->slices[0].bytes, shown.buffer())
                    .ok());
    CHECK_FALSE(decoder
                    .decodeSlice(75, {640, 0, 320, narrow->slices[0].height},
                                 narrow->slices[0].bytes, shown.buffer())
                    .ok());

    // A whole JPEG of the right width: decodable, but its own tables would replace the
    // shared ones for every later slice.
    const TestFrame strip = syntheticFrame(640, 16);
    lantern::Result<std::span<const uint8_t>> with_tables = other.encodeWhole(strip.view(), {50});
    REQUIRE(with_tables.ok());
    const lantern::Result<void> own =
        decoder.decodeSlice(75, {0, 0, 640, 16}, *with_tables, shown.buffer());
    REQUIRE_FALSE(own.ok());
    CHECK(own.error().find("tables") != std::string::npos);

    CHECK(decoder.stats().rejected == 7);
    CHECK(decoder.stats().decoded == sliced->slices.size());
    CHECK(shown.pixels == before.pixels);
    // Still usable after rejections.
    CHECK(decoder.decodeSlice(75, rectOf(slice), slice.bytes, shown.buffer()).ok());
    CHECK(shown.pixels == before.pixels);
}

TEST_CASE("JpegSlice: a quality change uses that quality's tables blob") {
    const TestFrame source = syntheticFrame(640, 360);
    JpegSlicer slicer;
    const JpegTables* q75 = slicer.tables(75);
    const JpegTables* q50 = slicer.tables(50);
    REQUIRE(q75 != nullptr);
    REQUIRE(q50 != nullptr);
    CHECK(slicer.tables(75) == q75);  // cached, not rebuilt
    CHECK(q75->bytes != q50->bytes);
    CHECK(slicer.tables(39) == nullptr);
    CHECK(slicer.tables(91) == nullptr);

    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(75, q75->bytes).ok());
    lantern::Result<SlicedFrame> low = slicer.encode(source.view(), {50});
    REQUIRE(low.ok());
    CHECK(low->tables == q50);
    TestFrame shown = blankFrame(640, 360);
    const JpegSlice& first = low->slices[0];
    CHECK_FALSE(decoder.decodeSlice(50, rectOf(first), first.bytes, shown.buffer()).ok());
    REQUIRE(decoder.setTables(50, q50->bytes).ok());
    decodeAll(decoder, *low, 50, shown);
    CHECK(psnr(source, shown) >= 28.0);
    // And back: slices of q75 decode with the q75 tables again.
    lantern::Result<SlicedFrame> high = slicer.encode(source.view(), {75});
    REQUIRE(high.ok());
    CHECK(high->slices.size() > low->slices.size());
    decodeAll(decoder, *high, 75, shown);
    CHECK(psnr(source, shown) >= 30.0);
    CHECK_FALSE(decoder.setTables(60, std::vector<uint8_t>{1, 2, 3}).ok());
}

TEST_CASE("JpegSlice: every quality's tables blob stands alone, whatever was built first") {
    const TestFrame source = syntheticFrame(640, 360);
    JpegSlicer slicer;
    REQUIRE(slicer.tables(75) != nullptr);
    const JpegTables* later = slicer.tables(60);  // built second: DHT already "sent"
    REQUIRE(later != nullptr);
    JpegSlicer fresh;
    REQUIRE(fresh.tables(60) != nullptr);
    CHECK(later->bytes == fresh.tables(60)->bytes);
    // A peer that only ever got quality 60 (it joined after a quality step).
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(60, later->bytes).ok());
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), {60});
    REQUIRE(sliced.ok());
    TestFrame out = blankFrame(640, 360);
    decodeAll(decoder, *sliced, 60, out);
    CHECK(psnr(source, out) >= 29.0);
}

TEST_CASE("JpegSlice: 1280x720 with padded rows and 4:4:4 also work") {
    const TestFrame source = syntheticFrame(1280, 720, 3, 64);
    // A 1280-px MCU row of this content needs more than one datagram at q75: those rows
    // are cut into column tiles, and every slice fits.
    CHECK(roundTrip(source, {}) >= 30.0);
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), {});
    REQUIRE(sliced.ok());
    CHECK(sliced->tiled_rows > 0);
    MESSAGE("1280x720 q75: " << sliced->slices.size() << " slices, " << sliced->tiled_rows
                             << " of 45 rows tiled, " << sliced->total_bytes << " bytes");
    SliceConfig full;
    full.subsampling = Subsampling::k444;
    full.quality = 50;
    CHECK(roundTrip(source, full) >= 30.0);
}

TEST_CASE("JpegSlice: 1280x720 q90 detail is cut into column tiles that fit and cover once") {
    static_assert(kDefaultSliceBudget <= lantern::net::kMaxSliceJpegBytes);
    const TestFrame source = syntheticFrame(1280, 720, 0, 0, 17);  // strong grain
    SliceConfig config;
    config.quality = 90;
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), config);
    REQUIRE(sliced.ok());
    CHECK(sliced->withinBudget());
    CHECK(sliced->tiled_rows == 45);  // every row: grain everywhere
    checkGeometry(*sliced, 1280, 720, config);
    size_t tiles = 0;
    size_t largest = 0;
    for (const JpegSlice& slice : sliced->slices) {
        CHECK(slice.bytes.size() <= kDefaultSliceBudget);
        tiles += slice.width < 1280 ? 1 : 0;
        largest = std::max(largest, slice.bytes.size());
    }
    CHECK(tiles > 45);
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(90, sliced->tables->bytes).ok());
    TestFrame out = blankFrame(1280, 720);
    decodeAll(decoder, *sliced, 90, out);
    const double quality_db = psnr(source, out);
    CHECK(quality_db >= 33.0);
    const lantern::Result<std::span<const uint8_t>> whole =
        slicer.encodeWhole(source.view(), config);
    REQUIRE(whole.ok());
    const double ratio = double(sliced->total_bytes) / double(whole->size());
    MESSAGE("1280x720 q90 grain: " << sliced->slices.size() << " slices (" << tiles
                                   << " tiles, largest " << largest << " bytes), "
                                   << sliced->total_bytes << " bytes vs " << whole->size()
                                   << " whole: ratio " << ratio << ", PSNR " << quality_db
                                   << " dB, " << sliced->trial_encodes << " encodes");
    CHECK(ratio <= 1.25);

    // The next frame predicts tile widths from this one: few re-cuts, same store.
    const uint8_t* store = sliced->slices[0].bytes.data();
    const TestFrame next = syntheticFrame(1280, 720, 1, 0, 17);
    lantern::Result<SlicedFrame> again = slicer.encode(next.view(), config);
    REQUIRE(again.ok());
    CHECK(again->withinBudget());
    checkGeometry(*again, 1280, 720, config);
    CHECK(again->trial_encodes <= again->slices.size() + again->slices.size() / 4);
    CHECK(again->slices[0].bytes.data() == store);
    decodeAll(decoder, *again, 90, out);
    CHECK(psnr(next, out) >= 33.0);
}

TEST_CASE("JpegSlice: one MCU row over budget is reported, bad input refused") {
    const TestFrame source = syntheticFrame(640, 360);
    JpegSlicer slicer;
    SliceConfig tight;
    tight.quality = 90;
    tight.byte_budget = 100;  // less than some single 16x16 tiles of the checker need
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), tight);
    REQUIRE(sliced.ok());
    CHECK_FALSE(sliced->withinBudget());
    checkGeometry(*sliced, 640, 360, tight);  // over budget only as one 16x16 tile
    uint32_t over = 0;
    for (const JpegSlice& slice : sliced->slices) over += slice.over_budget ? 1 : 0;
    CHECK(over == sliced->over_budget_slices);
    CHECK(over < sliced->slices.size() / 2);
    CHECK_FALSE(slicer.encode(source.view(), {30}).ok());
    RgbaFrameView bad = source.view();
    bad.row_pitch = 100;
    CHECK_FALSE(slicer.encode(bad, {}).ok());
    CHECK(slicer.encode(source.view(), {}).ok());  // still fine afterwards
}

TEST_CASE("JpegSlice: flipped bytes never crash the decoder and are always accounted") {
    const TestFrame source = syntheticFrame(640, 360);
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), {});
    REQUIRE(sliced.ok());
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(75, sliced->tables->bytes).ok());
    TestFrame shown = blankFrame(640, 360);
    uint32_t state = 7;
    constexpr int kTries = 300;
    for (int attempt = 0; attempt < kTries; ++attempt) {
        const JpegSlice& slice = sliced->slices[size_t(attempt) % sliced->slices.size()];
        std::vector<uint8_t> bytes(slice.bytes.begin(), slice.bytes.end());
        for (int flip = 0; flip < 3; ++flip) {
            state = state * 1664525u + 1013904223u;
            bytes[(state >> 8) % bytes.size()] ^= uint8_t(1u << ((state >> 4) % 8));
        }
        // Either outcome is fine (a flip in entropy data may decode to other pixels);
        // what matters is no abort and every slice counted once.
        (void)decoder.decodeSlice(75, rectOf(slice), bytes, shown.buffer());
    }
    const SliceDecodeStats& stats = decoder.stats();
    CHECK(stats.decoded + stats.rejected == uint64_t(kTries));
    MESSAGE("bit flips: " << stats.rejected << " of " << kTries << " rejected");
    // And it still decodes clean slices afterwards.
    decodeAll(decoder, *sliced, 75, shown);
    CHECK(psnr(source, shown) >= 30.0);
}

TEST_CASE("JpegSlice: a JPEG whose size differs from its slice header's rectangle is skipped") {
    const TestFrame source = syntheticFrame(640, 360);
    JpegSlicer slicer;
    lantern::Result<SlicedFrame> sliced = slicer.encode(source.view(), {});
    REQUIRE(sliced.ok());
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(75, sliced->tables->bytes).ok());
    TestFrame shown = blankFrame(640, 360);
    const TestFrame before = shown;
    const JpegSlice& slice = sliced->slices[1];
    REQUIRE(slice.height >= 16);
    // The JPEG fits the frame at its position, but the header claims another tile: a
    // taller one, a shorter one, a narrower one.
    const SliceRect lies[] = {{slice.x, slice.y, slice.width, slice.height + 16},
                              {slice.x, slice.y, slice.width, slice.height - 8},
                              {slice.x, slice.y, slice.width / 2, slice.height}};
    for (const SliceRect& rect : lies) {
        CAPTURE(rect.width);
        CAPTURE(rect.height);
        const lantern::Result<void> r = decoder.decodeSlice(75, rect, slice.bytes, shown.buffer());
        REQUIRE_FALSE(r.ok());
        CHECK(r.error().find("its slice header says " + std::to_string(rect.width) + "x" +
                             std::to_string(rect.height)) != std::string::npos);
    }
    // Rectangles that overflow or leave the frame are refused before libjpeg runs.
    CHECK_FALSE(
        decoder
            .decodeSlice(75, {0xFFFFFFF0u, slice.y, 32, slice.height}, slice.bytes, shown.buffer())
            .ok());
    CHECK_FALSE(
        decoder.decodeSlice(75, {0, slice.y, 0, slice.height}, slice.bytes, shown.buffer()).ok());
    CHECK(decoder.stats().rejected == 5);
    CHECK(decoder.stats().decoded == 0);
    CHECK(shown.pixels == before.pixels);
    CHECK(decoder.decodeSlice(75, rectOf(slice), slice.bytes, shown.buffer()).ok());
}
