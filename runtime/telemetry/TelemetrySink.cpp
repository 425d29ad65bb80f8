#include "telemetry/TelemetrySink.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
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

bool isContinuation(unsigned char c) {
    return (c & 0xC0) == 0x80;
}

// Copies at most capacity - 1 bytes and never cuts a UTF-8 character in two: a cut
// that would land inside one ends before it (at most 3 bytes back; what is invalid
// anyway is left to appendEscaped to replace).
void copyTruncated(char* out, size_t capacity, std::string_view in) {
    size_t n = std::min(in.size(), capacity - 1);
    if (n < in.size()) {
        for (int back = 0; back < 3 && n > 0 && isContinuation(uint8_t(in[n])); ++back) --n;
    }
    std::memcpy(out, in.data(), n);
    out[n] = '\0';
}

// Bytes in the well-formed UTF-8 character at p (RFC 3629: shortest form, no
// surrogates, at most U+10FFFF), or 0 when p does not start one. p is NUL-terminated,
// and NUL is never a continuation byte, so no check reads past the end.
size_t utf8Length(const unsigned char* p) {
    const unsigned char c = p[0];
    if (c < 0x80) return 1;
    size_t length = 0;
    unsigned char low = 0x80, high = 0xBF;  // the allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
        length = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
        length = 3;
        if (c == 0xE0) low = 0xA0;   // no overlong forms
        if (c == 0xED) high = 0x9F;  // no UTF-16 surrogates
    } else if (c >= 0xF0 && c <= 0xF4) {
        length = 4;
        if (c == 0xF0) low = 0x90;   // no overlong forms
        if (c == 0xF4) high = 0x8F;  // nothing above U+10FFFF
    } else {
        return 0;
    }
    if (p[1] < low || p[1] > high) return 0;
    for (size_t i = 2; i < length; ++i)
        if (!isContinuation(p[i])) return 0;
    return length;
}

// A JSON string of `text`. Bytes that are not well-formed UTF-8 become U+FFFD, so the
// file is valid UTF-8 whatever a caller passed (a peer's name, a cut message).
void appendEscaped(std::string& out, const char* text) {
    out += '"';
    const auto* p = reinterpret_cast<const unsigned char*>(text);
    while (*p != '\0') {
        const unsigned char c = *p;
        if (c == '"' || c == '\\') {
            out += '\\';
            out += static_cast<char>(c);
            ++p;
        } else if (c < 0x20) {
            char buffer[8];
            std::snprintf(buffer, sizeof(buffer), "\\u%04x", c);
            out += buffer;
            ++p;
        } else if (const size_t n = utf8Length(p); n != 0) {
            out.append(reinterpret_cast<const char*>(p), n);
            p += n;
        } else {
            out += "\\ufffd";
            ++p;
        }
    }
    out += '"';
}

// Writes all of `data` (whole lines) with as few write(2) calls as the kernel allows:
// one, unless it is interrupted or the disk fills. Returns errno, or 0.
int writeAll(int fd, const char* data, size_t size) {
    while (size > 0) {
        const ssize_t n = ::write(fd, data, size);
        if (n < 0) {
            if (errno == EINTR) continue;
            return errno;
        }
        data += n;
        size -= size_t(n);
    }
    return 0;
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
            appendEscaped(out, field.is_long ? record.long_text : field.text);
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
    sink->m_fd = ::open(sink->m_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
    if (sink->m_fd < 0) {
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
    if (m_fd >= 0) ::close(m_fd);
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
    bool long_used = false;
    for (const Field& f : fields) {
        if (r.field_count == kMaxFields) {
            ++r.fields_truncated;
            continue;
        }
        Record::StoredField& out = r.fields[r.field_count++];
        copyTruncated(out.key, sizeof(out.key), f.key);
        out.is_text = f.is_text;
        out.number = f.number;
        if (!f.is_text) continue;
        if (f.text.size() > kMaxTextChars && !long_used) {
            long_used = out.is_long = true;
            copyTruncated(r.long_text, sizeof(r.long_text), f.text);
        } else {
            copyTruncated(out.text, sizeof(out.text), f.text);
        }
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

// `buffer` holds only whole lines, and goes to the file in one write(2): no user-space
// buffer sits between a record and the kernel, so a process killed at any moment leaves
// whole lines only (stdio used to write 4 KB blocks, cutting records in half).
void TelemetrySink::writeOut(std::string& buffer, bool sync) {
    if (!buffer.empty() && !m_write_failed) {
        if (const int error = writeAll(m_fd, buffer.data(), buffer.size()); error != 0) {
            // Once: a full disk must not fill stderr too. The records are lost.
            std::fprintf(stderr, "telemetry: %s: write failed: %s; no more records written\n",
                         m_path.c_str(), std::strerror(error));
            m_write_failed = true;
        }
    }
    buffer.clear();
    if (sync && !m_write_failed) ::fsync(m_fd);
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
