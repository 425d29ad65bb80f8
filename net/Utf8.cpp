// Utf8.cpp: one decoder loop shared by checkUtf8 and checkText. See Utf8.h.
#include "net/Utf8.h"

#include <cstdint>
#include <cstdio>

namespace lantern::net {
namespace {

bool isContinuation(uint8_t b) {
    return (b & 0xC0u) == 0x80u;
}

// Decodes the sequence at s[i]; on success sets `cp` and `len`, else returns the reason.
const char* decodeOne(std::string_view s, size_t i, unsigned& cp, size_t& len) {
    const auto b0 = uint8_t(s[i]);
    if (b0 < 0x80u) {
        cp = b0;
        len = 1;
        return nullptr;
    }
    if (isContinuation(b0)) return "stray continuation byte";
    // 0xC0/0xC1 could only start overlong 2-byte forms; 0xF5.. would exceed U+10FFFF.
    if (b0 == 0xC0u || b0 == 0xC1u) return "overlong encoding";
    if (b0 >= 0xF5u) return "byte not used in UTF-8";
    len = b0 >= 0xF0u ? 4 : b0 >= 0xE0u ? 3 : 2;
    if (s.size() - i < len) return "truncated sequence";
    cp = b0 & (0xFFu >> (len + 1));
    for (size_t k = 1; k < len; ++k) {
        const auto b = uint8_t(s[i + k]);
        if (!isContinuation(b)) return "truncated sequence";
        cp = (cp << 6) | (b & 0x3Fu);
    }
    static constexpr unsigned kMinForLength[5] = {0, 0, 0x80, 0x800, 0x10000};
    if (cp < kMinForLength[len]) return "overlong encoding";
    if (cp >= 0xD800u && cp <= 0xDFFFu) return "UTF-16 surrogate";
    if (cp > 0x10FFFFu) return "above U+10FFFF";
    return nullptr;
}

bool isControl(unsigned cp) {
    return cp < 0x20u || cp == 0x7Fu || (cp >= 0x80u && cp <= 0x9Fu);
}

std::optional<TextError> scan(std::string_view s, bool controls_allowed) {
    for (size_t i = 0; i < s.size();) {
        unsigned cp = 0;
        size_t len = 0;
        if (const char* why = decodeOne(s, i, cp, len)) return TextError{i, why, 0};
        if (!controls_allowed && isControl(cp)) return TextError{i, "control character", cp};
        i += len;
    }
    return std::nullopt;
}

}  // namespace

std::optional<TextError> checkUtf8(std::string_view s) {
    return scan(s, true);
}

std::optional<TextError> checkText(std::string_view s) {
    return scan(s, false);
}

std::string describe(const TextError& error) {
    char buf[96];
    if (error.code_point != 0 || std::string_view(error.reason) == "control character") {
        std::snprintf(buf, sizeof buf, "control character U+%04X at byte %zu", error.code_point,
                      error.offset);
    } else {
        std::snprintf(buf, sizeof buf, "invalid UTF-8 at byte %zu (%s)", error.offset,
                      error.reason);
    }
    return buf;
}

size_t utf8PrefixLength(std::string_view s, size_t max_bytes) {
    if (s.size() <= max_bytes) return s.size();
    size_t end = max_bytes;
    // s[end] is the first byte left out: while it continues a sequence, that sequence
    // started inside the prefix and must go too.
    while (end > 0 && isContinuation(uint8_t(s[end]))) --end;
    return end;
}

std::string truncateUtf8(std::string_view s, size_t max_bytes) {
    return std::string(s.substr(0, utf8PrefixLength(s, max_bytes)));
}

}  // namespace lantern::net
