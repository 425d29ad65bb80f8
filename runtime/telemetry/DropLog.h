// DropLog: `drop` telemetry records, aggregated so that a peer sending garbage cannot
// grow the telemetry file faster than a few records a second (DESIGN §8, §9). Drops are
// counted per key (stage, reason, conn); a key writes at most one record per window (1 s):
// the first drop of a quiet key is written at once (count 1), later ones are summed and
// written when the window since that key's last record has passed (tick() or the next
// drop). Each record's `count` is the drops since the key's previous record, so the sum
// of `count` over a file is every drop. At most kMaxKeys keys are tracked; past that, new
// keys fold into conn 0 of their (stage, reason).
//
// Threads: add(), tick(), flush() from any thread (one mutex, held for a map lookup and
// at most a few record() calls, which never block). Lifetime: borrows the sink, which
// must outlive it; `stage` and `reason` must be string literals or otherwise outlive it
// (they are kept as views). Time: passed in, µs on the caller's monotonic clock.
#pragma once

#include <cstdint>
#include <map>
#include <mutex>
#include <string_view>
#include <tuple>

#include "telemetry/TelemetrySink.h"

namespace lantern::telemetry {

class DropLog {
public:
    static constexpr size_t kMaxKeys = 256;

    // `sink` may be null (no telemetry: only counted).
    explicit DropLog(TelemetrySink* sink, uint64_t window_us = 1'000'000)
        : m_sink(sink), m_window_us(window_us) {}

    // One drop. `conn` 0 = none (the field is left out); `frame` is kept per record (the
    // last one counted).
    void add(std::string_view stage, std::string_view reason, uint64_t conn, uint64_t frame,
             uint64_t now_us);
    // Writes every key whose window has passed; forgets keys quiet for two windows.
    void tick(uint64_t now_us);
    // Writes everything pending now (before the sink is flushed at exit).
    void flush();
    uint64_t total() const;
    uint64_t recordsWritten() const;

private:
    using Key = std::tuple<std::string_view, std::string_view, uint64_t>;
    struct Entry {
        uint64_t pending = 0;
        uint64_t frame = 0;
        uint64_t last_write_us = 0;
        bool written = false;
    };
    void write(const Key& key, Entry& e, uint64_t now_us);

    TelemetrySink* m_sink;
    uint64_t m_window_us;
    mutable std::mutex m_mutex;
    std::map<Key, Entry> m_keys;
    uint64_t m_total = 0;
    uint64_t m_records = 0;
};

}  // namespace lantern::telemetry
