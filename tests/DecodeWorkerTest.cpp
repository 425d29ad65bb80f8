// DecodeWorker (the thin peer's decode thread): real slices from JpegSlicer decode into
// the right band; a corrupt or truncated slice is skipped and counted and the previous
// pixels of its band stay; a slice before its tables is reported, not decoded; a slice
// whose JPEG is not the size its header says is skipped; the frame buffer is never
// reallocated; the queue never holds more than its capacity, tables included.
#include <doctest/doctest.h>

#include <algorithm>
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
    j.width = uint16_t(s.width);
    j.height = uint16_t(s.height);
    j.bytes.assign(s.bytes.begin(), s.bytes.end());
    return j;
}

DecodeJob tablesJob(int quality, std::vector<uint8_t> bytes) {
    DecodeJob j;
    j.kind = DecodeJob::Kind::Tables;
    j.quality = quality;
    j.bytes = std::move(bytes);
    return j;
}

const uint8_t* framePointer(DecodeWorker& w, uint32_t& width, uint32_t& height) {
    const uint8_t* at = nullptr;
    w.withFrame([&](const uint8_t* p, uint32_t fw, uint32_t fh) {
        at = p;
        width = fw;
        height = fh;
    });
    return at;
}

}  // namespace

TEST_CASE("decode worker: a corrupt slice is skipped and counted, its band keeps the old pixels") {
    constexpr uint32_t w = 256, h = 128;
    const auto a = test::photoLikeFrame(w, h, 1);
    const auto b = test::photoLikeFrame(w, h, 9);
    JpegSlicer slicer;
    // One thread: the results below are read in queue order.
    DecodeWorker worker(&telemetry::steadyMicros, 1024, net::kMaxViewSide, 1);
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

TEST_CASE("decode worker: a slice whose JPEG differs from its header's tile is skipped") {
    constexpr uint32_t w = 256, h = 128;
    const auto a = test::photoLikeFrame(w, h, 1);
    JpegSlicer slicer;
    DecodeWorker worker(&telemetry::steadyMicros);
    auto sliced = slicer.encode({a.data(), w, h, size_t(w) * 4}, {});
    REQUIRE(sliced);
    REQUIRE(sliced->slices.size() >= 2);
    worker.push(tablesJob(75, sliced->tables->bytes));
    DecodeJob taller = sliceJob(sliced->slices[0], 1, w, h);
    taller.height = uint16_t(taller.height + 16);  // the JPEG is 16 rows shorter
    DecodeJob narrower = sliceJob(sliced->slices[1], 1, w, h);
    narrower.width = uint16_t(narrower.width / 2);
    worker.push(std::move(taller));
    worker.push(std::move(narrower));
    auto r = waitResults(worker, 2);
    REQUIRE(r.size() == 2);
    for (const auto& x : r) {
        CHECK(x.status == DecodeResult::Status::Corrupt);
        CHECK_MESSAGE(x.error.find("slice header says") != std::string::npos, x.error);
    }
    CHECK(worker.version() == 0);
}

TEST_CASE("decode worker: view size changes reuse the one frame buffer") {
    JpegSlicer slicer;
    DecodeWorker worker(&telemetry::steadyMicros, 1024, 512);
    const uint8_t* first = nullptr;
    const std::pair<uint32_t, uint32_t> sizes[] = {{256, 128}, {64, 32}, {512, 288}, {128, 256}};
    for (const auto& size : sizes) {
        const uint32_t w = size.first, h = size.second;
        CAPTURE(w);
        const auto pixels = test::photoLikeFrame(w, h, w);
        auto sliced = slicer.encode({pixels.data(), w, h, size_t(w) * 4}, {});
        REQUIRE(sliced);
        worker.push(tablesJob(75, sliced->tables->bytes));
        for (const auto& s : sliced->slices) worker.push(sliceJob(s, 1, w, h));
        const auto r = waitResults(worker, sliced->slices.size());
        REQUIRE(r.size() == sliced->slices.size());
        for (const auto& x : r) CHECK(x.status == DecodeResult::Status::Decoded);
        uint32_t fw = 0, fh = 0;
        const uint8_t* at = framePointer(worker, fw, fh);
        CHECK(fw == w);
        CHECK(fh == h);
        if (first == nullptr) first = at;
        CHECK(at == first);  // the same allocation at every size
    }
    // Larger than the buffer: skipped, the frame keeps its size.
    DecodeJob huge;
    huge.quality = 75;
    huge.view_width = 1024;
    huge.view_height = 64;
    huge.width = 16;
    huge.height = 16;
    huge.bytes = {0xFF, 0xD8};
    worker.push(std::move(huge));
    const auto r = waitResults(worker, 1);
    REQUIRE(r.size() == 1);
    CHECK(r[0].status == DecodeResult::Status::Corrupt);
    uint32_t fw = 0, fh = 0;
    CHECK(framePointer(worker, fw, fh) == first);
    CHECK(fw == 128);
}

TEST_CASE("decode worker: the queue never holds more than its capacity, tables included") {
    constexpr uint32_t w = 64, h = 32;
    const auto pixels = test::photoLikeFrame(w, h, 3);
    JpegSlicer slicer;
    auto sliced = slicer.encode({pixels.data(), w, h, size_t(w) * 4}, {});
    REQUIRE(sliced);
    constexpr size_t kCapacity = 4;
    // One thread, so that holding the frame stalls all decoding.
    DecodeWorker worker(&telemetry::steadyMicros, kCapacity, net::kMaxViewSide, 1);
    worker.push(tablesJob(75, sliced->tables->bytes));
    worker.push(sliceJob(sliced->slices[0], 1, w, h));
    REQUIRE(waitResults(worker, 1).size() == 1);  // the frame exists now
    // Holding the frame stalls the worker on the next slice, so the queue only fills.
    worker.withFrame([&](const uint8_t*, uint32_t, uint32_t) {
        worker.push(sliceJob(sliced->slices[0], 2, w, h));
        for (int i = 0; i < 500 && worker.queued() != 0; ++i)
            std::this_thread::sleep_for(std::chrono::milliseconds(2));
        REQUIRE(worker.queued() == 0);  // the worker holds it, waiting for the frame
        // Ten qualities' tables: the queue keeps the newest four, the rest are dropped.
        for (int q = 40; q < 50; ++q) {
            worker.push(tablesJob(q, {0xFF, 0xD8, 0xFF, 0xD9}));
            CHECK(worker.queued() <= kCapacity);
        }
        CHECK(worker.queueDrops() == 6);
        // Tables of a queued quality replace that blob: no growth, no drop.
        worker.push(tablesJob(49, {0xFF, 0xD8, 0xFF, 0xD9}));
        CHECK(worker.queueDrops() == 6);
        // Slices into a queue of tables only: the new slice is the one dropped.
        for (int i = 0; i < 3; ++i) worker.push(sliceJob(sliced->slices[0], 3, w, h));
        CHECK(worker.queued() == kCapacity);
        CHECK(worker.queueDrops() == 9);
    });
}

TEST_CASE("decode worker: four threads decode a frame's many slices to the pixels one does") {
    constexpr uint32_t w = 1280, h = 720;
    const auto pixels = test::photoLikeFrame(w, h, 5, 24);
    JpegSlicer slicer;
    SliceConfig config;
    config.quality = 90;  // hundreds of slices, bands and column tiles
    auto sliced = slicer.encode({pixels.data(), w, h, size_t(w) * 4}, config);
    REQUIRE(sliced);
    REQUIRE(sliced->slices.size() > 100);
    CHECK(defaultDecodeThreads() >= 1);
    CHECK(defaultDecodeThreads() <= 4);
    std::vector<std::vector<uint8_t>> frames;
    for (const size_t threads : {size_t{1}, size_t{4}}) {
        CAPTURE(threads);
        DecodeWorker worker(&telemetry::steadyMicros, 1024, net::kMaxViewSide, threads);
        CHECK(worker.threads() == threads);
        worker.push(tablesJob(90, sliced->tables->bytes));
        size_t corrupted = 0;
        for (size_t i = 0; i < sliced->slices.size(); ++i) {
            DecodeJob j = sliceJob(sliced->slices[i], 1, w, h);
            j.quality = 90;
            if (i % 37 == 5) {  // truncated: must be counted and leave its tile black
                j.bytes.resize(j.bytes.size() / 2);
                ++corrupted;
            }
            worker.push(std::move(j));
        }
        std::vector<DecodeResult> r;
        for (int i = 0; i < 10'000 && r.size() < sliced->slices.size(); ++i) {
            worker.drainResults(r);
            if (r.size() < sliced->slices.size())
                std::this_thread::sleep_for(std::chrono::milliseconds(2));
        }
        REQUIRE(r.size() == sliced->slices.size());
        const auto count = [&](DecodeResult::Status s) {
            return size_t(std::count_if(r.begin(), r.end(),
                                        [s](const DecodeResult& x) { return x.status == s; }));
        };
        CHECK(count(DecodeResult::Status::Corrupt) == corrupted);
        CHECK(count(DecodeResult::Status::Decoded) == sliced->slices.size() - corrupted);
        CHECK(worker.version() == sliced->slices.size() - corrupted);
        frames.push_back(frameCopy(worker));
    }
    REQUIRE(frames[0].size() == size_t(w) * h * 4);
    CHECK(frames[0] == frames[1]);                   // byte for byte: disjoint tiles, same decoder
    CHECK(test::psnrRgb(pixels, frames[1]) > 15.0);  // (the truncated tiles stay black)
}
