#include <doctest/doctest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <set>
#include <span>
#include <thread>
#include <vector>

#include "StreamTestUtil.h"
#include "stream/EncoderPool.h"
#include "stream/JpegSliceDecoder.h"
#include "stream/JpegSlicer.h"

using namespace lantern::stream;
using lantern::test::photoLikeFrame;
using lantern::test::psnrRgb;

namespace {

using Clock = std::chrono::steady_clock;

// Polls until `count` frames arrived or 20 s passed (a hang fails, it does not block).
std::vector<EncodedFrame> waitFor(EncoderPool& pool, size_t count) {
    std::vector<EncodedFrame> frames;
    const Clock::time_point give_up = Clock::now() + std::chrono::seconds(20);
    while (frames.size() < count && Clock::now() < give_up) {
        EncodedFrame frame;
        if (pool.poll(frame)) {
            frames.push_back(std::move(frame));
        } else {
            std::this_thread::sleep_for(std::chrono::microseconds(200));
        }
    }
    REQUIRE(frames.size() == count);
    return frames;
}

EncodeJob makeJob(EncoderPool& pool, uint32_t stream, uint32_t frame_id, uint32_t width,
                  uint32_t height, int quality) {
    EncodeJob job;
    job.meta.stream = stream;
    job.meta.view = uint8_t(stream + 1);
    job.meta.frame_id = frame_id;
    job.meta.tick = frame_id * 2;
    job.meta.last_input_applied = frame_id + 100;
    job.meta.render_done_us = 1000 + frame_id;
    job.meta.readback_done_us = 2000 + frame_id;
    job.meta.scale = 0.75f;
    job.width = width;
    job.height = height;
    job.rgba = pool.takeBuffer(size_t{width} * height * 4);
    const std::vector<uint8_t> pixels = photoLikeFrame(width, height, frame_id + stream * 50);
    std::copy(pixels.begin(), pixels.end(), job.rgba.begin());
    job.config.quality = quality;
    return job;
}

std::vector<uint8_t> decodeFrame(JpegSliceDecoder& decoder, const EncodedFrame& frame) {
    std::vector<uint8_t> out(size_t{frame.width} * frame.height * 4, 0);
    const RgbaFrameBuffer target{out.data(), frame.width, frame.height, size_t{frame.width} * 4};
    for (const EncodedTile& tile : frame.tiles) {
        const lantern::Result<void> done = decoder.decodeSlice(
            frame.quality, {tile.x, tile.y, tile.width, tile.height}, tile.jpeg, target);
        REQUIRE_MESSAGE(done.ok(), (done.ok() ? "" : done.error()));
    }
    return out;
}

}  // namespace

