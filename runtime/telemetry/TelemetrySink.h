// TelemetrySink: one JSONL file per process (DESIGN §8), written by its own thread.
//
// Contract:
//  - Ownership: the sink owns its file and its writer thread; create() opens
//    `<dir>/telemetry-<peer id hex>-<start time>.jsonl` and starts the thread; the
//    destructor drains the queue, fsyncs, closes and joins.
//  - Whole records: the writer formats complete lines and hands them to the kernel in
//    one write(2) (no stdio buffer), so a process killed at any moment leaves only whole
//    lines on disk; a record is cut only if the kernel ends a write short (a full
//    disk, or a SIGKILL during the kernel's copy, which Linux ends at a page boundary).
//  - Threads: record(), setRole() and droppedTotal() may be called from any number of
//    threads at once and never block or allocate: a record is a fixed-size struct copied
//    into a bounded lock-free MPSC ring; when the ring is full the record is dropped and
//    counted, and the writer later writes one `telemetry_dropped` record with the count.
//    flush() blocks the caller until everything recorded before it is on disk; call it
//    from one thread at a time, never from a hot path.
//  - Lifetime: producers must stop calling record() before the sink is destroyed.
//  - Limits: kind and keys are truncated to kMaxKeyChars bytes, string values to
//    kMaxTextChars bytes — except the record's first longer text (a decision's reason,
//    say), which keeps up to kMaxLongTextChars — each cut on a UTF-8 character boundary;
//    fields past
//    kMaxFields are dropped (counted in the record as `fields_truncated`) so that a
//    record stays fixed-size. Bytes that are not well-formed UTF-8 are written as
//    U+FFFD: the file is always valid UTF-8 and valid JSON.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <initializer_list>
#include <memory>
#include <mutex>
#include <span>
#include <string>
#include <string_view>
#include <thread>
#include <type_traits>
#include <vector>

#include "core/Result.h"

namespace lantern::telemetry {

enum class Role : uint8_t { Local = 0, Host = 1, Peer = 2 };
const char* roleName(Role role);

inline constexpr size_t kMaxFields = 24;
inline constexpr size_t kMaxKeyChars = 23;
inline constexpr size_t kMaxTextChars = 47;
// One text per record may be longer: reasons name figures ("raster 0.5 ms for 1 view at
// 640x360 <= budget 16.7 ms") that a 47-byte cut would lose.
inline constexpr size_t kMaxLongTextChars = 191;

// One key/value of a record as the caller passes it: views only, copied by record().
struct Field {
    template <typename T, std::enable_if_t<std::is_arithmetic_v<T>, int> = 0>
    Field(std::string_view k, T v) : key(k), number(static_cast<double>(v)) {}
    Field(std::string_view k, std::string_view v) : key(k), is_text(true), text(v) {}
    Field(std::string_view k, const char* v) : key(k), is_text(true), text(v) {}

    std::string_view key;
    bool is_text = false;
    double number = 0.0;
    std::string_view text;
};

// The fixed-size copy that travels through the queue; formatted by the writer thread.
struct Record {
    struct StoredField {
        char key[kMaxKeyChars + 1] = {};
        char text[kMaxTextChars + 1] = {};
        double number = 0.0;
        bool is_text = false;
        bool is_long = false;  // the text is in Record::long_text
    };
    uint64_t t_us = 0;
    Role role = Role::Local;
    uint8_t field_count = 0;
    uint8_t fields_truncated = 0;
    char kind[kMaxKeyChars + 1] = {};
    StoredField fields[kMaxFields];
    char long_text[kMaxLongTextChars + 1] = {};  // the one long text, if a field has it
};

// Appends `record` as one JSON object line (with '\n') to `out`. Exposed for tests.
void formatRecord(const Record& record, std::string_view peer_hex, std::string& out);

using MonotonicClock = std::function<uint64_t()>;  // microseconds, never decreasing
uint64_t steadyMicros();

struct SinkDesc {
    std::filesystem::path directory;
    uint64_t peer_id = 0;
    Role role = Role::Local;
    std::string start_time;        // empty: UTC now as YYYYMMDDTHHMMSSZ
    size_t queue_capacity = 4096;  // rounded up to a power of two
    MonotonicClock clock;          // empty: steadyMicros
};

class TelemetrySink {
public:
    static Result<std::unique_ptr<TelemetrySink>> create(const SinkDesc& desc);
    ~TelemetrySink();
    TelemetrySink(const TelemetrySink&) = delete;
    TelemetrySink& operator=(const TelemetrySink&) = delete;

    // Stamped with the construction clock, read on the calling thread (one vDSO call).
    void record(std::string_view kind, std::initializer_list<Field> fields);
    // Stamped by the caller, who already read its own clock for the frame.
    void record(uint64_t t_us, std::string_view kind, std::initializer_list<Field> fields);
    // A field list built at run time (a roster's players); the same limits.
    void recordFields(std::string_view kind, std::span<const Field> fields);
    void recordFields(uint64_t t_us, std::string_view kind, std::span<const Field> fields);

    void setRole(Role role) { m_role.store(static_cast<uint8_t>(role), std::memory_order_relaxed); }
    Role role() const { return static_cast<Role>(m_role.load(std::memory_order_relaxed)); }

    // Blocks until every record() that returned before this call is written and fsynced.
    void flush();

    uint64_t droppedTotal() const { return m_dropped_total.load(std::memory_order_relaxed); }
    const std::filesystem::path& path() const { return m_path; }
    const std::string& peerHex() const { return m_peer_hex; }

private:
    struct Slot {
        std::atomic<uint64_t> sequence{0};
        Record record;
    };

    TelemetrySink() = default;
    bool tryPush(const Record& record);
    bool tryPop(Record& record);
    void writerLoop();
    void drainInto(std::string& buffer);
    void writeDropped(std::string& buffer);
    void writeOut(std::string& buffer, bool sync);

    std::filesystem::path m_path;
    std::string m_peer_hex;
    int m_fd = -1;                // written by the writer thread only, with write(2)
    bool m_write_failed = false;  // writer thread only
    MonotonicClock m_clock;
    std::atomic<uint8_t> m_role{0};

    std::unique_ptr<Slot[]> m_slots;
    size_t m_mask = 0;
    alignas(64) std::atomic<uint64_t> m_head{0};  // next ticket a producer claims
    alignas(64) uint64_t m_tail = 0;              // writer thread only
    alignas(64) std::atomic<uint64_t> m_dropped_pending{0};
    std::atomic<uint64_t> m_dropped_total{0};

    std::mutex m_mutex;  // guards the flush/stop handshake only, never taken by record()
    std::condition_variable m_wake;
    std::condition_variable m_flushed;
    uint64_t m_flush_requested = 0;
    uint64_t m_flush_done = 0;
    bool m_stop = false;
    std::thread m_writer;
};

}  // namespace lantern::telemetry
