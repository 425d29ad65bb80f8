// ConnectionGuard.cpp: see ConnectionGuard.h for the rules and the contract.
#include "net/ConnectionGuard.h"

#include <algorithm>
#include <map>

namespace lantern::net {

namespace {

std::string ipOf(std::string_view address) {
    const size_t colon = address.rfind(':');
    return std::string(colon == std::string_view::npos ? address : address.substr(0, colon));
}

}  // namespace

ConnectionGuard::Entry* ConnectionGuard::find(PeerId peer) {
    for (Entry& e : m_entries)
        if (e.peer == peer) return &e;
    return nullptr;
}

const ConnectionGuard::Entry* ConnectionGuard::find(PeerId peer) const {
    return const_cast<ConnectionGuard*>(this)->find(peer);
}

void ConnectionGuard::connected(PeerId peer, std::string_view address, uint64_t now_us) {
    if (find(peer) != nullptr) return;  // peer ids are never reused
    Entry e;
    e.peer = peer;
    e.ip = ipOf(address);
    e.connected_us = now_us;
    m_entries.push_back(std::move(e));
}

void ConnectionGuard::admitted(PeerId peer) {
    if (Entry* e = find(peer)) e->admitted = true;
}

void ConnectionGuard::closing(PeerId peer) {
    if (Entry* e = find(peer)) e->closing = true;
}

bool ConnectionGuard::isClosing(PeerId peer) const {
    const Entry* e = find(peer);
    return e != nullptr && e->closing;
}

void ConnectionGuard::closed(PeerId peer) {
    std::erase_if(m_entries, [&](const Entry& e) { return e.peer == peer; });
}

std::optional<Kick> ConnectionGuard::malformed(PeerId peer, uint64_t now_us) {
    Entry* e = find(peer);
    if (e == nullptr || e->closing) return std::nullopt;
    if (e->malformed == 0 || now_us - e->malformed_window_us >= 1'000'000) {
        e->malformed_window_us = now_us;
        e->malformed = 0;
    }
    if (++e->malformed <= m_limits.max_malformed_per_second) return std::nullopt;
    e->closing = true;
    return Kick{peer, std::to_string(e->malformed) + " malformed packets within 1 s (limit " +
                          std::to_string(m_limits.max_malformed_per_second) + "/s)"};
}

std::vector<Kick> ConnectionGuard::sweep(uint64_t now_us) {
    std::vector<Kick> kicks;
    std::map<std::string, size_t> silent;  // per ip: silent connections kept so far
    for (Entry& e : m_entries) {
        if (e.admitted || e.closing) continue;
        const uint64_t age = now_us >= e.connected_us ? now_us - e.connected_us : 0;
        if (age >= m_limits.handshake_deadline_us) {
            e.closing = true;
            kicks.push_back({e.peer, "no Hello within " +
                                         std::to_string(m_limits.handshake_deadline_us / 1000) +
                                         " ms of connecting"});
            continue;
        }
        if (age < m_limits.unadmitted_grace_us || m_limits.max_unadmitted_per_address == 0)
            continue;
        // Connect order: the oldest silent connections keep their place.
        if (++silent[e.ip] > m_limits.max_unadmitted_per_address) {
            e.closing = true;
            kicks.push_back({e.peer, "more than " +
                                         std::to_string(m_limits.max_unadmitted_per_address) +
                                         " connections from " + e.ip + " without a Hello"});
        }
    }
    return kicks;
}

size_t ConnectionGuard::unadmitted() const {
    return size_t(std::count_if(m_entries.begin(), m_entries.end(),
                                [](const Entry& e) { return !e.admitted && !e.closing; }));
}

}  // namespace lantern::net
