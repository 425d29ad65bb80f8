// A tiny deterministic simulator for election tests: several Election objects on one fake
// clock, each broadcasting its beacons (encoded bytes, decoded on receipt) to the others
// with seeded loss and delay. Peers can start late, crash, sit in partitions that heal,
// and see an ENet-like timeout of their host. Nothing here touches a socket or a clock.
#pragma once

#include <cstdint>
#include <optional>
#include <queue>
#include <random>
#include <string>
#include <vector>

#include "net/Election.h"

namespace lantern::net::test {

struct SimPeer {
    ElectionConfig config;
    uint64_t start_us = 0;
    uint32_t group = 0;  // beacons cross groups only once the sim is healed
    // ENet timeout of the followed host after it died (0: no ENet link, beacon expiry
    // notices); while set, the peer tells its Election that the link is up.
    uint64_t enet_timeout_us = 0;
    std::optional<Election> election;
    bool alive = true;
    uint64_t died_us = 0;
    uint64_t stalled_from_us = 0, stalled_until_us = 0;  // SIGSTOP: no steps, hears nothing
    uint64_t following_since_us = 0;
    uint64_t last_generation = 0;
    uint32_t decision_changes = 0;
};

class ElectionSim {
public:
    explicit ElectionSim(uint64_t seed, double loss = 0.0) : m_rng(seed), m_loss(loss) {}

    uint64_t max_delay_us = 20'000;  // each delivery: uniform in [200 us, this]
    uint64_t tick_us = 10'000;       // every peer steps this often
    bool healed = false;

    size_t add(uint32_t score, uint64_t id, uint64_t start_us = 0, uint32_t group = 0) {
        SimPeer p;
        p.config.session = "sim";
        p.config.display_name = "peer" + std::to_string(m_peers.size());
        p.config.machine_id = id;
        p.config.score = score;
        p.config.host_port = uint16_t(47400 + m_peers.size());
        p.start_us = start_us;
        p.group = group;
        m_peers.push_back(std::move(p));
        return m_peers.size() - 1;
    }

    SimPeer& peer(size_t i) { return m_peers[i]; }
    Election& at(size_t i) { return *m_peers[i].election; }
    size_t size() const { return m_peers.size(); }
    uint64_t now() const { return m_now; }
    static Ipv4Endpoint address(size_t i) { return {0x0A000001u + uint32_t(i), kDiscoveryPort}; }

    void kill(size_t i) {
        m_peers[i].alive = false;
        m_peers[i].died_us = m_now;
    }

    void stall(size_t i, uint64_t for_us) {
        m_peers[i].stalled_from_us = m_now;
        m_peers[i].stalled_until_us = m_now + for_us;
    }

    void runUntil(uint64_t end_us) {
        while (m_now < end_us) {
            m_now += tick_us;
            deliver();
            for (size_t i = 0; i < m_peers.size(); ++i) tick(i);
        }
    }

    std::optional<size_t> indexOf(uint64_t id) const {
        for (size_t i = 0; i < m_peers.size(); ++i)
            if (m_peers[i].config.machine_id == id) return i;
        return std::nullopt;
    }

    // The one live host that every other live peer follows, if the session has converged.
    std::optional<size_t> soleHost() const {
        std::optional<size_t> host;
        for (size_t i = 0; i < m_peers.size(); ++i) {
            const SimPeer& p = m_peers[i];
            if (!p.alive || !p.election || p.election->phase() != ElectionPhase::Hosting) continue;
            if (host) return std::nullopt;
            host = i;
        }
        if (!host) return std::nullopt;
        const uint64_t id = m_peers[*host].config.machine_id;
        for (size_t i = 0; i < m_peers.size(); ++i) {
            const SimPeer& p = m_peers[i];
            if (i == *host || !p.alive) continue;
            if (!p.election) return std::nullopt;
            const Decision& d = p.election->decision();
            if (d.kind != DecisionKind::Join || d.host_id != id) return std::nullopt;
        }
        return host;
    }

private:
    struct Flight {
        uint64_t at_us;
        uint64_t order;  // ties deliver in send order: the run is reproducible
        size_t from, to;
        std::vector<uint8_t> bytes;
        bool operator>(const Flight& o) const {
            return at_us != o.at_us ? at_us > o.at_us : order > o.order;
        }
    };

    bool stalled(const SimPeer& p) const { return m_now < p.stalled_until_us; }

    bool linked(size_t a, size_t b) const { return healed || m_peers[a].group == m_peers[b].group; }

    void tick(size_t i) {
        SimPeer& p = m_peers[i];
        if (!p.alive || stalled(p)) return;
        if (!p.election) {
            if (m_now < p.start_us) return;
            p.election.emplace(p.config, m_now);
        }
        Election& e = *p.election;
        e.step(m_now);
        enetTimeout(p);
        if (e.decision().generation != p.last_generation) {
            p.last_generation = e.decision().generation;
            ++p.decision_changes;
            if (e.decision().kind == DecisionKind::Join) p.following_since_us = m_now;
        }
        if (std::optional<Beacon> b = e.beaconDue(m_now)) broadcast(i, encodeBeacon(*b));
    }

    // What the runtime does on an ENet timeout: a followed host that died is reported lost.
    void enetTimeout(SimPeer& p) {
        Election& e = *p.election;
        if (p.enet_timeout_us == 0 || e.phase() != ElectionPhase::Following) return;
        e.setHostLink(true);  // connected at once: the sim has no ENet handshake
        std::optional<size_t> host = indexOf(e.decision().host_id);
        if (!host) return;
        const SimPeer& h = m_peers[*host];
        if (h.alive && !stalled(h)) return;
        const uint64_t silent_since = h.alive ? h.stalled_from_us : h.died_us;
        const uint64_t since = std::max(silent_since, p.following_since_us);
        if (m_now >= since + p.enet_timeout_us) e.onHostLost(m_now);
    }

    void broadcast(size_t from, const std::vector<uint8_t>& bytes) {
        std::uniform_real_distribution<double> coin(0.0, 1.0);
        std::uniform_int_distribution<uint64_t> delay(200, max_delay_us);
        for (size_t to = 0; to < m_peers.size(); ++to) {
            // The sender hears its own broadcast too, as on a real socket.
            if (to != from && (!linked(from, to) || coin(m_rng) < m_loss)) continue;
            m_flights.push({m_now + delay(m_rng), m_order++, from, to, bytes});
        }
    }

    void deliver() {
        while (!m_flights.empty() && m_flights.top().at_us <= m_now) {
            const Flight f = m_flights.top();
            m_flights.pop();
            SimPeer& p = m_peers[f.to];
            if (!p.alive || stalled(p) || !p.election) continue;
            p.election->onBeacon(f.bytes, address(f.from), m_now);
        }
    }

    std::vector<SimPeer> m_peers;
    std::priority_queue<Flight, std::vector<Flight>, std::greater<Flight>> m_flights;
    std::mt19937_64 m_rng;
    double m_loss;
    uint64_t m_now = 0;
    uint64_t m_order = 0;
};

}  // namespace lantern::net::test
