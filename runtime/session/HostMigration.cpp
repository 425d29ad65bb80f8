// HostSession's part in host migration (net/PROTOCOL.md, "Migration"): the Roster and the
// snapshot every 500 ms, the standby and its seat tokens, the seats of a restored game,
// and a Handover from a host that stepped down. Main thread.
#include <algorithm>
#include <cstdio>
#include <random>
#include <tuple>

#include "net/SnapshotChunks.h"
#include "net/Utf8.h"
#include "session/HostLink.h"
#include "session/Migration.h"

namespace lantern::session {

net::Roster HostSession::roster() const {
    net::Roster r;
    const game::Simulation& sim = m_game.simulation();
    r.tick = uint32_t(sim.tickCount());
    r.host_machine_id = m_desc.machine_id;
    const auto& local = m_game.localPlayerIds();
    for (size_t i = 0; i < local.size() && r.players.size() < net::kMaxPlayers; ++i) {
        const game::Player* p = sim.findPlayer(local[i]);
        if (!p) continue;
        r.players.push_back({p->id, net::truncateUtf8(p->name, net::kMaxNameBytes),
                             int32_t(p->score), net::PlayerState::Playing, m_desc.machine_id,
                             uint8_t(i)});
    }
    for (const net::Seat& s : m_seats.seats()) {
        if (r.players.size() >= net::kMaxPlayers) break;
        const game::Player* p = sim.findPlayer(s.player_id);
        // A seat whose machine never said its id (adopted, not back yet) names the host's
        // machine 0 on the wire as "unknown": the Roster needs a non-zero id, so use 1.
        r.players.push_back({s.player_id, s.name, p ? int32_t(p->score) : 0, s.state,
                             s.machine_id != 0 ? s.machine_id : 1, s.view});
    }
    std::sort(r.players.begin(), r.players.end(),
              [](const auto& a, const auto& b) { return a.player_id < b.player_id; });
    return r;
}

void HostSession::recordRoster(const net::Roster& r, const char* kind) {
    session::recordRoster(m_telemetry, kind, r);
}

void HostSession::chooseStandby() {
    // The peer the election picks after a host loss (rule 3: every follower is a
    // candidate, highest (score, id) first), so the warm one is the one that takes over.
    const Link* best = nullptr;
    for (const auto& l : m_links) {
        if (!l->welcomed || l->host_score == 0 || m_seats.seatOf(l->peer) == nullptr) continue;
        if (!best ||
            std::tie(l->host_score, l->machine_id) > std::tie(best->host_score, best->machine_id))
            best = l.get();
    }
    const net::PeerId next = best ? best->peer : 0;
    if (next == m_standby_peer) return;
    if (m_standby_peer != 0 && linkOf(m_standby_peer) != nullptr)
        send(m_standby_peer, net::Channel::Control, net::SeatTokens{false, {}});
    m_standby_peer = next;
    m_standby_machine = best ? best->machine_id : 0;
    m_last_roster_us = 0;  // its tokens go out with the next periodic round
    if (m_telemetry)
        m_telemetry->record("standby", {{"conn", uint64_t(next)},
                                        {"machine", uint64_t(m_standby_machine & 0xFFFFFFFFu)},
                                        {"score", uint64_t(best ? best->host_score : 0)}});
}

void HostSession::sendMigrationState(uint64_t now_us) {
    m_last_roster_us = now_us;
    const net::Roster r = roster();
    recordRoster(r, "roster");  // also with nobody to send it to: the scores of that tick
    bool any = false;
    for (const auto& l : m_links) any = any || l->welcomed;
    if (!any) return;
    const std::vector<uint8_t> snapshot = m_game.simulation().saveSnapshot();
    const auto chunks = net::chunkSnapshot(r.tick, snapshot);
    if (chunks.empty())
        drop("send", "snapshot_too_large", 0, 0);  // the game outgrew what migration carries
    net::SeatTokens tokens{true, {}};
    for (const net::Seat& s : m_seats.seats())
        if (tokens.seats.size() < net::kMaxPlayers) tokens.seats.push_back({s.player_id, s.token});
    for (const auto& l : m_links) {
        if (!l->welcomed) continue;
        send(l->peer, net::Channel::Control, r);
        for (const auto& c : chunks) send(l->peer, net::Channel::Control, c);
        if (l->peer == m_standby_peer) send(l->peer, net::Channel::Control, tokens);
    }
}

void HostSession::adoptSeats(std::span<const AdoptedSeat> seats, uint64_t now_us) {
    for (const AdoptedSeat& a : seats) {
        if (!m_seats.addParked(a.player, a.name, a.token, a.machine_id, now_us)) {
            // No seat left: the player cannot come back, so it leaves the game now.
            m_game.removeRemotePlayer(a.player);
            continue;
        }
        if (m_telemetry)
            m_telemetry->record("player_adopted",
                                {{"player", uint64_t(a.player)},
                                 {"name", a.name},
                                 {"machine", uint64_t(a.machine_id & 0xFFFFFFFFu)}});
    }
    m_views_dirty = true;
}

// Split heal (PROTOCOL.md, "Migration"): the host that stepped down lists who played on it.
void HostSession::applyHandover(Link& link, const net::Handover& h, uint64_t now_us) {
    const bool trusted = m_desc.accept_handover && m_desc.accept_handover(link.machine_id);
    if (!trusted || link.handover_done) {
        drop("receive", trusted ? "second_handover" : "handover_not_from_a_host", link.peer, 0);
        std::fprintf(
            stderr, "lantern host: ignored a Handover from peer %u (%s): %s\n", link.peer,
            link.address.c_str(),
            trusted ? "it already sent one" : "it did not beacon as a host of the session");
        return;
    }
    link.handover_done = true;
    game::Simulation& sim = m_game.simulation();
    size_t moved = 0;
    for (const net::HandoverEntry& e : h.players) {
        // This host's own players were in the other game only as parked guests (after a
        // stall, say): they play here, their score here is theirs.
        if (e.machine_id == m_desc.machine_id) continue;
        if (e.machine_id == link.machine_id) {
            // The sender's own players: its local player i is this connection's player i
            // (it joined with as many local players as it had).
            if (e.local_index < link.players.size())
                moved += sim.setScore(link.players[e.local_index], uint32_t(std::max(0, e.score)))
                             ? 1
                             : 0;
            continue;
        }
        if (net::Seat* s = m_seats.seatOfMachine(e.machine_id, e.local_index)) {
            sim.setScore(s->player_id, uint32_t(std::max(0, e.score)));
            // A parked seat takes the token its machine will come back with; a playing one
            // keeps the token it was welcomed with (that is the one its peer holds now).
            if (s->state == net::PlayerState::Parked) s->token = e.token;
            ++moved;
            continue;
        }
        const game::PlayerId p = m_game.addRemotePlayer(e.name.empty() ? "player" : e.name);
        if (p == game::kNoPlayer) continue;
        sim.setScore(p, uint32_t(std::max(0, e.score)));
        if (!m_seats.addParked(p, e.name, e.token, e.machine_id, now_us)) {
            m_game.removeRemotePlayer(p);
            continue;
        }
        ++moved;
    }
    std::printf("lantern host: %s handed over %zu player(s) from its game\n", link.address.c_str(),
                moved);
    std::fflush(stdout);
    if (m_telemetry)
        m_telemetry->record("handover", {{"conn", uint64_t(link.peer)},
                                         {"entries", uint64_t(h.players.size())},
                                         {"moved", uint64_t(moved)}});
    m_views_dirty = true;
    m_last_roster_us = 0;
}

}  // namespace lantern::session
