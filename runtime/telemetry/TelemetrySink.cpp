#include "telemetry/TelemetrySink.h"

#include <unistd.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <ctime>

namespace lantern::telemetry {

const char* roleName(Role role) {
    switch (role) {
        case Role::Host:
            return "host";
        case Role::Peer:
            return "peer";
        case Role::Local:
            break;
    }
    return "local";
}

uint64_t steadyMicros() {
    using namespace std::chrono;
    return static_cast<uint64_t>(
        duration_cast<microseconds>(steady_clock::now().time_since_epoch()).count());
}

namespace {

// The writer wakes this often on its own: producers never signal it, because a
// notify is a syscall on the hot path.
constexpr auto kWriterPeriod = std::chrono::milliseconds(5);

// Cut at a UTF-8 character boundary: a split character would make the line invalid
// UTF-8, and readers (`lantern report`) then skip it.
void copyTruncated(char* out, size_t capacity, std::string_view in) {
    size_t n = std::min(in.size(), capacity - 1);
    if (n < in.size())
        while (n > 0 && (static_cast<unsigned char>(in[n]) & 0xC0u) == 0x80u) --n;
    std::memcpy(out, in.data(), n);
    out[n] = '\0';
}

void appendEscaped(std::string& out, const char* text) {
    out += '"';
    for (const char* p = text; *p != '\0'; ++p) {
        const auto c = static_cast<unsigned char>(*p);
        if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
        } else if (c < 0x20) {
            char buffer[8];
            std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
            out += buffer;
        } else {
            out += static_cast<char>(c);
        }
    }
    out += '"';
}

void appendNumber(std::string& out, double value) {
    // JSON has no NaN/Inf; null keeps the line parseable and says "no value".
    if (!std::isfinite(value)) {
        out += "null";
        return;
    }
    char buffer[32];
    const auto result = std::to_chars(buffer, buffer + sizeof(buffer), value);
    out.append(buffer, result.ptr);
}

std::string utcNow() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char buffer[32];
    std::strftime(buffer, sizeof(buffer), "%Y%m%dT%H%M%SZ", &utc);
    return buffer;
}

std::string hex16(uint64_t value) {
    char buffer[17];
    std::snprintf(buffer, sizeof(buffer), "%016llx", static_cast<unsigned long long>(value));
    return buffer;
}

}  // namespace

void formatRecord(const Record& record, std::string_view peer_hex, std::string& out) {
    out += "{\"t_us\":";
    out += std::to_string(record.t_us);
    out += ",\"role\":\"";
    out += roleName(record.role);
    out += "\",\"peer\":\"";
    out += peer_hex;
    out += "\",\"kind\":";
    appendEscaped(out, record.kind);
    for (uint8_t i = 0; i < record.field_count; ++i) {
        const Record::StoredField& field = record.fields[i];
        out += ',';
        appendEscaped(out, field.key);
        out += ':';
        if (field.is_text) {
            appendEscaped(out, field.text);
        } else {
            appendNumber(out, field.number);
        }
    }
    if (record.fields_truncated != 0) {
        out += ",\"fields_truncated\":";
        out += std::to_string(record.fields_truncated);
    }
    out += "}\n";
}

Result<std::unique_ptr<TelemetrySink>> TelemetrySink::create(const SinkDesc& desc) {
    std::unique_ptr<TelemetrySink> sink(new TelemetrySink());
    sink->m_peer_hex = hex16(desc.peer_id);
    const std::string start = desc.start_time.empty() ? utcNow() : desc.start_time;
    sink->m_path = desc.directory / ("telemetry-" + sink->m_peer_hex + "-" + start + ".jsonl");
    std::error_code ec;
    std::filesystem::create_directories(desc.directory, ec);
    sink->m_file = std::fopen(sink->m_path.c_str(), "wb");
    if (sink->m_file == nullptr) {
        return makeError(sink->m_path.string() + ": cannot create: " + std::strerror(errno));
    }
    sink->m_clock = desc.clock ? desc.clock : MonotonicClock(&steadyMicros);
    sink->setRole(desc.role);
    const size_t capacity = std::bit_ceil(std::max<size_t>(desc.queue_capacity, 2));
    sink->m_slots = std::make_unique<Slot[]>(capacity);
    sink->m_mask = capacity - 1;
    for (size_t i = 0; i < capacity; ++i) {
        sink->m_slots[i].sequence.store(i, std::memory_order_relaxed);
    }
    sink->m_writer = std::thread([raw = sink.get()] { raw->writerLoop(); });
    return sink;
}

TelemetrySink::~TelemetrySink() {
    {
        std::lock_guard lock(m_mutex);
        m_stop = true;
    }
    m_wake.notify_one();
    if (m_writer.joinable()) m_writer.join();
    if (m_file != nullptr) std::fclose(m_file);
}

void TelemetrySink::record(std::string_view kind, std::initializer_list<Field> fields) {
    record(m_clock(), kind, fields);
}

