// FuzzUtil: what the libFuzzer targets of tests/fuzz share: a check that aborts (so
// libFuzzer records the input as a crash), the record framing of multi-message inputs,
// and building a framed wire message around a fuzzed payload.
// Contract: header only, no state; one fuzz process runs one target on one thread.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <span>
#include <vector>

#include "net/Wire.h"

namespace lantern::fuzz {

// A broken invariant is a finding like a crash: print why and abort.
#define LANTERN_FUZZ_CHECK(cond, ...)                                                            \
    do {                                                                                         \
        if (!(cond)) {                                                                           \
            std::fprintf(stderr, "fuzz check failed at %s:%d: %s: ", __FILE__, __LINE__, #cond); \
            std::fprintf(stderr, __VA_ARGS__);                                                   \
            std::fprintf(stderr, "\n");                                                          \
            std::abort();                                                                        \
        }                                                                                        \
    } while (0)

// A multi-message input is a run of records: u8 tag, u16 little-endian length, bytes.
// A record cut short by the end of the input is passed with what is left, so a
// mutation never wastes the input's tail.
struct Record {
    uint8_t tag = 0;
    std::span<const uint8_t> bytes;
};

template <class Fn>
void forEachRecord(std::span<const uint8_t> input, size_t max_records, Fn&& fn) {
    size_t at = 0;
    for (size_t n = 0; n < max_records && at + 3 <= input.size(); ++n) {
        const uint8_t tag = input[at];
        const size_t want = size_t(input[at + 1]) | size_t(input[at + 2]) << 8;
        at += 3;
        const size_t len = std::min(want, input.size() - at);
        fn(Record{tag, input.subspan(at, len)});
        at += len;
    }
}

inline void appendRecord(std::vector<uint8_t>& out, uint8_t tag, std::span<const uint8_t> bytes) {
    out.push_back(tag);
    out.push_back(uint8_t(bytes.size()));
    out.push_back(uint8_t(bytes.size() >> 8));
    out.insert(out.end(), bytes.begin(), bytes.end());
}

// A well-formed header (magic, this build's version, `type`, no flags, the length) in
// front of `payload`: lets a target spend its mutations on the payload's parser.
inline std::vector<uint8_t> framed(uint8_t type, std::span<const uint8_t> payload) {
    const size_t length = std::min<size_t>(payload.size(), 0xFFFF);
    std::vector<uint8_t> bytes = {uint8_t(net::kMagic),
                                  uint8_t(net::kMagic >> 8),
                                  uint8_t(net::kMagic >> 16),
                                  uint8_t(net::kMagic >> 24),
                                  uint8_t(net::kProtocolVersion),
                                  uint8_t(net::kProtocolVersion >> 8),
                                  type,
                                  0,
                                  uint8_t(length),
                                  uint8_t(length >> 8)};
    bytes.insert(bytes.end(), payload.begin(), payload.begin() + std::ptrdiff_t(length));
    return bytes;
}

// The payload of an encoded message (what follows its header).
inline std::span<const uint8_t> payloadOf(const std::vector<uint8_t>& encoded) {
    return std::span<const uint8_t>(encoded).subspan(net::kHeaderBytes);
}

}  // namespace lantern::fuzz
