// DiscoverySocket: the plain UDP socket that beacons travel on (DESIGN §6). Bound to
// 0.0.0.0:<discovery port> with SO_REUSEADDR, so every Lantern process on a machine shares
// the port and each one receives every broadcast (unicast would reach only one of them);
// it sends each datagram to the broadcast address of every chosen interface, and to
// 127.255.255.255 for the loopback interface, which is how peers on one machine meet.
//
// Which interfaces: `--discovery IFACE[,IFACE...]`. The default (an empty list) is every
// interface that is up with an IPv4 broadcast address, plus loopback. Tests, CI and
// benchmarks choose `lo` only: the machines' real networks are not ours to broadcast on.
// With a list, datagrams that arrive on any other interface are dropped and counted, so a
// loopback-only peer never hears, and never joins, a host on a real network.
//
// Contract: owns one non-blocking socket (closed by the destructor); one thread uses it
// (the runtime's main loop); no clock reads, never blocks: receive() takes at most a
// bounded number of datagrams per call so a flood cannot stall the caller. Errors name
// errno's text and the address or interface concerned.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "net/Beacon.h"

namespace lantern::net {

// A beacon interval's worth for a full session, many times over; the rest waits a call.
inline constexpr size_t kMaxDatagramsPerReceive = 64;
// Larger than any beacon, so an oversized datagram still arrives oversized (and is refused
// as too large) instead of being cut down to something that might look valid.
inline constexpr size_t kDiscoveryReceiveBytes = 256;

struct DiscoveryConfig {
    uint16_t port = kDiscoveryPort;       // 0: a free port chosen by the kernel (tests)
    std::vector<std::string> interfaces;  // empty: every interface with a broadcast address
};

// "lo" / "lo,eth0" → names; "all" → empty (the default). Empty names, a name longer than
// the kernel allows, and an empty list are errors.
std::vector<std::string> parseInterfaceList(std::string_view list, std::string& error);

struct BroadcastTarget {
    std::string interface;  // "lo", "eth0"
    unsigned ifindex = 0;
    Ipv4Endpoint to;  // the interface's broadcast address (127.255.255.255 for loopback)
};

struct Datagram {
    std::vector<uint8_t> bytes;
    Ipv4Endpoint from;
};

struct DiscoveryCounters {
    uint64_t sent = 0;             // datagrams, one per target
    uint64_t send_failed = 0;      // a target refused (would block, unreachable, ...)
    uint64_t received = 0;         // handed to the caller
    uint64_t other_interface = 0;  // arrived on an interface that was not chosen
    uint64_t receive_errors = 0;   // queued socket errors (e.g. ICMP), skipped
};

class DiscoverySocket {
public:
    // Resolves the interfaces and binds; nullptr with `error` set on failure, e.g.
    // "discovery: cannot bind UDP 0.0.0.0:47301: Address already in use" or
    // "discovery: no interface named 'eth9' (have: lo, eth0)".
    static std::unique_ptr<DiscoverySocket> open(const DiscoveryConfig& config, std::string& error);
    ~DiscoverySocket();
    DiscoverySocket(const DiscoverySocket&) = delete;
    DiscoverySocket& operator=(const DiscoverySocket&) = delete;

    uint16_t port() const { return m_port; }  // as bound (useful after port 0)
    int fd() const { return m_fd; }           // for poll(); the socket stays ours
    const std::vector<BroadcastTarget>& targets() const { return m_targets; }
    // Re-reads the interfaces' broadcast addresses (they change when a network comes and
    // goes); on failure the old targets stay and `error` says why.
    bool refreshTargets(std::string& error);
    // One datagram to every target; returns how many took it. `error` is cleared, then names
    // the first target that failed ("discovery: cannot send to 127.255.255.255:47301 (lo):
    // ..."); the others are still tried.
    size_t send(std::span<const uint8_t> bytes, std::string& error);
    // Appends at most `max_datagrams` waiting datagrams to `out`; returns how many.
    size_t receive(std::vector<Datagram>& out, size_t max_datagrams = kMaxDatagramsPerReceive);
    const DiscoveryCounters& counters() const { return m_counters; }

private:
    DiscoverySocket() = default;
    bool chosen(unsigned ifindex) const;

    int m_fd = -1;
    uint16_t m_port = 0;
    std::vector<std::string> m_interfaces;
    std::vector<BroadcastTarget> m_targets;
    DiscoveryCounters m_counters;
};

// The broadcast targets for `interfaces` (empty: all with a broadcast address, plus
// loopback), from getifaddrs; empty with `error` set if a chosen one is missing, down or
// has no IPv4 broadcast address.
std::vector<BroadcastTarget> resolveBroadcastTargets(const std::vector<std::string>& interfaces,
                                                     std::string& error);

}  // namespace lantern::net
