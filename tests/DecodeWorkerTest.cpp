// DecodeWorker (the thin peer's decode thread): real slices from JpegSlicer decode into
// the right band; a corrupt or truncated slice is skipped and counted and the previous
// pixels of its band stay; a slice before its tables is reported, not decoded.
#include <doctest/doctest.h>

#include <chrono>
#include <thread>

#include "StreamTestUtil.h"
#include "stream/DecodeWorker.h"
#include "stream/JpegSlicer.h"
#include "telemetry/TelemetrySink.h"

using namespace lantern;
using namespace lantern::stream;

namespace {

std::vector<DecodeResult> waitResults(DecodeWorker& w, size_t n) {
    std::vector<DecodeResult> out;
    for (int i = 0; i < 500 && out.size() < n; ++i) {
        w.drainResults(out);
        if (out.size() < n) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
    return out;
}

std::vector<uint8_t> frameCopy(DecodeWorker& w) {
    std::vector<uint8_t> out;
    w.withFrame([&](const uint8_t* p, uint32_t width, uint32_t height) {
        out.assign(p, p + size_t(width) * height * 4);
    });
    return out;
}

DecodeJob sliceJob(const JpegSlice& s, uint32_t frame, uint32_t w, uint32_t h) {
    DecodeJob j;
    j.quality = 75;
    j.frame_id = frame;
    j.view_width = uint16_t(w);
    j.view_height = uint16_t(h);
    j.x = uint16_t(s.x);
    j.y = uint16_t(s.y);
    j.bytes.assign(s.bytes.begin(), s.bytes.end());
    return j;
}

}  // namespace

TEST_CASE("decode worker: a corrupt slice is skipped and counted, its band keeps the old pixels") {
    constexpr uint32_t w = 256, h = 128;
    const auto a = test::photoLikeFrame(w, h, 1);
    const auto b = test::photoLikeFrame(w, h, 9);
    JpegSlicer slicer;
    DecodeWorker worker(&telemetry::steadyMicros);
    // A slice before any tables: reported, nothing decoded.
    auto first = slicer.encode({a.data(), w, h, size_t(w) * 4}, {});
    REQUIRE(first);
    REQUIRE(first->slices.size() >= 3);
    worker.push(sliceJob(first->slices[0], 1, w, h));
    auto r = waitResults(worker, 1);
    REQUIRE(r.size() == 1);
    CHECK(r[0].status == DecodeResult::Status::NoTables);
    CHECK(worker.version() == 0);
    // Tables, then frame 1 whole.
    DecodeJob tables;
    tables.kind = DecodeJob::Kind::Tables;
    tables.quality = 75;
    tables.bytes = first->tables->bytes;
    worker.push(std::move(tables));
    for (const auto& s : first->slices) worker.push(sliceJob(s, 1, w, h));
    r = waitResults(worker, first->slices.size());
    REQUIRE(r.size() == first->slices.size());
    for (const auto& x : r) CHECK(x.status == DecodeResult::Status::Decoded);
    const std::vector<uint8_t> frame1 = frameCopy(worker);
    // Frame 2: every slice, but slice 1 is corrupted (its entropy data overwritten) and
    // slice 2 truncated.
    auto second = slicer.encode({b.data(), w, h, size_t(w) * 4}, {});
    REQUIRE(second);
    const std::vector<JpegSlice> slices(second->slices.begin(), second->slices.end());
    for (size_t i = 0; i < slices.size(); ++i) {
        DecodeJob j = sliceJob(slices[i], 2, w, h);
        if (i == 1)
            for (size_t k = j.bytes.size() / 3; k < j.bytes.size() - 2; ++k) j.bytes[k] = 0xFF;
        if (i == 2) j.bytes.resize(j.bytes.size() / 2);
        worker.push(std::move(j));
    }
    r = waitResults(worker, slices.size());
    REQUIRE(r.size() == slices.size());
    CHECK(r[0].status == DecodeResult::Status::Decoded);
    CHECK(r[1].status == DecodeResult::Status::Corrupt);
    CHECK(r[2].status == DecodeResult::Status::Corrupt);
    CHECK(!r[1].error.empty());
    const std::vector<uint8_t> frame2 = frameCopy(worker);
    const auto band = [&](const std::vector<uint8_t>& px, const JpegSlice& s) {
        std::vector<uint8_t> out;
        for (uint32_t y = s.y; y < s.y + s.height; ++y)
            out.insert(out.end(), px.begin() + (size_t(y) * w + s.x) * 4,
                       px.begin() + (size_t(y) * w + s.x + s.width) * 4);
        return out;
    };
    // Bands 1 and 2 still show frame 1 exactly; band 0 changed to frame 2.
    CHECK(band(frame2, slices[1]) == band(frame1, slices[1]));
    CHECK(band(frame2, slices[2]) == band(frame1, slices[2]));
    CHECK(band(frame2, slices[0]) != band(frame1, slices[0]));
}
