// AuthLimiter: the host's limit on PIN guesses (PROTOCOL.md, "Session security"). A wrong
// PIN costs an online attempt; this makes attempts slow: after kMaxFailures failed
// handshakes from one IP address within kFailureWindowUs, that address is refused for
// kLockoutUs (no key exchange is run for it), and the count starts again after that.
// 10 000 four-digit PINs then take a guesser from one address about 28 hours.
//
// Contract: pure logic, time passed in (µs, monotonic); bounded (the oldest address is
// forgotten beyond kMaxAddresses). One owner thread (the host's net thread).
#pragma once

#include <cstdint>
#include <deque>
#include <string>
#include <unordered_map>

namespace lantern::net {

inline constexpr uint32_t kAuthMaxFailures = 3;
inline constexpr uint64_t kAuthFailureWindowUs = 10'000'000;
inline constexpr uint64_t kAuthLockoutUs = 30'000'000;
inline constexpr size_t kAuthMaxAddresses = 1024;

class AuthLimiter {
public:
    // µs until `ip` may try again; 0: it may try now.
    uint64_t refusedFor(const std::string& ip, uint64_t now_us) const;
    // A failed handshake (wrong PIN, or a broken one) from `ip`.
    void failed(const std::string& ip, uint64_t now_us);
    size_t addresses() const { return m_by_ip.size(); }

private:
    struct Entry {
        std::deque<uint64_t> failures;  // within the window, oldest first (<= kAuthMaxFailures)
        uint64_t locked_until_us = 0;
    };
    std::unordered_map<std::string, Entry> m_by_ip;
    std::deque<std::string> m_order;  // first failure order, for forgetting
};

// "127.0.0.1:5000" → "127.0.0.1" (a guesser changes ports for free, not addresses).
std::string ipOf(const std::string& address);

}  // namespace lantern::net
