#include "stream/DecodeWorker.h"

#include <algorithm>
#include <cstring>

namespace lantern::stream {

struct DecodeWorker::Thread {
    JpegSliceDecoder decoder;
    std::array<uint64_t, kMaxQuality + 1> loaded{};  // generation of each quality's blob
};

size_t defaultDecodeThreads() {
    const unsigned cores = std::thread::hardware_concurrency();
    return std::clamp<size_t>(cores > 1 ? cores - 1 : 1, 1, 4);
}

DecodeWorker::DecodeWorker(std::function<uint64_t()> clock_us, size_t capacity,
                           uint32_t max_view_side, size_t threads, std::function<void()> on_result)
    : m_clock(std::move(clock_us)),
      m_on_result(std::move(on_result)),
      m_capacity(std::max<size_t>(capacity, 1)),
      m_max_side(max_view_side),
      // Default-initialised, not zeroed: the pages stay untouched (and unbacked) until
      // a view of that size writes them.
      m_frame(new uint8_t[size_t(max_view_side) * max_view_side * 4]) {
    const size_t count = threads == 0 ? defaultDecodeThreads() : threads;
    for (size_t i = 0; i < count; ++i) m_thread_state.push_back(std::make_unique<Thread>());
    for (size_t i = 0; i < count; ++i) {
        m_threads.emplace_back([this, self = m_thread_state[i].get()] { run(*self); });
    }
}

DecodeWorker::~DecodeWorker() {
    {
        std::lock_guard lock(m_queue_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    for (std::thread& thread : m_threads) thread.join();
}

// With the queue lock held and the queue full: frees one place, or says it cannot.
bool DecodeWorker::makeRoom(DecodeJob::Kind incoming) {
    const auto oldest_slice = std::find_if(m_jobs.begin(), m_jobs.end(), [](const DecodeJob& j) {
        return j.kind == DecodeJob::Kind::Slice;
    });
    if (oldest_slice != m_jobs.end()) {
        m_jobs.erase(oldest_slice);
    } else if (incoming == DecodeJob::Kind::Tables) {
        // Only tables of other qualities wait (more qualities than places): the oldest
        // goes; it matters least, as the controller has moved on from it.
        m_jobs.pop_front();
    } else {
        return false;  // the new slice is the one dropped
    }
    m_queue_drops.fetch_add(1);
    return true;
}

void DecodeWorker::push(DecodeJob&& job) {
    {
        std::lock_guard lock(m_queue_mutex);
        if (job.kind == DecodeJob::Kind::Tables) {
            const auto same = std::find_if(m_jobs.begin(), m_jobs.end(), [&](const DecodeJob& j) {
                return j.kind == DecodeJob::Kind::Tables && j.quality == job.quality;
            });
            if (same != m_jobs.end()) {
                *same = std::move(job);
                return;  // already queued: the worker is awake or about to be
            }
        }
        if (m_jobs.size() >= m_capacity && !makeRoom(job.kind)) {
            m_queue_drops.fetch_add(1);
            return;
        }
        m_jobs.push_back(std::move(job));
    }
    m_wake.notify_one();
}

size_t DecodeWorker::queued() {
    std::lock_guard lock(m_queue_mutex);
    return m_jobs.size();
}

size_t DecodeWorker::drainResults(std::vector<DecodeResult>& out) {
    std::lock_guard lock(m_queue_mutex);
    const size_t n = m_results.size();
    for (auto& r : m_results) out.push_back(std::move(r));
    m_results.clear();
    return n;
}

void DecodeWorker::withFrame(const std::function<void(const uint8_t*, uint32_t, uint32_t)>& fn) {
    std::lock_guard lock(m_frame_mutex);
    if (m_width != 0) fn(m_frame.get(), m_width, m_height);
}

void DecodeWorker::run(Thread& self) {
    for (;;) {
        DecodeJob job;
        SharedTables tables;
        uint64_t taken = 0;  // queue order, for placeInFrame
        {
            std::unique_lock lock(m_queue_mutex);
            m_wake.wait(lock, [&] { return m_stop || !m_jobs.empty(); });
            if (m_stop) return;
            job = std::move(m_jobs.front());
            m_jobs.pop_front();
            taken = ++m_taken;
            if (job.kind == DecodeJob::Kind::Tables) {
                // Under the lock: a slice queued after this blob, taken by any thread,
                // must find it published.
                publishTables(self, job);
                continue;
            }
            if (job.quality >= kMinQuality && job.quality <= kMaxQuality)
                tables = m_tables[size_t(job.quality)];
        }
        DecodeResult r;
        r.frame_id = job.frame_id;
        if (tables.blob == nullptr) {
            r.status = DecodeResult::Status::NoTables;
        } else {
            const uint64_t start = m_clock();
            decodeSlice(self, job, tables, taken, r);
            r.done_us = m_clock();
            r.decode_us = uint32_t(std::min<uint64_t>(r.done_us - start, UINT32_MAX));
        }
        {
            std::lock_guard lock(m_queue_mutex);
            m_results.push_back(std::move(r));
        }
        if (m_on_result) m_on_result();
    }
}

void DecodeWorker::publishTables(Thread& self, DecodeJob& job) {
    if (auto set = self.decoder.setTables(job.quality, job.bytes); !set) {
        DecodeResult r;
        r.frame_id = job.frame_id;
        r.status = DecodeResult::Status::BadTables;
        r.error = set.error();
        m_results.push_back(std::move(r));
        return;
    }
    SharedTables& shared = m_tables[size_t(job.quality)];  // setTables checked the range
    shared.blob = std::make_shared<const std::vector<uint8_t>>(std::move(job.bytes));
    shared.generation = ++m_tables_generation;
    self.loaded[size_t(job.quality)] = shared.generation;
}

// Decodes into the thread's scratch with no lock held, then places it in the frame.
void DecodeWorker::decodeSlice(Thread& self, const DecodeJob& job, const SharedTables& tables,
                               uint64_t taken, DecodeResult& r) {
    if (job.view_width == 0 || job.view_height == 0 || job.view_width > m_max_side ||
        job.view_height > m_max_side) {
        r.status = DecodeResult::Status::Corrupt;
        r.error = "view " + std::to_string(job.view_width) + "x" + std::to_string(job.view_height) +
                  " is empty or larger than " + std::to_string(m_max_side) + "x" +
                  std::to_string(m_max_side);
        return;
    }
    uint64_t& loaded = self.loaded[size_t(job.quality)];
    if (loaded != tables.generation) {
        if (auto set = self.decoder.setTables(job.quality, *tables.blob); !set) {
            r.status = DecodeResult::Status::BadTables;
            r.error = set.error();
            return;
        }
        loaded = tables.generation;
    }
    const SliceRect rect{job.x, job.y, job.width, job.height};
    if (auto d = self.decoder.decode(job.quality, rect, job.bytes, job.view_width, job.view_height);
        !d) {
        r.status = DecodeResult::Status::Corrupt;
        r.error = d.error();
        return;
    }
    placeInFrame(self, job, taken);
}

// A new view size reuses the one buffer: rows are tight at the new width, the area it
// covers starts opaque black. A slice of the old size that a slower thread finishes
// after the first slice of the new size (taken later from the queue) is not drawn: it
// would switch the buffer back and wipe what the new size has drawn.
void DecodeWorker::placeInFrame(Thread& self, const DecodeJob& job, uint64_t taken) {
    std::lock_guard lock(m_frame_mutex);
    if (job.view_width != m_width || job.view_height != m_height) {
        if (taken < m_size_taken) return;
        m_size_taken = taken;
        m_width = job.view_width;
        m_height = job.view_height;
        uint8_t* p = m_frame.get();
        const size_t bytes = size_t(m_width) * m_height * 4;
        std::memset(p, 0, bytes);
        for (size_t i = 3; i < bytes; i += 4) p[i] = 255;
    }
    self.decoder.copyDecoded({m_frame.get(), m_width, m_height, size_t(m_width) * 4});
    m_version.fetch_add(1);
}

}  // namespace lantern::stream
