// FrameAssembler: which slices still change the picture, and per-frame delivery books
// (complete / partial / presented) for telemetry.
#include <doctest/doctest.h>

#include "net/FrameAssembler.h"

using namespace lantern::net;

namespace {

// Frame `id` of a 64x48 view cut into three 64x16 bands.
FrameSlice band(uint32_t id, uint8_t index, uint16_t width = 64, uint16_t height = 48) {
    FrameSlice s;
    s.frame_id = id;
    s.slice_index = index;
    s.slice_count = uint8_t(height / 16);
    s.view_width = width;
    s.view_height = height;
    s.x = 0;
    s.y = uint16_t(index * 16);
    s.width = width;
    s.height = 16;
    s.quality = 75;
    s.last_input_applied = id * 2;
    return s;
}

}  // namespace

TEST_CASE("net assembler: a complete frame, then a duplicate") {
    FrameAssembler a;
    for (uint8_t i = 0; i < 3; ++i) CHECK(a.accept(band(1, i), 100 + i) == SliceVerdict::Decode);
    CHECK(a.accept(band(1, 1), 200) == SliceVerdict::Duplicate);
    CHECK(a.dirty());
    CHECK(a.presented(300) == 1);
    CHECK_FALSE(a.dirty());
    auto all = a.takeAll();
    REQUIRE(all.size() == 1);
    CHECK(all[0].complete());
    CHECK(all[0].first_receive_us == 100);
    CHECK(all[0].last_receive_us == 102);
    CHECK(all[0].presented_us == 300);
    CHECK(all[0].last_input_applied == 2);
}

TEST_CASE("net assembler: a late slice of an older frame never paints over a newer one") {
    FrameAssembler a;
    CHECK(a.accept(band(2, 0), 10) == SliceVerdict::Decode);
    CHECK(a.accept(band(1, 0), 11) == SliceVerdict::Superseded);  // same band, older frame
    CHECK(a.accept(band(1, 1), 12) == SliceVerdict::Decode);      // band 1 has nothing newer
    a.presented(20);
    // Frame 2 is on screen now: frame 1 is closed, partial (2 of 3 slices).
    CHECK(a.accept(band(1, 2), 21) == SliceVerdict::TooOld);
    auto retired = a.takeRetired();
    REQUIRE(retired.size() == 1);
    CHECK(retired[0].frame_id == 1);
    CHECK_FALSE(retired[0].complete());
    CHECK(retired[0].slices_received == 2);
    CHECK(retired[0].slices_decoded == 1);
}

TEST_CASE("net assembler: a resize drops late slices of the old size") {
    FrameAssembler a;
    CHECK(a.accept(band(5, 0), 1) == SliceVerdict::Decode);
    CHECK(a.accept(band(6, 0, 32, 32), 2) == SliceVerdict::Decode);
    CHECK(a.width() == 32);
    CHECK(a.accept(band(5, 1), 3) == SliceVerdict::StaleSize);
}

TEST_CASE("net assembler: books stay bounded under a flood of frames") {
    FrameAssembler a;
    for (uint32_t id = 1; id <= 1000; ++id) a.accept(band(id, 0), id);
    auto all = a.takeAll();
    CHECK(all.size() == 1000);  // every frame reported once, none lost from the books
    for (uint32_t id = 1; id <= 1000; ++id) a.accept(band(id + 1000, 1), id);
    CHECK(a.takeRetired().size() == 1000 - FrameAssembler::kTrackedFrames);
}
