#include <doctest/doctest.h>

#include <algorithm>
#include <chrono>
#include <set>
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
