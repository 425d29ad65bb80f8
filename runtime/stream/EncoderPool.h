// EncoderPool: the host's JPEG encoder threads (DESIGN §3). The render thread hands
// each read-back remote view over as an EncodeJob and never waits on encoding; the
// pool cuts it into slices (JpegSlicer) and hands an EncodedFrame back through poll().
//
// Latest frame wins: per stream (one peer's view) at most one job is being encoded and
// one is waiting. A submit while one is waiting replaces it, and the dropped job's meta
// comes back in SubmitResult so the caller logs a drop ("encoder_busy"). Jobs of
// different streams encode in parallel on different workers, and one frame is split
// across workers that are idle when it starts: its MCU rows are cut into up to
// max_parts contiguous ranges (at least kMinPartRows rows each), each range sliced by
// the worker that takes it, the slices concatenated in raster order. The worker that
// took the job (its leader) encodes parts too and never waits for a part nobody took.
// Band-height prediction uses one cost history per stream, kept here, so it does not
// depend on which worker encoded which rows last.
//
// Ownership: owns its worker threads, one JpegSlicer per worker, every waiting job and
// every finished frame until polled. A job's pixel buffer travels with it and comes
// back in EncodedFrame::rgba (or through recycle()) so the caller can reuse it.
// Threads: every public function may be called from any thread; in practice the render
// thread submits and polls. Workers hold the lock only to take and hand back jobs and
// parts, never while encoding; the parts of one frame write disjoint rows of their
// stream's cost history. Lifetime: the destructor stops and joins the workers; a
// worker finishes the one frame it is encoding (its leader encodes the parts no helper
// took), waiting and unpolled work is discarded.
#pragma once

#include <array>
#include <condition_variable>
#include <cstddef>
#include <cstdint>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <unordered_map>
#include <vector>

#include "stream/JpegSlicer.h"
#include "stream/JpegTypes.h"

namespace lantern::stream {

// Passed through untouched from EncodeJob to EncodedFrame.
struct StreamFrameMeta {
    uint32_t stream = 0;  // caller's key (a peer): at most one waiting job per stream
    uint8_t view = 0;
    uint32_t frame_id = 0;
    uint32_t tick = 0;
    uint32_t last_input_applied = 0;
    uint64_t render_done_us = 0;
    uint64_t readback_done_us = 0;
    float scale = 1.0f;
};

struct EncodeJob {
    StreamFrameMeta meta;
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<uint8_t> rgba;  // tight rows: width * 4 bytes each, height rows
    SliceConfig config;
};

struct EncodedTile {
    uint16_t x = 0;
    uint16_t y = 0;
    uint16_t width = 0;
    uint16_t height = 0;
    std::vector<uint8_t> jpeg;  // abbreviated JPEG: decode with tables(quality)
};

struct EncodedFrame {
    StreamFrameMeta meta;
    int quality = 0;
    uint32_t width = 0;
    uint32_t height = 0;
    std::vector<EncodedTile> tiles;  // raster order, cover the frame once
    size_t total_bytes = 0;
    uint32_t over_budget_tiles = 0;  // > 0: lower quality (those tiles exceed a datagram)
    // Steady clock, µs (telemetry::steadyMicros).
    uint64_t submit_us = 0;
    uint64_t encode_start_us = 0;
    uint64_t encode_done_us = 0;
    std::string error;          // non-empty: encoding failed, tiles empty
    std::vector<uint8_t> rgba;  // the job's buffer, handed back for reuse
};

enum class SubmitOutcome : uint8_t {
    Queued,
    ReplacedWaiting,  // an older waiting job of the same stream was dropped
};

struct SubmitResult {
    SubmitOutcome outcome = SubmitOutcome::Queued;
    StreamFrameMeta dropped;  // valid when outcome == ReplacedWaiting
};

struct EncoderPoolDesc {
    size_t workers = 0;  // 0: hardware threads - 1, at least 1
    // Most parts one frame is split into (idle workers permitting); 1: never split
    // (the one-worker-a-frame encoder, for side-by-side benches), 0: kDefaultMaxParts.
    size_t max_parts = 0;
};

constexpr size_t kDefaultMaxParts = 8;
// A part smaller than this many MCU rows costs more in hand-over than it saves.
constexpr uint32_t kMinPartRows = 4;

struct EncoderPoolStats {
    uint64_t submitted = 0;
    uint64_t encoded = 0;       // finished without error
    uint64_t replaced = 0;      // dropped waiting jobs (latest frame wins)
    uint64_t failed = 0;        // finished with error
    uint64_t split_frames = 0;  // frames encoded in more than one part
    uint64_t helper_parts = 0;  // parts encoded by a worker other than the frame's leader
};

class EncoderPool {
public:
    explicit EncoderPool(const EncoderPoolDesc& desc = {});
    ~EncoderPool();
    EncoderPool(const EncoderPool&) = delete;
    EncoderPool& operator=(const EncoderPool&) = delete;

