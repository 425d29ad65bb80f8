#include "stream/DecodeWorker.h"

namespace lantern::stream {

DecodeWorker::DecodeWorker(std::function<uint64_t()> clock_us, size_t capacity)
    : m_clock(std::move(clock_us)), m_capacity(capacity) {
    m_thread = std::thread([this] { run(); });
}

DecodeWorker::~DecodeWorker() {
    {
        std::lock_guard lock(m_queue_mutex);
        m_stop = true;
    }
    m_wake.notify_all();
    m_thread.join();
}

void DecodeWorker::push(DecodeJob&& job) {
    {
        std::lock_guard lock(m_queue_mutex);
        if (m_jobs.size() >= m_capacity) {
            // Tables are never the ones dropped: without them no slice of that quality decodes.
            for (auto it = m_jobs.begin(); it != m_jobs.end(); ++it) {
                if (it->kind == DecodeJob::Kind::Slice) {
                    m_jobs.erase(it);
                    m_queue_drops.fetch_add(1);
                    break;
                }
            }
        }
        m_jobs.push_back(std::move(job));
    }
    m_wake.notify_one();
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
    if (m_width != 0) fn(m_frame.data(), m_width, m_height);
}

void DecodeWorker::run() {
    for (;;) {
        DecodeJob job;
        {
            std::unique_lock lock(m_queue_mutex);
            m_wake.wait(lock, [&] { return m_stop || !m_jobs.empty(); });
            if (m_stop) return;
            job = std::move(m_jobs.front());
            m_jobs.pop_front();
        }
        decode(job);
    }
}

void DecodeWorker::decode(DecodeJob& job) {
    DecodeResult r;
    r.frame_id = job.frame_id;
    if (job.kind == DecodeJob::Kind::Tables) {
        if (auto set = m_decoder.setTables(job.quality, job.bytes); !set) {
            r.status = DecodeResult::Status::BadTables;
            r.error = set.error();
        } else {
            return;  // nothing to report
        }
    } else if (!m_decoder.hasTables(job.quality)) {
        r.status = DecodeResult::Status::NoTables;
    } else {
        const uint64_t start = m_clock();
        std::lock_guard lock(m_frame_mutex);
        if (job.view_width != m_width || job.view_height != m_height) {
            m_width = job.view_width;
            m_height = job.view_height;
            m_frame.assign(size_t(m_width) * m_height * 4, 0);
            for (size_t p = 3; p < m_frame.size(); p += 4) m_frame[p] = 255;
        }
        const RgbaFrameBuffer frame{m_frame.data(), m_width, m_height, size_t(m_width) * 4};
        if (auto d = m_decoder.decodeSlice(job.quality, job.x, job.y, job.bytes, frame); !d) {
            r.status = DecodeResult::Status::Corrupt;
            r.error = d.error();
        } else {
            m_version.fetch_add(1);
        }
        r.decode_us = uint32_t(std::min<uint64_t>(m_clock() - start, UINT32_MAX));
    }
    std::lock_guard lock(m_queue_mutex);
    m_results.push_back(std::move(r));
}

}  // namespace lantern::stream