TEST_CASE("EncoderPool: frames of two streams round-trip and decode with the pool's tables") {
    EncoderPoolDesc desc;
    desc.workers = 2;
    EncoderPool pool(desc);
    REQUIRE(pool.workers() == 2);
    // What peers get is what any slicer of that quality uses.
    JpegSlicer reference;
    CHECK(pool.tables(75) == reference.tables(75)->bytes);
    CHECK(pool.tables(85) == reference.tables(85)->bytes);
    CHECK(pool.tables(75) != pool.tables(85));
    CHECK(pool.tables(20).empty());
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(75, pool.tables(75)).ok());
    REQUIRE(decoder.setTables(85, pool.tables(85)).ok());

    constexpr uint32_t kFrames = 12;
    size_t tiled = 0;
    for (uint32_t id = 0; id < kFrames; ++id) {
        // Stream 1: a small view; stream 2: a wide one at high quality (column tiles).
        CHECK(pool.submit(makeJob(pool, 1, id, 640, 360, 75)).outcome == SubmitOutcome::Queued);
        CHECK(pool.submit(makeJob(pool, 2, id, 1280, 720, 85)).outcome == SubmitOutcome::Queued);
        for (EncodedFrame& frame : waitFor(pool, 2)) {
            REQUIRE_MESSAGE(frame.error.empty(), frame.error);
            CHECK(frame.meta.frame_id == id);
            CHECK(frame.meta.view == frame.meta.stream + 1);
            CHECK(frame.meta.tick == id * 2);
            CHECK(frame.meta.last_input_applied == id + 100);
            CHECK(frame.meta.readback_done_us == 2000 + id);
            CHECK(frame.meta.scale == 0.75f);
            CHECK(frame.over_budget_tiles == 0);
            CHECK(frame.submit_us <= frame.encode_start_us);
            CHECK(frame.encode_start_us <= frame.encode_done_us);
            size_t bytes = 0;
            for (const EncodedTile& tile : frame.tiles) {
                CHECK(tile.jpeg.size() <= kDefaultSliceBudget);
                bytes += tile.jpeg.size();
                tiled += tile.width < frame.width ? 1 : 0;
            }
            CHECK(bytes == frame.total_bytes);
            const std::vector<uint8_t> expected = photoLikeFrame(
                frame.width, frame.height, frame.meta.frame_id + frame.meta.stream * 50);
            CHECK(psnrRgb(expected, decodeFrame(decoder, frame)) >= 32.0);
            CHECK(frame.rgba.size() == size_t{frame.width} * frame.height * 4);
            pool.recycle(std::move(frame.rgba));
        }
    }
    CHECK(tiled > 0);
    const EncoderPoolStats stats = pool.stats();
    CHECK(stats.submitted == 2 * kFrames);
    CHECK(stats.encoded == 2 * kFrames);
    CHECK(stats.replaced == 0);
    CHECK(stats.failed == 0);
}