    // Queues a job; never blocks on encoding (only on the pool's short lock).
    SubmitResult submit(EncodeJob&& job);
    // Takes one finished frame, in completion order; false when none is ready.
    bool poll(EncodedFrame& out);
    // Same, but waits up to `timeout_us` for one: a sender thread sleeps here instead of
    // spinning (false on timeout).
    bool waitPoll(EncodedFrame& out, uint64_t timeout_us);
    // Appends every finished frame to `out`; returns how many.
    size_t drain(std::vector<EncodedFrame>& out);

    // A pixel buffer of `bytes` bytes: a recycled one (resized) or a new one.
    std::vector<uint8_t> takeBuffer(size_t bytes);
    void recycle(std::vector<uint8_t>&& buffer);

    // The tables-only JPEG of a quality that every slice of that quality needs; the
    // same bytes every worker's slicer uses (workers check once per quality). Empty for
    // a quality out of range.
    std::vector<uint8_t> tables(int quality);

    EncoderPoolStats stats() const;
    size_t workers() const;

private:
    struct Stream {
        bool busy = false;  // a worker is encoding this stream's previous job
        bool has_waiting = false;
        EncodeJob waiting;
        uint64_t waiting_submit_us = 0;
        SliceCostHistory costs;  // touched only by the worker encoding this stream
    };
    struct Part;
    struct FrameTask;
    // One worker's own slicer and the qualities whose tables it has checked.
    struct WorkerState;

    void workerLoop(size_t index);
    EncodedFrame encode(WorkerState& worker, EncodeJob& job, SliceCostHistory& costs, size_t parts);
    void encodePart(WorkerState& worker, FrameTask& task, size_t index);
    // With the lock held: takes the next untaken part of `task`, or returns false.
    bool takePart(FrameTask& task, size_t& index);
    std::string checkTables(WorkerState& worker, int quality);

    mutable std::mutex m_mutex;
    std::condition_variable m_wake;
    std::condition_variable m_finished;  // a frame was added to m_done
    bool m_stopping = false;
    std::unordered_map<uint32_t, Stream> m_streams;
    std::deque<uint32_t> m_runnable;  // streams with a waiting job and no busy worker
    std::deque<EncodedFrame> m_done;
    std::deque<FrameTask*> m_split;  // frames with parts no worker has taken yet
    std::condition_variable m_part_done;
    size_t m_idle = 0;  // workers waiting for work
    size_t m_max_parts = kDefaultMaxParts;
    std::vector<std::vector<uint8_t>> m_spare;  // recycled pixel buffers
    EncoderPoolStats m_stats;

    std::mutex m_tables_mutex;  // guards m_tables_slicer and m_tables
    JpegSlicer m_tables_slicer;
    std::array<std::vector<uint8_t>, kMaxQuality + 1> m_tables;

    std::vector<std::thread> m_workers;  // last: started after everything above exists
};

}  // namespace lantern::stream
