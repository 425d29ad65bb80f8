// DecodeWorker: the thin peer's decode threads (DESIGN §4). Slices queue here from the
// peer's main thread; `threads` worker threads take them in queue order and each
// decodes its slice into its rectangle of the one frame buffer owned here (a missing or
// corrupt slice leaves that rectangle's previous pixels) and reports how long it took.
// Slices never overlap, so threads decode at once into private scratch and hold the
// frame lock only to copy their rectangle in. The main thread uploads the buffer to the
// window under the same lock.
// Contract: push(), drainResults(), withFrame() and the counters are for the main
// thread; each worker thread owns its libjpeg decoder. A tables blob is checked and
// published under the queue lock by the thread that takes it (shared read-only per
// quality, with a generation), so every slice queued after it decodes with it; a
// thread loads a newer blob into its own decoder before its next slice of that quality.
// Memory: the frame buffer is allocated once, in the constructor, for the largest view
// (max_view_side² RGBA8; kMaxViewSide = 4096 → 64 MiB of address space, of which only
// the pages a view of the current size uses are ever touched). A view size change
// reuses it: nothing is allocated per slice or per size change. A slice whose view is
// larger is skipped as corrupt. A slice of the old size that one thread finishes after
// another has drawn a later-queued slice of the new size is decoded but not drawn.
// Queue: bounded at `capacity` jobs, tables included. A tables blob replaces a queued
// blob of the same quality (the decoder keeps only the newest anyway); when full, the
// oldest waiting slice is dropped (a newer frame is on its way) and counted; with no
// slice to drop, a new slice is dropped, or else the oldest tables blob. The
// destructor stops and joins; each thread finishes the slice in hand, waiting jobs are
// discarded.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "net/Messages.h"
#include "stream/JpegSliceDecoder.h"

namespace lantern::stream {

struct DecodeJob {
    enum class Kind : uint8_t { Tables, Slice };
    Kind kind = Kind::Slice;
    int quality = 0;
    uint32_t frame_id = 0;
    uint16_t view_width = 0, view_height = 0;  // the frame's size (the buffer follows it)
    uint16_t x = 0, y = 0;                     // the tile its FrameSlice header names:
    uint16_t width = 0, height = 0;            // the JPEG must be exactly this size
    std::vector<uint8_t> bytes;                // tables blob or abbreviated slice
};

struct DecodeResult {
    enum class Status : uint8_t { Decoded, Corrupt, NoTables, BadTables };
    Status status = Status::Decoded;
    uint32_t frame_id = 0;
    uint32_t decode_us = 0;
    uint64_t done_us = 0;  // the clock when its pixels were in the frame (Decoded)
    std::string error;     // Corrupt / BadTables: the decoder's message
};

// Decode threads by default: min(4, hardware threads - 1), at least 1.
size_t defaultDecodeThreads();

class DecodeWorker {
public:
    // threads 0: defaultDecodeThreads(); 1: one thread, slices decoded in queue order.
    // `on_result` (optional) runs on a decode thread after each result is queued, so the
    // main thread can wait for work instead of polling; cheap, and never calls back in.
    explicit DecodeWorker(std::function<uint64_t()> clock_us, size_t capacity = 1024,
                          uint32_t max_view_side = net::kMaxViewSide, size_t threads = 0,
                          std::function<void()> on_result = {});
    ~DecodeWorker();
    DecodeWorker(const DecodeWorker&) = delete;
    DecodeWorker& operator=(const DecodeWorker&) = delete;

    void push(DecodeJob&& job);
    size_t queued();  // jobs waiting now (never more than the capacity)
    size_t drainResults(std::vector<DecodeResult>& out);
    // Bumps after every slice written into the frame: the main thread presents on change.
    uint64_t version() const { return m_version.load(); }
    uint64_t queueDrops() const { return m_queue_drops.load(); }
    size_t threads() const { return m_threads.size(); }
    // fn(rgba, width, height) with the frame locked; nothing while no frame exists yet.
    void withFrame(const std::function<void(const uint8_t*, uint32_t, uint32_t)>& fn);

private:
    struct SharedTables {
        std::shared_ptr<const std::vector<uint8_t>> blob;
        uint64_t generation = 0;  // 0: none yet
    };
    struct Thread;  // one decode thread's decoder and what tables it has loaded

    void run(Thread& self);
    void decodeSlice(Thread& self, const DecodeJob& job, const SharedTables& tables, uint64_t taken,
                     DecodeResult& result);
    void placeInFrame(Thread& self, const DecodeJob& job, uint64_t taken);
    // With the queue lock held: checks a blob with `self`'s decoder and publishes it.
    void publishTables(Thread& self, DecodeJob& job);
    bool makeRoom(DecodeJob::Kind incoming);

    std::function<uint64_t()> m_clock;
    std::function<void()> m_on_result;
    size_t m_capacity;
    std::mutex m_queue_mutex;
    std::array<SharedTables, kMaxQuality + 1> m_tables;  // guarded by m_queue_mutex
    uint64_t m_tables_generation = 0;
    uint64_t m_taken = 0;  // jobs taken from the queue so far (guarded by m_queue_mutex)
    std::condition_variable m_wake;
    std::deque<DecodeJob> m_jobs;
    std::vector<DecodeResult> m_results;
    bool m_stop = false;
    std::mutex m_frame_mutex;
    uint32_t m_max_side;
    std::unique_ptr<uint8_t[]> m_frame;  // max_side² * 4 bytes, tight rows of m_width
    uint32_t m_width = 0, m_height = 0;
    uint64_t m_size_taken = 0;  // queue position of the slice that set this size
    std::atomic<uint64_t> m_version{0};
    std::atomic<uint64_t> m_queue_drops{0};
    std::vector<std::unique_ptr<Thread>> m_thread_state;
    std::vector<std::thread> m_threads;  // last: started after everything above exists
};

}  // namespace lantern::stream
