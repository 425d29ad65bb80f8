// PlaySession's peer role: following the elected host as a thin peer in the session's
// window, and what a lost connection means: a refusal, a host that never answered (tried
// again while it still beacons), a blip (the host still beacons: reconnect with the token)
// or a lost host (migration: re-elect from the roster).
#include <chrono>
#include <cstdio>
#include <thread>

#include "session/PlaySession.h"

namespace lantern::session {

namespace {

// A host that still beacons is there: a dropped ENet link was this peer's blip. Two
// beacon intervals: one lost beacon does not make a live host look gone.
constexpr uint64_t kStillBeaconingUs = 1'000'000;
// A host that beacons but does not answer ENet yet (building its game) gets this long.
constexpr uint64_t kConnectPatienceUs = 20'000'000;

}  // namespace

void PlaySession::followHost(const net::Decision& d, uint64_t now_us) {
    if (m_role == Role::Peer && m_peer && m_peer_host == d.host_id) return;
    closePeer();
    if (m_peer_host != d.host_id || m_connect_since_us == 0) m_connect_since_us = now_us;
    m_peer_host = d.host_id;
    m_peer_address = d.address;
    m_peer_port = d.port;
    m_role = Role::Peer;
    recordRole("peer", net::decisionReasonName(d.reason), now_us);
    connectPeer(now_us);
}

bool PlaySession::connectPeer(uint64_t now_us) {
    ThinPeerDesc pd;
    pd.host = m_peer_address;
    pd.port = m_peer_port;
    pd.name = m_desc.name;
    pd.width = m_window->width();
    pd.height = m_window->height();
    pd.headless = m_desc.headless;
    pd.bot = m_desc.bot;
    pd.bot_seed = m_desc.bot_seed;
    pd.local_players = m_desc.local_players;  // every player on this screen plays there
    pd.telemetry_dir = m_desc.telemetry_dir;
    pd.machine_id = m_machine_id;
    pd.host_score = m_score.score;
    pd.welcome_timeout_s = 3.0;
    pd.record_role = false;
    pd.pin = m_desc.pin;
    pd.session = m_desc.session;
    // This host's own token if it ever welcomed us, else the last host's: after a
    // migration the new host knows it (the standby got every seat's token).
    if (auto it = m_tokens.find(m_peer_host); it != m_tokens.end())
        pd.rejoin_token = it->second;
    else if (m_last_token)
        pd.rejoin_token = m_last_token;
    pd.handover = m_pending_handover;
    m_peer = std::make_unique<PeerSession>(
        pd, PeerContext{m_sink.get(), m_window.get(), m_input.get(), &m_memory});
    m_peer_noted = false;
    m_peer_presents = 0;
    std::string error;
    if (!m_peer->start(error)) {
        std::fprintf(stderr, "lantern play: %s\n", error.c_str());
        m_peer.reset();
        m_discovery->election().onHostUnreachable(m_peer_host, now_us);
        return false;
    }
    std::printf("lantern play: joining host %s at %s:%u%s\n", hex(m_peer_host).c_str(),
                m_peer_address.c_str(), m_peer_port,
                pd.rejoin_token ? " (with a rejoin token)" : "");
    std::fflush(stdout);
    return true;
}

void PlaySession::closePeer() {
    if (!m_peer) return;
    m_peer->finish();
    m_peer.reset();
    m_discovery->election().setHostLink(false);
}

void PlaySession::peerStep(const platform::PeerWindowEvents& ev, uint64_t now_us) {
    m_peer->step(ev);
    if (!m_peer_noted && m_peer->welcomed()) {
        m_peer_noted = true;
        m_connect_since_us = 0;
        m_last_token = m_peer->welcome().rejoin_token;
        m_tokens[m_peer_host] = *m_last_token;
        m_pending_handover.reset();
        m_discovery->election().setHostLink(true);
        std::string ids;
        for (uint32_t id : m_peer->playerIds())
            ids += (ids.empty() ? "" : ", ") + std::to_string(id);
        std::printf("lantern play: playing on host %s as player%s %s\n", hex(m_peer_host).c_str(),
                    m_peer->playerIds().size() > 1 ? "s" : "", ids.c_str());
        std::fflush(stdout);
    }
    const uint64_t presents = m_peer->presents();
    if (presents > m_peer_presents) {
        framesShown(presents - m_peer_presents, "peer", now_us);
        m_peer_presents = presents;
    }
    if (m_peer->ended()) {
        onPeerEnd(now_us);
        return;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(500));
}

void PlaySession::onPeerEnd(uint64_t now_us) {
    const PeerEnd end = m_peer->end();
    const std::string why = m_peer->endReason();
    const bool pin_refused = m_peer->refuseReason() == net::RefuseReason::AuthFailed;
    closePeer();
    net::Election& election = m_discovery->election();
    const uint64_t age = m_discovery->beaconAgeUs(m_peer_host, now_us);
    m_sink->record(now_us, "peer_end",
                   {{"end", peerEndName(end)},
                    {"reason", why},
                    {"host", hex(m_peer_host)},
                    {"beacon_age_ms", age == UINT64_MAX ? -1.0 : double(age) / 1000.0}});
    switch (end) {
        case PeerEnd::Refused:
            std::fprintf(stderr, "lantern play: host %s refused: %s\n", hex(m_peer_host).c_str(),
                         why.c_str());
            if (pin_refused) {
                // Another PIN (or none where the session has one): retrying cannot help.
                std::fprintf(stderr,
                             "lantern play: not admitted to session '%s' (PIN): leaving, exit "
                             "status 4\n",
                             m_desc.session.c_str());
                m_exit = 4;
                m_done = true;
                return;
            }
            if (why.find("full") != std::string::npos || why.find("speaks") != std::string::npos) {
                m_exit = 1;  // the session has no room for us, or speaks another protocol
                m_done = true;
                return;
            }
            election.onHostUnreachable(m_peer_host, now_us);
            break;
        case PeerEnd::NoAnswer:
            if (age < kStillBeaconingUs + 500'000 &&
                now_us < m_connect_since_us + kConnectPatienceUs) {
                connectPeer(now_us);  // it beacons: still starting; ask again
                return;
            }
            std::printf("lantern play: host %s never answered; re-electing without it\n",
                        hex(m_peer_host).c_str());
            election.onHostUnreachable(m_peer_host, now_us);
            break;
        case PeerEnd::HostTimeout:
            if (age < kStillBeaconingUs) {
                std::printf(
                    "lantern play: lost the link to host %s, which still beacons: "
                    "reconnecting\n",
                    hex(m_peer_host).c_str());
                std::fflush(stdout);
                m_connect_since_us = now_us;
                connectPeer(now_us);
                return;
            }
            if (!m_migration.active) beginMigration("enet_timeout", now_us);
            election.onHostLost(now_us);
            break;
        case PeerEnd::HostShutdown:
            if (!m_migration.active) beginMigration("host_bye", now_us);
            election.onHostLost(now_us);
            break;
        case PeerEnd::HostClosed:
        case PeerEnd::None:
            election.onHostUnreachable(m_peer_host, now_us);
            break;
    }
    m_role = Role::Electing;
    std::fflush(stdout);
}

}  // namespace lantern::session
