// DropLog.cpp: see DropLog.h for the aggregation rule and the contract.
#include "telemetry/DropLog.h"

namespace lantern::telemetry {

namespace {
// Callers on different threads read the clock at different moments: a stamp a little
// older than the key's last record is "no time passed", not a wrapped eternity.
uint64_t since(uint64_t now_us, uint64_t then_us) {
    return now_us > then_us ? now_us - then_us : 0;
}
}  // namespace

void DropLog::add(std::string_view stage, std::string_view reason, uint64_t conn, uint64_t frame,
                  uint64_t now_us) {
    std::lock_guard lock(m_mutex);
    ++m_total;
    Key key{stage, reason, conn};
    auto it = m_keys.find(key);
    if (it == m_keys.end()) {
        // A flood of fresh connection ids must not grow the map without bound.
        if (m_keys.size() >= kMaxKeys) key = {stage, reason, 0};
        it = m_keys.try_emplace(key).first;
    }
    Entry& e = it->second;
    ++e.pending;
    e.frame = frame;
    if (!e.written || since(now_us, e.last_write_us) >= m_window_us) write(key, e, now_us);
}

void DropLog::tick(uint64_t now_us) {
    std::lock_guard lock(m_mutex);
    for (auto it = m_keys.begin(); it != m_keys.end();) {
        Entry& e = it->second;
        const uint64_t quiet = since(now_us, e.last_write_us);
        if (e.pending > 0 && quiet >= m_window_us) write(it->first, e, now_us);
        if (e.pending == 0 && quiet >= 2 * m_window_us) {
            it = m_keys.erase(it);  // a new drop of this key is written at once again
        } else {
            ++it;
        }
    }
}

void DropLog::flush() {
    std::lock_guard lock(m_mutex);
    for (auto& [key, e] : m_keys)
        if (e.pending > 0) write(key, e, e.last_write_us);
}

uint64_t DropLog::total() const {
    std::lock_guard lock(m_mutex);
    return m_total;
}

uint64_t DropLog::recordsWritten() const {
    std::lock_guard lock(m_mutex);
    return m_records;
}

void DropLog::write(const Key& key, Entry& e, uint64_t now_us) {
    const auto& [stage, reason, conn] = key;
    if (m_sink != nullptr) {
        if (conn != 0) {
            m_sink->record("drop", {{"stage", stage},
                                    {"reason", reason},
                                    {"conn", conn},
                                    {"frame", e.frame},
                                    {"count", e.pending}});
        } else {
            m_sink->record(
                "drop",
                {{"stage", stage}, {"reason", reason}, {"frame", e.frame}, {"count", e.pending}});
        }
    }
    ++m_records;
    e.pending = 0;
    e.written = true;
    e.last_write_us = now_us;
}

}  // namespace lantern::telemetry
