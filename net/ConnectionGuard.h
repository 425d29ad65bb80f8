// ConnectionGuard: the host's rules for connections that have not earned a seat yet, and
// for peers that send junk (PROTOCOL.md, "Strangers"). A connection must say Hello within
// kHandshakeDeadlineUs; one address may hold at most kMaxUnadmittedPerAddress connections
// that have been silent (no Welcome) for longer than kUnadmittedGraceUs; a peer whose
// packets fail to decode more than kMaxMalformedPerSecond times within a second is cut.
// The guard only decides: the caller disconnects, logs and records what it returns.
// Contract: a value type owned by the host's main thread; no clock reads (times are
// passed in), no I/O, no locks. Bounded by the transport's slots (one entry per
// connection, removed on closed()).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "net/Transport.h"

namespace lantern::net {

// ENet slots beyond the seats: half-open, unadmitted and refused connections take slots
// too, and "full" must be the host's decision (Refuse Full), not ENet's silence.
inline constexpr size_t kSpareSlots = 8;
inline constexpr uint64_t kHandshakeDeadlineUs = 3'000'000;
inline constexpr size_t kMaxUnadmittedPerAddress = 2;
// An honest peer sends Hello within milliseconds of connecting; the grace keeps several
// peers of one machine that connect at once (`lantern demo`) from counting as silent.
inline constexpr uint64_t kUnadmittedGraceUs = 500'000;
inline constexpr uint32_t kMaxMalformedPerSecond = 250;

struct GuardLimits {
    uint64_t handshake_deadline_us = kHandshakeDeadlineUs;
    size_t max_unadmitted_per_address = kMaxUnadmittedPerAddress;
    uint64_t unadmitted_grace_us = kUnadmittedGraceUs;
    uint32_t max_malformed_per_second = kMaxMalformedPerSecond;
};

// A connection to cut, and why (for the log and telemetry).
struct Kick {
    PeerId peer = 0;
    std::string reason;
};

class ConnectionGuard {
public:
    explicit ConnectionGuard(GuardLimits limits = {}) : m_limits(limits) {}

    // `address` is "ip:port" as the transport reports it; the cap is per ip.
    void connected(PeerId peer, std::string_view address, uint64_t now_us);
    void admitted(PeerId peer);  // it got a Welcome: no deadline, no cap
    // Being disconnected (kicked, refused, or cut by the net thread): it no longer counts
    // toward the cap, and its packets should be ignored until closed().
    void closing(PeerId peer);
    bool isClosing(PeerId peer) const;
    void closed(PeerId peer);  // the Disconnect event: forgotten
    // A packet of `peer` failed to decode: a Kick once it crossed the limit (then closing).
    std::optional<Kick> malformed(PeerId peer, uint64_t now_us);
    // Connections past the handshake deadline, and silent ones over the per-address cap
    // (the newest go; the oldest keep their place until their deadline). Each is returned
    // once and marked closing.
    std::vector<Kick> sweep(uint64_t now_us);
    size_t unadmitted() const;

private:
    struct Entry {
        PeerId peer = 0;
        std::string ip;
        uint64_t connected_us = 0;
        bool admitted = false;
        bool closing = false;
        uint64_t malformed_window_us = 0;
        uint32_t malformed = 0;
    };
    Entry* find(PeerId peer);
    const Entry* find(PeerId peer) const;

    GuardLimits m_limits;
    std::vector<Entry> m_entries;  // in connect order
};

}  // namespace lantern::net
