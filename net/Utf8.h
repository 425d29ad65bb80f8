// Utf8: strict UTF-8 checks for text that crosses the wire or the command line, and
// byte-bounded cuts that never split a character (PROTOCOL.md, "Framing": text).
// Contract: pure functions over caller-owned bytes; no allocation except the returned
// string of truncateUtf8; no globals, any thread. Nothing here trusts its input: every
// byte string, however broken, gets an answer.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace lantern::net {

// Why a byte string is not acceptable text: the byte offset of the first bad sequence
// and a static description ("overlong encoding", "control character", ...).
struct TextError {
    size_t offset = 0;
    const char* reason = "";
    unsigned code_point = 0;  // the control character's code point, when that is the reason
};

// Strict RFC 3629 UTF-8: no overlong forms, no surrogates (U+D800..U+DFFF), nothing above
// U+10FFFF, no truncated or stray continuation bytes. Nothing when `s` is valid.
std::optional<TextError> checkUtf8(std::string_view s);

// checkUtf8, and no control characters: C0 (below U+0020), DEL (U+007F) and C1
// (U+0080..U+009F), so text cannot carry line breaks or terminal escapes into logs.
std::optional<TextError> checkText(std::string_view s);

// "invalid UTF-8 at byte 3 (overlong encoding)" / "control character U+0009 at byte 1".
std::string describe(const TextError& error);

// The length of the longest prefix of `s` of at most `max_bytes` that ends on a character
// boundary (for valid UTF-8 that is a whole number of characters; invalid input is cut
// before any continuation byte, never inside a sequence it starts).
size_t utf8PrefixLength(std::string_view s, size_t max_bytes);
std::string truncateUtf8(std::string_view s, size_t max_bytes);

}  // namespace lantern::net
