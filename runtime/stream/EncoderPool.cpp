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

// Slices the job's pixels into `out.tiles`; returns the error, empty on success.
std::string sliceJob(JpegSlicer& slicer, const EncodeJob& job, EncodedFrame& out) {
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
    const RgbaFrameView view{job.rgba.data(), job.width, job.height, size_t{job.width} * 4};
    Result<SlicedFrame> sliced = slicer.encode(view, job.config);
    if (!sliced) return sliced.error();
    out.tiles.reserve(sliced->slices.size());
    for (const JpegSlice& slice : sliced->slices) {
        out.tiles.push_back({uint16_t(slice.x), uint16_t(slice.y), uint16_t(slice.width),
                             uint16_t(slice.height),
                             std::vector<uint8_t>(slice.bytes.begin(), slice.bytes.end())});
    }
    out.total_bytes = sliced->total_bytes;
    out.over_budget_tiles = sliced->over_budget_slices;
    return {};
}

}  // namespace

EncoderPool::EncoderPool(const EncoderPoolDesc& desc) {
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
    JpegSlicer slicer;
    std::vector<bool> checked(kMaxQuality + 1, false);  // qualities whose tables matched
    std::unique_lock lock(m_mutex);
    for (;;) {
        m_wake.wait(lock, [this] { return m_stopping || !m_runnable.empty(); });
        if (m_stopping) return;
        const uint32_t key = m_runnable.front();
        m_runnable.pop_front();
        Stream& stream = m_streams[key];  // element references survive rehashing
        EncodeJob job = std::move(stream.waiting);
        const uint64_t submit_us = stream.waiting_submit_us;
        stream.has_waiting = false;
        stream.busy = true;
        lock.unlock();
        EncodedFrame frame = encode(slicer, job, checked);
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

EncodedFrame EncoderPool::encode(JpegSlicer& slicer, EncodeJob& job, std::vector<bool>& checked) {
    EncodedFrame out;
    out.meta = job.meta;
    out.quality = job.config.quality;
    out.width = job.width;
    out.height = job.height;
    out.encode_start_us = telemetry::steadyMicros();
    const int quality = job.config.quality;
    if (quality >= kMinQuality && quality <= kMaxQuality && !checked[size_t(quality)]) {
        // Peers decode every worker's slices with tables(quality): they must agree.
        const JpegTables* own = slicer.tables(quality);
        const bool same = own != nullptr && own->bytes == tables(quality);
        assert(same);
        if (!same) out.error = "encoder pool: worker tables differ from the pool's";
        checked[size_t(quality)] = same;
    }
    if (out.error.empty()) out.error = sliceJob(slicer, job, out);
    if (!out.error.empty()) {
        out.tiles.clear();
        out.total_bytes = 0;
    }
    out.encode_done_us = telemetry::steadyMicros();
    out.rgba = std::move(job.rgba);
    return out;
}

}  // namespace lantern::stream
