#include "session/Discovery.h"

#include <algorithm>
#include <cstdio>
#include <tuple>

namespace lantern::session {

namespace {

constexpr uint64_t kRecentHostUs = 10'000'000;

net::ElectionConfig electionConfig(const DiscoveryDesc& d) {
    net::ElectionConfig c;
    c.session = d.session;
    c.display_name = d.display_name;
    c.machine_id = d.machine_id;
    c.score = d.score;
    c.host_port = d.host_port;
    c.player_count = d.player_count;
    c.discovery_window_us = d.discovery_window_us;
    return c;
}

}  // namespace

Discovery::Discovery(const DiscoveryDesc& desc, uint64_t now_us)
    : m_desc(desc), m_election(electionConfig(desc), now_us) {}

Result<std::unique_ptr<Discovery>> Discovery::open(const DiscoveryDesc& desc, uint64_t now_us) {
    if (const std::string bad = net::checkElectionConfig(electionConfig(desc)); !bad.empty())
        return makeError("discovery: " + bad);
    std::unique_ptr<Discovery> d(new Discovery(desc, now_us));
    std::string error;
    d->m_socket = net::DiscoverySocket::open(desc.socket, error);
    if (!d->m_socket) return makeError(error);
    return d;
}

std::string Discovery::targetsText() const {
    std::string out;
    for (const auto& t : m_socket->targets()) {
        if (!out.empty()) out += ", ";
        out += t.interface + " (" + t.to.ipText() + ")";
    }
    return out.empty() ? "no interface" : out;
}

void Discovery::send(const net::Beacon& beacon) {
    const std::vector<uint8_t> bytes = net::encodeBeacon(beacon);
    if (bytes.empty()) return;
    std::string error;
    m_socket->send(bytes, error);
    // A send error (an interface went down) is worth a line, not a line per beacon.
    if (!error.empty() && m_socket->counters().send_failed % 20 == 1)
        std::fprintf(stderr, "lantern play: %s\n", error.c_str());
}

void Discovery::noteHost(const net::Beacon& b, uint64_t now_us) {
    if (b.role != net::BeaconRole::Host) return;
    HostSeen* slot = &m_hosts[0];
    for (HostSeen& h : m_hosts) {
        if (h.id == b.machine_id) {
            slot = &h;
            break;
        }
        if (h.at_us < slot->at_us) slot = &h;
    }
    *slot = {b.machine_id, now_us};
}

bool Discovery::poll(uint64_t now_us) {
    const uint64_t generation = m_election.decision().generation;
    m_datagrams.clear();
    m_socket->receive(m_datagrams);
    const bool deaf = now_us < m_desc.deaf_until_us && !m_desc.deaf_to.empty();
    for (const net::Datagram& d : m_datagrams) {
        if (deaf) {
            const net::DecodedBeacon b = net::decodeBeacon(d.bytes);
            if (b.ok && std::find(m_desc.deaf_to.begin(), m_desc.deaf_to.end(),
                                  b.beacon.display_name) != m_desc.deaf_to.end())
                continue;  // test hook: a network split between these names and us
        }
        const net::BeaconResult r = m_election.onBeacon(d.bytes, d.from, now_us);
        if (r.verdict == net::BeaconVerdict::Accepted ||
            r.verdict == net::BeaconVerdict::StaleClaim) {
            const net::DecodedBeacon b = net::decodeBeacon(d.bytes);
            if (b.ok) noteHost(b.beacon, now_us);
        }
        if (r.log && !r.error.empty()) std::fprintf(stderr, "lantern play: %s\n", r.error.c_str());
    }
    m_election.step(now_us);
    if (auto beacon = m_election.beaconDue(now_us)) send(*beacon);
    return m_election.decision().generation != generation;
}

uint64_t Discovery::beaconAgeUs(uint64_t id, uint64_t now_us) const {
    for (const net::RosterPeer& p : m_election.roster())
        if (p.beacon.machine_id == id)
            return now_us > p.last_heard_us ? now_us - p.last_heard_us : 0;
    return UINT64_MAX;
}

bool Discovery::recentHost(uint64_t id, uint64_t now_us) const {
    return std::any_of(m_hosts.begin(), m_hosts.end(), [&](const HostSeen& h) {
        return h.id == id && id != 0 && now_us < h.at_us + kRecentHostUs;
    });
}

bool Discovery::likelyWinner(uint64_t now_us) const {
    if (m_desc.score == 0) return false;
    for (const net::RosterPeer& p : m_election.roster()) {
        if (now_us >= p.last_heard_us + net::kPeerExpiryUs) continue;
        if (p.beacon.role == net::BeaconRole::Host) return false;
        if (std::tie(p.beacon.score, p.beacon.machine_id) >
            std::tie(m_desc.score, m_desc.machine_id))
            return false;
    }
    return true;
}

size_t Discovery::livePeers(uint64_t now_us) const {
    return size_t(std::count_if(
        m_election.roster().begin(), m_election.roster().end(),
        [&](const net::RosterPeer& p) { return now_us < p.last_heard_us + net::kPeerExpiryUs; }));
}

void Discovery::sendLeaving(uint64_t now_us) {
    (void)now_us;
    net::Beacon b = m_election.beacon();
    b.role = net::BeaconRole::Electing;
    b.score = 0;
    b.host_port = 0;
    b.following = 0;
    send(b);
}

}  // namespace lantern::session