void TelemetrySink::record(uint64_t t_us, std::string_view kind,
                           std::initializer_list<Field> fields) {
    recordFields(t_us, kind, std::span<const Field>(fields.begin(), fields.size()));
}

void TelemetrySink::recordFields(std::string_view kind, std::span<const Field> fields) {
    recordFields(m_clock(), kind, fields);
}

void TelemetrySink::recordFields(uint64_t t_us, std::string_view kind,
                                 std::span<const Field> fields) {
    Record r;
    r.t_us = t_us;
    r.role = role();
    copyTruncated(r.kind, sizeof(r.kind), kind);
    for (const Field& f : fields) {
        if (r.field_count == kMaxFields) {
            ++r.fields_truncated;
            continue;
        }
        Record::StoredField& out = r.fields[r.field_count++];
        copyTruncated(out.key, sizeof(out.key), f.key);
        out.is_text = f.is_text;
        out.number = f.number;
        if (f.is_text) copyTruncated(out.text, sizeof(out.text), f.text);
    }
    if (!tryPush(r)) {
        m_dropped_pending.fetch_add(1, std::memory_order_relaxed);
        m_dropped_total.fetch_add(1, std::memory_order_relaxed);
    }
}

// Vyukov's bounded queue: each slot's sequence says whose turn it is, so producers
// only contend on one CAS of m_head and the single consumer needs no atomics of its own.
bool TelemetrySink::tryPush(const Record& record) {
    uint64_t pos = m_head.load(std::memory_order_relaxed);
    for (;;) {
        Slot& slot = m_slots[pos & m_mask];
        const uint64_t seq = slot.sequence.load(std::memory_order_acquire);
        const auto diff = static_cast<int64_t>(seq - pos);
        if (diff == 0) {
            if (m_head.compare_exchange_weak(pos, pos + 1, std::memory_order_relaxed)) {
                slot.record = record;
                slot.sequence.store(pos + 1, std::memory_order_release);
                return true;
            }
        } else if (diff < 0) {
            return false;  // full: the writer has not freed this slot yet
        } else {
            pos = m_head.load(std::memory_order_relaxed);
        }
    }
}

bool TelemetrySink::tryPop(Record& record) {
    Slot& slot = m_slots[m_tail & m_mask];
    if (slot.sequence.load(std::memory_order_acquire) != m_tail + 1) return false;
    record = slot.record;
    slot.sequence.store(m_tail + m_mask + 1, std::memory_order_release);
    ++m_tail;
    return true;
}

void TelemetrySink::drainInto(std::string& buffer) {
    Record r;
    while (tryPop(r)) {
        formatRecord(r, m_peer_hex, buffer);
        if (buffer.size() > 64 * 1024) writeOut(buffer, false);
    }
}

void TelemetrySink::writeDropped(std::string& buffer) {
    const uint64_t dropped = m_dropped_pending.exchange(0, std::memory_order_relaxed);
    if (dropped == 0) return;
    Record r;
    r.t_us = m_clock();
    r.role = role();
    copyTruncated(r.kind, sizeof(r.kind), "telemetry_dropped");
    copyTruncated(r.fields[0].key, sizeof(r.fields[0].key), "count");
    r.fields[0].number = static_cast<double>(dropped);
    copyTruncated(r.fields[1].key, sizeof(r.fields[1].key), "total");
    r.fields[1].number = static_cast<double>(droppedTotal());
    r.field_count = 2;
    formatRecord(r, m_peer_hex, buffer);
}

void TelemetrySink::writeOut(std::string& buffer, bool sync) {
    if (!buffer.empty()) std::fwrite(buffer.data(), 1, buffer.size(), m_file);
    buffer.clear();
    if (sync) {
        std::fflush(m_file);
        ::fsync(fileno(m_file));
    }
}

void TelemetrySink::writerLoop() {
    std::string buffer;
    buffer.reserve(128 * 1024);
    for (;;) {
        uint64_t flush_target = 0;
        bool stop = false;
        {
            std::unique_lock lock(m_mutex);
            m_wake.wait_for(lock, kWriterPeriod,
                            [&] { return m_stop || m_flush_requested != m_flush_done; });
            flush_target = m_flush_requested;
            stop = m_stop;
        }
        drainInto(buffer);
        writeDropped(buffer);
        const bool sync = stop || flush_target != m_flush_done;
        writeOut(buffer, sync);
        if (sync) {
            {
                std::lock_guard lock(m_mutex);
                m_flush_done = flush_target;
            }
            m_flushed.notify_all();
        }
        if (stop) return;
    }
}

void TelemetrySink::flush() {
    std::unique_lock lock(m_mutex);
    const uint64_t target = ++m_flush_requested;
    m_wake.notify_one();
    m_flushed.wait(lock, [&] { return m_flush_done >= target; });
}

}  // namespace lantern::telemetry
