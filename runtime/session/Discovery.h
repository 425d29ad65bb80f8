// Discovery: the runtime side of discovery and election (DESIGN §6): one DiscoverySocket and
// one net::Election driven by the caller's clock, beacons in and out, refusals logged at
// most once a second. The rules are net/Election's; this only moves datagrams and adds
// what the play session asks of the roster (is that host still beaconing? am I the likely
// winner? who beaconed as a host lately?).
// Contract: owned and used by one thread (the play session's main loop); poll() never
// blocks (the socket is non-blocking and receives a bounded number of datagrams per call).
// Test hook: beacons from display names in `deaf_to` are dropped until `deaf_until_us`
// (a split on one machine, healed when the time is up).
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/Result.h"
#include "net/DiscoverySocket.h"
#include "net/Election.h"

namespace lantern::session {

struct DiscoveryDesc {
    std::string session = "lantern";
    std::string display_name;
    uint64_t machine_id = 0;
    uint32_t score = 0;
    uint16_t host_port = 0;  // the ENet port this machine would host on (!= 0)
    uint8_t player_count = 1;
    uint64_t discovery_window_us = net::kDiscoveryWindowUs;
    net::DiscoveryConfig socket;  // port and interfaces
    std::vector<std::string> deaf_to;
    uint64_t deaf_until_us = 0;
};

class Discovery {
public:
    static Result<std::unique_ptr<Discovery>> open(const DiscoveryDesc& desc, uint64_t now_us);

    // Receives what waits, steps the election, sends a beacon if one is due. True when the
    // decision changed (Election::decision().generation moved).
    bool poll(uint64_t now_us);
    net::Election& election() { return m_election; }
    const net::Decision& decision() const { return m_election.decision(); }
    const net::DiscoverySocket& socket() const { return *m_socket; }
    // µs since the last beacon of `id`; UINT64_MAX if it is not in the roster.
    uint64_t beaconAgeUs(uint64_t id, uint64_t now_us) const;
    // Whether `id` beaconed as a host of the session within the last 10 s.
    bool recentHost(uint64_t id, uint64_t now_us) const;
    // No live host is heard and this machine has the highest (score, id) of the live
    // members: it will most likely claim when its window ends (a warm-up may start now).
    bool likelyWinner(uint64_t now_us) const;
    size_t livePeers(uint64_t now_us) const;
    // One last beacon as this machine leaves on purpose: role Electing, score 0, so nobody
    // follows or elects it while its peers re-elect.
    void sendLeaving(uint64_t now_us);
    std::string targetsText() const;  // "lo (127.255.255.255)"

private:
    Discovery(const DiscoveryDesc& desc, uint64_t now_us);
    void send(const net::Beacon& beacon);
    void noteHost(const net::Beacon& beacon, uint64_t now_us);

    DiscoveryDesc m_desc;
    std::unique_ptr<net::DiscoverySocket> m_socket;
    net::Election m_election;
    std::vector<net::Datagram> m_datagrams;
    struct HostSeen {
        uint64_t id = 0;
        uint64_t at_us = 0;
    };
    std::array<HostSeen, 16> m_hosts{};  // the latest hosts heard, bounded
    uint64_t m_last_error_us = 0;
};

}  // namespace lantern::session
