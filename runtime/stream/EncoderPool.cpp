#include "stream/EncoderPool.h"

#include <algorithm>
#include <cassert>
#include <chrono>
#include <limits>
#include <utility>

#include "telemetry/TelemetrySink.h"

namespace lantern::stream {
namespace {

// Recycled pixel buffers kept at most: two frames in flight per view for a few views;
// more would only hold memory nobody asks for.
constexpr size_t kMaxSpareBuffers = 16;
// Tile coordinates travel as u16 (and JPEG sizes are 16-bit anyway).
constexpr uint32_t kMaxJobSide = std::numeric_limits<uint16_t>::max();

// Why the job cannot be encoded at all; empty when its frame and buffer are usable.
std::string checkJob(const EncodeJob& job) {
    if (job.width == 0 || job.height == 0 || job.width > kMaxJobSide || job.height > kMaxJobSide) {
        return "encoder pool: frame " + std::to_string(job.width) + "x" +
               std::to_string(job.height) + " is empty or too large";
    }
    const size_t needed = size_t{job.width} * job.height * 4;
    if (job.rgba.size() < needed) {
        return "encoder pool: frame " + std::to_string(job.width) + "x" +
               std::to_string(job.height) + " needs " + std::to_string(needed) +
               " bytes, buffer has " + std::to_string(job.rgba.size());
    }
    return {};
}

uint32_t mcuRows(const EncodeJob& job) {
    const uint32_t mcu = mcuHeight(job.config.subsampling);
    return (job.height + mcu - 1) / mcu;
}

}  // namespace

// One contiguous range of a frame's MCU rows and what slicing it gave.
struct EncoderPool::Part {
    RowRange rows;
    std::vector<EncodedTile> tiles;
    size_t total_bytes = 0;
    uint32_t over_budget = 0;
    uint32_t next_fallback_rows = 0;
    std::string error;
};

// A frame being encoded in parts; lives on its leader's stack until every part is done.
struct EncoderPool::FrameTask {
    const EncodeJob* job = nullptr;
    SliceCostHistory* costs = nullptr;
    std::vector<Part> parts;
    size_t next = 0;  // first part no worker has taken
    size_t done = 0;  // parts finished (guarded by the pool's lock, as is `next`)
};

struct EncoderPool::WorkerState {
    JpegSlicer slicer;
    std::vector<bool> checked = std::vector<bool>(kMaxQuality + 1, false);
};

EncoderPool::EncoderPool(const EncoderPoolDesc& desc) {
    m_max_parts = desc.max_parts == 0 ? kDefaultMaxParts : desc.max_parts;
    size_t count = desc.workers;
    if (count == 0) {
        const unsigned cores = std::thread::hardware_concurrency();
        count = cores > 1 ? cores - 1 : 1;
    }
    m_spare.reserve(kMaxSpareBuffers);
    m_workers.reserve(count);
    for (size_t i = 0; i < count; ++i) m_workers.emplace_back([this, i] { workerLoop(i); });
}

EncoderPool::~EncoderPool() {
    {
        std::lock_guard lock(m_mutex);
        m_stopping = true;
    }
    m_wake.notify_all();
    for (std::thread& worker : m_workers) worker.join();
}

SubmitResult EncoderPool::submit(EncodeJob&& job) {
    const uint64_t now = telemetry::steadyMicros();
    SubmitResult result;
    bool wake = false;
    {
        std::lock_guard lock(m_mutex);
        ++m_stats.submitted;
        const uint32_t key = job.meta.stream;
        Stream& stream = m_streams[key];
        if (stream.has_waiting) {
            result.outcome = SubmitOutcome::ReplacedWaiting;
            result.dropped = stream.waiting.meta;
            ++m_stats.replaced;
            if (m_spare.size() < kMaxSpareBuffers)
                m_spare.push_back(std::move(stream.waiting.rgba));
        } else if (!stream.busy) {
            m_runnable.push_back(key);  // else the busy worker requeues it when done
            wake = true;
        }
        stream.waiting = std::move(job);
        stream.has_waiting = true;
        stream.waiting_submit_us = now;
    }
    if (wake) m_wake.notify_one();
    return result;
}

bool EncoderPool::poll(EncodedFrame& out) {
    std::lock_guard lock(m_mutex);
    if (m_done.empty()) return false;
    out = std::move(m_done.front());
    m_done.pop_front();
    return true;
}

bool EncoderPool::waitPoll(EncodedFrame& out, uint64_t timeout_us) {
    std::unique_lock lock(m_mutex);
    if (!m_finished.wait_for(lock, std::chrono::microseconds(timeout_us),
                             [this] { return !m_done.empty(); }))
        return false;
    out = std::move(m_done.front());
    m_done.pop_front();
    return true;
}

size_t EncoderPool::drain(std::vector<EncodedFrame>& out) {
    std::lock_guard lock(m_mutex);
    const size_t count = m_done.size();
    for (EncodedFrame& frame : m_done) out.push_back(std::move(frame));
    m_done.clear();
    return count;
}

std::vector<uint8_t> EncoderPool::takeBuffer(size_t bytes) {
    std::vector<uint8_t> buffer;
    {
        std::lock_guard lock(m_mutex);
        // Prefer a buffer already big enough, so resize() does not reallocate.
        auto fits = std::find_if(m_spare.begin(), m_spare.end(),
                                 [bytes](const auto& spare) { return spare.capacity() >= bytes; });
        if (fits == m_spare.end() && !m_spare.empty()) fits = m_spare.end() - 1;
        if (fits != m_spare.end()) {
            buffer = std::move(*fits);
            m_spare.erase(fits);
        }
    }
    buffer.resize(bytes);
    return buffer;
}

void EncoderPool::recycle(std::vector<uint8_t>&& buffer) {
    std::lock_guard lock(m_mutex);
    if (m_spare.size() < kMaxSpareBuffers && buffer.capacity() > 0) {
        m_spare.push_back(std::move(buffer));
    }
}

std::vector<uint8_t> EncoderPool::tables(int quality) {
    if (quality < kMinQuality || quality > kMaxQuality) return {};
    std::lock_guard lock(m_tables_mutex);
    std::vector<uint8_t>& cached = m_tables[size_t(quality)];
    if (cached.empty()) {
        if (const JpegTables* built = m_tables_slicer.tables(quality)) cached = built->bytes;
    }
    return cached;
}

EncoderPoolStats EncoderPool::stats() const {
    std::lock_guard lock(m_mutex);
    return m_stats;
}

size_t EncoderPool::workers() const {
    return m_workers.size();
}

void EncoderPool::workerLoop(size_t) {
    WorkerState worker;
    std::unique_lock lock(m_mutex);
    for (;;) {
        ++m_idle;
        m_wake.wait(lock, [this] { return m_stopping || !m_split.empty() || !m_runnable.empty(); });
        --m_idle;
        if (m_stopping) return;
        if (!m_split.empty()) {  // a frame in progress comes before a new one
            FrameTask& task = *m_split.front();
            size_t index = 0;
            takePart(task, index);
            lock.unlock();
            encodePart(worker, task, index);
            lock.lock();
            ++task.done;
            ++m_stats.helper_parts;
            m_part_done.notify_all();
            continue;
        }
        const uint32_t key = m_runnable.front();
        m_runnable.pop_front();
        Stream& stream = m_streams[key];  // element references survive rehashing
        EncodeJob job = std::move(stream.waiting);
        const uint64_t submit_us = stream.waiting_submit_us;
        stream.has_waiting = false;
        stream.busy = true;
        // Idle workers not already called for another stream's frame help with this one.
        const size_t free = m_idle > m_runnable.size() ? m_idle - m_runnable.size() : 0;
        const size_t parts = std::min({m_max_parts, 1 + free, size_t{mcuRows(job) / kMinPartRows}});
        lock.unlock();
        EncodedFrame frame = encode(worker, job, stream.costs, std::max<size_t>(parts, 1));
        frame.submit_us = submit_us;
        lock.lock();
        ++(frame.error.empty() ? m_stats.encoded : m_stats.failed);
        m_done.push_back(std::move(frame));
        m_finished.notify_one();
        stream.busy = false;
        if (stream.has_waiting) {
            m_runnable.push_back(key);  // a newer frame arrived meanwhile
            m_wake.notify_one();
        }
    }
}

bool EncoderPool::takePart(FrameTask& task, size_t& index) {
    if (task.next >= task.parts.size()) return false;
    index = task.next++;
    if (task.next == task.parts.size()) {  // a frame of one part was never listed
        const auto listed = std::find(m_split.begin(), m_split.end(), &task);
        if (listed != m_split.end()) m_split.erase(listed);
    }
    return true;
}

std::string EncoderPool::checkTables(WorkerState& worker, int quality) {
    if (quality < kMinQuality || quality > kMaxQuality || worker.checked[size_t(quality)])
        return {};
    // Peers decode every worker's slices with tables(quality): they must agree.
    const JpegTables* own = worker.slicer.tables(quality);
    const bool same = own != nullptr && own->bytes == tables(quality);
    assert(same);
    worker.checked[size_t(quality)] = same;
    return same ? std::string() : "encoder pool: worker tables differ from the pool's";
}

void EncoderPool::encodePart(WorkerState& worker, FrameTask& task, size_t index) {
    const EncodeJob& job = *task.job;
    Part& part = task.parts[index];
    part.error = checkTables(worker, job.config.quality);
    if (!part.error.empty()) return;
    const RgbaFrameView view{job.rgba.data(), job.width, job.height, size_t{job.width} * 4};
    Result<SlicedFrame> sliced = worker.slicer.encodeRows(view, job.config, part.rows, *task.costs);
    if (!sliced) {
        part.error = sliced.error();
        return;
    }
    // The slicer's spans last only until its next encode: copy before taking more work.
    part.tiles.reserve(sliced->slices.size());
    for (const JpegSlice& slice : sliced->slices) {
        part.tiles.push_back({uint16_t(slice.x), uint16_t(slice.y), uint16_t(slice.width),
                              uint16_t(slice.height),
                              std::vector<uint8_t>(slice.bytes.begin(), slice.bytes.end())});
    }
    part.total_bytes = sliced->total_bytes;
    part.over_budget = sliced->over_budget_slices;
    part.next_fallback_rows = sliced->next_fallback_rows;
}

EncodedFrame EncoderPool::encode(WorkerState& worker, EncodeJob& job, SliceCostHistory& costs,
                                 size_t parts) {
    EncodedFrame out;
    out.meta = job.meta;
    out.quality = job.config.quality;
    out.width = job.width;
    out.height = job.height;
    out.encode_start_us = telemetry::steadyMicros();
    out.error = checkJob(job);
    FrameTask task;
    task.job = &job;
    task.costs = &costs;
    if (out.error.empty()) {
        costs.prepare(job.width, job.height, job.config);
        const uint32_t rows = mcuRows(job);
        task.parts.resize(parts);
        for (size_t i = 0; i < parts; ++i) {
            const auto first = uint32_t(rows * i / parts);
            task.parts[i].rows = {first, uint32_t(rows * (i + 1) / parts) - first};
        }
        std::unique_lock lock(m_mutex);
        if (parts > 1) {
            m_split.push_back(&task);
            ++m_stats.split_frames;
            for (size_t i = 1; i < parts; ++i) m_wake.notify_one();
        }
        // Encodes what no helper took, then waits only for parts in a helper's hands.
        for (size_t index = 0; takePart(task, index);) {
            lock.unlock();
            encodePart(worker, task, index);
            lock.lock();
            ++task.done;
        }
        m_part_done.wait(lock, [&] { return task.done == task.parts.size(); });
    }
    for (Part& part : task.parts) {
        if (out.error.empty()) out.error = part.error;
        for (EncodedTile& tile : part.tiles) out.tiles.push_back(std::move(tile));
        out.total_bytes += part.total_bytes;
        out.over_budget_tiles += part.over_budget;
    }
    if (!task.parts.empty() && task.parts.back().error.empty())
        costs.fallback_rows = task.parts.back().next_fallback_rows;
    if (!out.error.empty()) {
        out.tiles.clear();
        out.total_bytes = 0;
        out.over_budget_tiles = 0;
    }
    out.encode_done_us = telemetry::steadyMicros();
    out.rgba = std::move(job.rgba);
    return out;
}

}  // namespace lantern::stream