TEST_CASE("EncoderPool: a flooded stream keeps the newest frame and loses none silently") {
    EncoderPoolDesc desc;
    desc.workers = 1;
    EncoderPool pool(desc);
    constexpr uint32_t kJobs = 50;
    std::vector<EncodeJob> jobs;
    for (uint32_t id = 0; id < kJobs; ++id) jobs.push_back(makeJob(pool, 7, id, 640, 360, 75));
    std::vector<uint32_t> dropped;
    for (EncodeJob& job : jobs) {
        const SubmitResult result = pool.submit(std::move(job));
        if (result.outcome == SubmitOutcome::ReplacedWaiting) {
            CHECK(result.dropped.stream == 7);
            dropped.push_back(result.dropped.frame_id);
        }
    }
    const Clock::time_point give_up = Clock::now() + std::chrono::seconds(20);
    while (Clock::now() < give_up) {
        const EncoderPoolStats stats = pool.stats();
        if (stats.encoded + stats.failed + stats.replaced == stats.submitted) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    std::vector<EncodedFrame> frames;
    pool.drain(frames);
    const EncoderPoolStats stats = pool.stats();
    CHECK(stats.submitted == kJobs);
    CHECK(stats.encoded + stats.replaced == kJobs);
    CHECK(stats.replaced == dropped.size());
    CHECK(stats.encoded == frames.size());
    CHECK(dropped.size() >= kJobs / 2);  // a 640x360 encode outlasts many submits
    // Every frame id is either encoded or reported dropped, exactly once.
    std::multiset<uint32_t> seen(dropped.begin(), dropped.end());
    for (const EncodedFrame& frame : frames) seen.insert(frame.meta.frame_id);
    CHECK(seen.size() == kJobs);
    for (uint32_t id = 0; id < kJobs; ++id) CHECK(seen.count(id) == 1);
    REQUIRE_FALSE(frames.empty());
    CHECK(frames.back().meta.frame_id == kJobs - 1);  // latest frame wins
    CHECK(std::is_sorted(frames.begin(), frames.end(), [](const auto& a, const auto& b) {
        return a.meta.frame_id < b.meta.frame_id;
    }));
    MESSAGE("flood of " << kJobs << ": " << frames.size() << " encoded, " << dropped.size()
                        << " replaced");
}

TEST_CASE("EncoderPool: bad jobs come back as errors, the pool keeps working") {
    EncoderPoolDesc desc;
    desc.workers = 1;
    EncoderPool pool(desc);
    EncodeJob empty;
    empty.meta.stream = 1;
    empty.meta.frame_id = 11;
    pool.submit(std::move(empty));
    for (EncodedFrame& frame : waitFor(pool, 1)) {
        CHECK_FALSE(frame.error.empty());
        CHECK(frame.meta.frame_id == 11);
        CHECK(frame.tiles.empty());
    }
    EncodeJob short_buffer = makeJob(pool, 2, 12, 64, 64, 75);
    short_buffer.height = 128;  // claims more rows than the buffer holds
    pool.submit(std::move(short_buffer));
    EncodeJob bad_quality = makeJob(pool, 3, 13, 64, 64, 75);
    bad_quality.config.quality = 30;
    pool.submit(std::move(bad_quality));
    for (EncodedFrame& frame : waitFor(pool, 2)) {
        CHECK_FALSE(frame.error.empty());
        CHECK(frame.tiles.empty());
        CHECK(frame.rgba.size() == 64 * 64 * 4);  // handed back even on failure
        MESSAGE("frame " << frame.meta.frame_id << ": " << frame.error);
    }
    pool.submit(makeJob(pool, 2, 14, 64, 64, 75));
    for (EncodedFrame& frame : waitFor(pool, 1)) CHECK(frame.error.empty());
    const EncoderPoolStats stats = pool.stats();
    CHECK(stats.failed == 3);
    CHECK(stats.encoded == 1);
}

TEST_CASE("EncoderPool: buffers are recycled, workers default to cores - 1") {
    {
        EncoderPool pool;
        const unsigned cores = std::thread::hardware_concurrency();
        CHECK(pool.workers() == (cores > 1 ? cores - 1 : 1));
        std::vector<uint8_t> buffer = pool.takeBuffer(4096);
        CHECK(buffer.size() == 4096);
        const uint8_t* data = buffer.data();
        pool.recycle(std::move(buffer));
        const std::vector<uint8_t> again = pool.takeBuffer(1024);
        CHECK(again.size() == 1024);
        CHECK(again.data() == data);  // same allocation, not a new one
    }
    // Destroyed with work queued on several streams: stops without hanging.
    const Clock::time_point start = Clock::now();
    {
        EncoderPoolDesc desc;
        desc.workers = 2;
        EncoderPool pool(desc);
        for (uint32_t stream = 0; stream < 6; ++stream) {
            pool.submit(makeJob(pool, stream, 0, 1280, 720, 90));
            pool.submit(makeJob(pool, stream, 1, 1280, 720, 90));
        }
    }
    CHECK(Clock::now() - start < std::chrono::seconds(10));
}

TEST_CASE("EncoderPool: waitPoll times out when idle and wakes for a finished frame") {
    EncoderPool pool;
    EncodedFrame frame;
    CHECK_FALSE(pool.waitPoll(frame, 20'000));  // nothing submitted: a timeout, no frame
    REQUIRE(pool.submit(makeJob(pool, 7, 42, 320, 192, 75)).outcome == SubmitOutcome::Queued);
    REQUIRE(pool.waitPoll(frame, 10'000'000));
    CHECK(frame.meta.stream == 7);
    CHECK(frame.meta.frame_id == 42);
    CHECK(frame.error.empty());
    CHECK_FALSE(frame.tiles.empty());
}

namespace {

// How many times each pixel is covered by `rects` (x, y, width, height each).
template <typename Rects>
std::vector<uint8_t> coverage(const Rects& rects, uint32_t width, uint32_t height) {
    std::vector<uint8_t> count(size_t{width} * height, 0);
    for (const auto& r : rects) {
        for (uint32_t y = r.y; y < r.y + r.height && y < height; ++y)
            for (uint32_t x = r.x; x < r.x + r.width && x < width; ++x)
                ++count[size_t{y} * width + x];
    }
    return count;
}

bool coveredOnce(const std::vector<uint8_t>& count) {
    return std::all_of(count.begin(), count.end(), [](uint8_t c) { return c == 1; });
}

struct OwnedSlice {
    uint32_t x, y, width, height;
    std::vector<uint8_t> bytes;
};

std::vector<OwnedSlice> own(const SlicedFrame& frame) {
    std::vector<OwnedSlice> out;
    for (const JpegSlice& s : frame.slices)
        out.push_back({s.x, s.y, s.width, s.height, {s.bytes.begin(), s.bytes.end()}});
    return out;
}

template <typename Slices>
std::vector<uint8_t> decodeSlices(const Slices& slices, int quality, uint32_t width,
                                  uint32_t height, const std::vector<uint8_t>& tables) {
    JpegSliceDecoder decoder;
    REQUIRE(decoder.setTables(quality, tables).ok());
    std::vector<uint8_t> out(size_t{width} * height * 4, 0);
    const RgbaFrameBuffer target{out.data(), width, height, size_t{width} * 4};
    for (const auto& s : slices) {
        const std::span<const uint8_t> bytes(s.bytes.data(), s.bytes.size());
        REQUIRE(decoder.decodeSlice(quality, {s.x, s.y, s.width, s.height}, bytes, target).ok());
    }
    return out;
}

// Slices that sit at the same rectangle in both cuts must be the same bytes; returns
// how many did.
size_t sameRectsIdentical(const std::vector<OwnedSlice>& a, const std::vector<OwnedSlice>& b) {
    size_t same = 0;
    for (const OwnedSlice& s : a) {
        for (const OwnedSlice& t : b) {
            if (s.x != t.x || s.y != t.y || s.width != t.width || s.height != t.height) continue;
            CHECK(s.bytes == t.bytes);
            ++same;
        }
    }
    return same;
}

}  // namespace

TEST_CASE("JpegSlicer: row ranges sliced at once on four slicers cut the frame once, as one does") {
    constexpr uint32_t w = 1280, h = 720, kParts = 4;
    SliceConfig config;
    config.quality = 90;  // rows that need column tiles too
    JpegSlicer single;
    std::array<JpegSlicer, kParts> slicers;
    SliceCostHistory history;
    const uint32_t rows = (h + 15) / 16;
    std::vector<OwnedSlice> one, parts;
    for (uint32_t phase = 0; phase < 2; ++phase) {  // the second frame predicts from the first
        const std::vector<uint8_t> pixels = photoLikeFrame(w, h, phase, 24);
        const RgbaFrameView view{pixels.data(), w, h, size_t{w} * 4};
        auto whole = single.encode(view, config);
        REQUIRE(whole);
        one = own(*whole);
        history.prepare(w, h, config);
        std::array<std::vector<OwnedSlice>, kParts> got;
        std::vector<std::thread> threads;
        for (uint32_t i = 0; i < kParts; ++i) {
            threads.emplace_back([&, i] {
                const RowRange range{rows * i / kParts,
                                     rows * (i + 1) / kParts - rows * i / kParts};
                auto sliced = slicers[i].encodeRows(view, config, range, history);
                if (sliced) got[i] = own(*sliced);
            });
        }
        for (std::thread& t : threads) t.join();
        parts.clear();
        for (uint32_t i = 0; i < kParts; ++i) {
            REQUIRE_FALSE(got[i].empty());
            CHECK(got[i].front().y == rows * i / kParts * 16);  // each starts at its range
            for (OwnedSlice& s : got[i]) parts.push_back(std::move(s));
        }
        CHECK(std::is_sorted(parts.begin(), parts.end(), [](const auto& a, const auto& b) {
            return a.y < b.y || (a.y == b.y && a.x < b.x);
        }));
        CHECK(coveredOnce(coverage(parts, w, h)));
        for (const OwnedSlice& s : parts) CHECK(s.bytes.size() <= kDefaultSliceBudget);
        // Every row's cost was learnt by whichever slicer had it.
        CHECK(std::all_of(history.row_cost.begin(), history.row_cost.end(),
                          [](double c) { return c > 0.0; }));
        const std::vector<uint8_t> tables = single.tables(90)->bytes;
        const std::vector<uint8_t> a = decodeSlices(one, 90, w, h, tables);
        const std::vector<uint8_t> b = decodeSlices(parts, 90, w, h, tables);
        // Only chroma upsampling at the edges of bands that differ can tell them apart.
        CHECK(psnrRgb(a, b) >= 40.0);
        CHECK(psnrRgb(pixels, b) >= 30.0);
        // Bands and tiles away from the range edges come out where a single slicer puts
        // them, and then byte for byte the same.
        CHECK(sameRectsIdentical(one, parts) * 2 >= one.size());
    }
    // A range past the frame, or a history of another geometry, is an error.
    const std::vector<uint8_t> pixels = photoLikeFrame(w, h, 0);
    const RgbaFrameView view{pixels.data(), w, h, size_t{w} * 4};
    CHECK_FALSE(slicers[0].encodeRows(view, config, {rows, 1}, history));
    SliceCostHistory other;
    other.prepare(640, 360, config);
    CHECK_FALSE(slicers[0].encodeRows(view, config, {0, 4}, other));
}

TEST_CASE("EncoderPool: one frame is split across idle workers, covered once, decoded alike") {
    constexpr uint32_t w = 1280, h = 720;
    EncoderPoolDesc desc;
    desc.workers = 4;
    EncoderPool pool(desc);
    JpegSlicer single;
    const std::vector<uint8_t> tables = pool.tables(90);
    // Frames one at a time, so every other worker is idle when each starts; helpers
    // must wake and take a part before the frame's own worker does them all, which on
    // a loaded machine may take a few frames.
    uint32_t id = 0;
    for (; id < 24 && pool.stats().helper_parts == 0; ++id) {
        REQUIRE(pool.submit(makeJob(pool, 3, id, w, h, 90)).outcome == SubmitOutcome::Queued);
        std::vector<EncodedFrame> frames = waitFor(pool, 1);
        const EncodedFrame& frame = frames.front();
        REQUIRE_MESSAGE(frame.error.empty(), frame.error);
        CHECK(coveredOnce(coverage(frame.tiles, w, h)));
        size_t bytes = 0;
        for (const EncodedTile& tile : frame.tiles) bytes += tile.jpeg.size();
        CHECK(bytes == frame.total_bytes);
        CHECK(frame.over_budget_tiles == 0);
        std::vector<OwnedSlice> parallel;
        for (const EncodedTile& t : frame.tiles)
            parallel.push_back({t.x, t.y, t.width, t.height, t.jpeg});
        const std::vector<uint8_t> pixels = photoLikeFrame(w, h, id + 3 * 50);
        SliceConfig config;
        config.quality = 90;
        auto whole = single.encode({pixels.data(), w, h, size_t{w} * 4}, config);
        REQUIRE(whole);
        const std::vector<OwnedSlice> one = own(*whole);
        CHECK(psnrRgb(decodeSlices(one, 90, w, h, tables),
                      decodeSlices(parallel, 90, w, h, tables)) >= 40.0);
        CHECK(sameRectsIdentical(one, parallel) > 0);
    }
    const EncoderPoolStats stats = pool.stats();
    CHECK(stats.split_frames > 0);
    CHECK(stats.helper_parts > 0);  // more than one worker encoded one frame
    CHECK(stats.encoded == id);

    // max_parts 1: the one-worker-a-frame encoder, never split.
    desc.max_parts = 1;
    EncoderPool serial(desc);
    for (uint32_t i = 0; i < 3; ++i) {
        REQUIRE(serial.submit(makeJob(serial, 3, i, w, h, 90)).outcome == SubmitOutcome::Queued);
        const std::vector<EncodedFrame> frames = waitFor(serial, 1);
        CHECK(coveredOnce(coverage(frames.front().tiles, w, h)));
    }
    CHECK(serial.stats().split_frames == 0);
    CHECK(serial.stats().helper_parts == 0);
}
