// PlaySession's host role: becoming host (a fresh game, or the old host's restored with
// every player adopted), a frame of the game with this machine's views drawn into the
// window and the thin peers' streamed, stepping down after a split heal, and the handover
// when the process quits on purpose.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <thread>

#include "net/Utf8.h"
#include "session/Play.h"
#include "session/PlaySession.h"

namespace lantern::session {

namespace {

net::RejoinToken randomToken() {
    static thread_local std::random_device device;
    net::RejoinToken t{};
    for (size_t i = 0; i < t.size(); i += 4) {
        const uint32_t r = device();
        for (size_t b = 0; b < 4; ++b) t[i + b] = uint8_t(r >> (8 * b));
    }
    return t;
}

std::string localName(const std::string& name, uint32_t index) {
    return index == 0 ? name : name + " " + std::to_string(index + 1);
}

}  // namespace

bool PlaySession::obtainGame() {
    if (m_game) return true;
    auto game = m_warm.take();
    if (!game) {
        std::fprintf(stderr, "lantern play: cannot host: %s\n", game.error().c_str());
        return false;
    }
    m_game = std::move(game.value());
    m_game->setTelemetry(m_sink.get());
    return true;
}

void PlaySession::freshPlayers() {
    m_game->setLocalPlayers({});
    // A host built earlier (this machine hosted before) may still hold that game's players.
    const std::vector<game::PlayerId> old = m_game->remotePlayerIds();
    for (game::PlayerId id : old) m_game->removeRemotePlayer(id);
    for (uint32_t i = 0; i < m_desc.local_players; ++i)
        m_game->addLocalPlayer(localName(m_desc.name, i));
}

// The old host's game goes on here: same players, ids, scores and tick. This machine's
// own players (the Roster's entries with its machine id) become local; every other player
// gets a parked seat with the token the old host gave this standby (or none it knows).
void PlaySession::restoreGame(uint64_t now_us, std::vector<AdoptedSeat>& adopted) {
    const auto t0 = std::chrono::steady_clock::now();
    const std::vector<uint8_t>& bytes = m_memory.snapshots.latest();
    if (game::Status s = m_game->restoreSnapshot(bytes); !s) {
        std::fprintf(stderr,
                     "lantern play: the last snapshot cannot be restored (%s); a new game\n",
                     s.error.c_str());
        freshPlayers();
        return;
    }
    std::vector<game::PlayerId> own;
    for (const auto& e : m_memory.playersOf(m_machine_id))
        if (m_game->simulation().findPlayer(e.player_id)) own.push_back(e.player_id);
    m_game->setLocalPlayers(own);
    for (uint32_t i = uint32_t(own.size()); i < m_desc.local_players; ++i)
        m_game->addLocalPlayer(localName(m_desc.name, i));
    size_t with_token = 0;
    for (game::PlayerId id : m_game->remotePlayerIds()) {
        AdoptedSeat a;
        a.player = id;
        const game::Player* p = m_game->simulation().findPlayer(id);
        a.name = p ? net::truncateUtf8(p->name, net::kMaxNameBytes) : std::string("player");
        a.token = randomToken();  // nobody's: this player's machine did not give us one
        for (const auto& t : m_memory.seat_tokens)
            if (t.player_id == id) a.token = t.token, ++with_token;
        for (const auto& e : m_memory.roster.players)
            if (e.player_id == id) a.machine_id = e.machine_id;
        adopted.push_back(std::move(a));
    }
    const double restore_ms =
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    m_sink->record(now_us, "migration",
                   {{"phase", "restore"},
                    {"tick", uint64_t(m_memory.snapshots.latestId())},
                    {"players", uint64_t(m_game->simulation().state().players.size())},
                    {"local", uint64_t(m_game->localPlayerIds().size())},
                    {"adopted", uint64_t(adopted.size())},
                    {"with_token", uint64_t(with_token)},
                    {"restore_ms", restore_ms},
                    {"since_detect_ms", m_migration.active && now_us > m_migration.detect_us
                                            ? double(now_us - m_migration.detect_us) / 1000.0
                                            : 0.0}});
}

// Elected: the game is built (or taken from the warm host) without stopping the loop, so
// beacons keep saying this machine hosts while lavapipe compiles; then the session starts.
void PlaySession::becomeHost(const net::Decision& d, uint64_t now_us) {
    if (m_role == Role::Host) return;
    const bool was_peer = m_role == Role::Peer || m_migration.active;
    m_restore_pending = was_peer && m_memory.snapshots.hasSnapshot() && m_memory.has_roster;
    closePeer();
    m_host_decision = d;
    m_role = Role::Preparing;
    if (!m_game && !m_warm.started()) {
        std::printf("lantern play: building the host (scene, device, pipelines)...\n");
        std::fflush(stdout);
        m_warm.start(gameDesc(), true);
        m_warm_started_us = now_us;
    }
}

void PlaySession::finishBecomingHost(uint64_t now_us) {
    const net::Decision& d = m_host_decision;
    if (!obtainGame()) {
        m_exit = 1;
        m_done = true;
        return;
    }
    std::vector<AdoptedSeat> adopted;
    if (m_restore_pending)
        restoreGame(now_us, adopted);
    else
        freshPlayers();
    HostSessionDesc hd;
    hd.port = m_port;
    hd.max_peers = LANTERN_MAX_VIEWS - m_game->localPlayers();
    hd.machine_id = m_machine_id;
    hd.accept_handover = [this](uint64_t machine) {
        return m_discovery->recentHost(machine, now());
    };
    hd.role_reason = net::decisionReasonName(d.reason);
    hd.term = d.term;
    hd.record_role = false;
    hd.forced_tier = m_desc.forced_tier;
    hd.calibration = m_warm.calibration();  // read or measured while the host was built
    hd.pin = m_desc.pin;
    hd.session = m_desc.session;
    hd.announce_security = false;  // said once at start
    auto host = HostSession::create(*m_game, hd);
    if (!host) {
        std::fprintf(stderr, "lantern play: cannot host: %s\n", host.error().c_str());
        m_exit = 1;
        m_done = true;
        return;
    }
    m_host = std::move(host.value());
    if (!adopted.empty()) m_host->adoptSeats(adopted, now());
    m_role = Role::Host;
    m_next_frame_us = m_last_frame_us = now();
    recordRole("host", net::decisionReasonName(d.reason), now_us);
    if (d.alone)
        std::printf("lantern play: found nobody in session '%s': hosting alone\n",
                    m_desc.session.c_str());
    std::printf("lantern play: hosting session '%s' on port %u (term %u, %s%s)\n",
                m_desc.session.c_str(), m_host->port(), d.term, net::decisionReasonName(d.reason),
                m_restore_pending ? ", the last host's game restored" : "");
    std::fflush(stdout);
    // The survivors (and the telemetry) see the restored scores at once.
    if (m_restore_pending) m_host->sendMigrationState(now());
}

void PlaySession::onHostFrame(const render::CompletedFrame& f) {
    if (m_host) m_host->onFrameComplete(f);
    const FrameViews* views = m_game->viewsOf(f.frame);
    if (views == nullptr || views->local_views == 0) return;
    const uint32_t w = m_window->width(), h = m_window->height();
    const auto rects = splitLayout(views->local_views, w, h);
    m_composed = composeViews(f, rects, w, h);
    if (auto u = m_window->upload(m_composed.rgba.data(), w, h, size_t(w) * 4); !u) {
        std::fprintf(stderr, "lantern play: %s\n", u.error().c_str());
        return;
    }
    m_window->present({});
    framesShown(1, "host", now());
}

void PlaySession::hostStep(uint64_t now_us) {
    m_host->pump(now_us);
    const auto done = [this](const render::CompletedFrame& f) { onHostFrame(f); };
    if (now_us < m_next_frame_us) {
        m_game->session().renderer().pollCompleted(done);
        std::this_thread::sleep_for(std::chrono::microseconds(500));
        return;
    }
    const double dt = std::min(0.25, double(now_us - m_last_frame_us) / 1e6);
    m_last_frame_us = now_us;
    m_next_frame_us = now_us + 1'000'000 / std::max(1u, m_desc.fps);
    if (!m_desc.bot) {
        m_input->update(float(dt));
        for (uint32_t p = 0; p < m_game->localPlayers(); ++p)
            m_game->submitInput(p, toPlayerInput(m_input->take(p)));
    }
    // The device's previous frame first, then the peers' input that came in meanwhile, so
    // it makes this frame rather than the next (one frame in flight on a CPU device).
    m_game->prepareFrame(done);
    m_host->pump(now());
    const auto rects = splitLayout(m_game->localPlayers(), m_window->width(), m_window->height());
    m_game->frame(dt, rects, m_host->remoteViews(), nullptr, done);
}

net::Handover PlaySession::handoverOf() const {
    net::Handover h;
    const game::Simulation& sim = m_game->simulation();
    const auto& local = m_game->localPlayerIds();
    for (size_t i = 0; i < local.size() && h.players.size() < net::kMaxPlayers; ++i) {
        const game::Player* p = sim.findPlayer(local[i]);
        if (!p) continue;
        h.players.push_back({m_machine_id, uint8_t(i),
                             net::truncateUtf8(p->name, net::kMaxNameBytes), int32_t(p->score),
                             randomToken()});
    }
    std::map<uint64_t, uint8_t> nth;  // a split-screen peer's players: its local indices
    for (const net::RosterEntry& e : m_host->roster().players) {  // in player-id order
        if (e.machine_id == m_machine_id || h.players.size() >= net::kMaxPlayers) continue;
        net::HandoverEntry entry{e.machine_id, nth[e.machine_id]++, e.name, e.score, {}};
        for (const net::Seat& s : m_host->seats())
            if (s.player_id == e.player_id) entry.token = s.token;
        h.players.push_back(std::move(entry));
    }
    return h;
}

// Our game's players move to the winner (PROTOCOL.md "Migration", split heal); the device
// and scene stay built for the next time this machine hosts.
void PlaySession::stepDown(const net::Decision& d, uint64_t now_us) {
    std::printf("lantern play: another host of '%s' is stronger (split heal): moving over\n",
                m_desc.session.c_str());
    std::fflush(stdout);
    m_pending_handover = handoverOf();
    if (!m_pending_handover->players.empty()) {
        const auto& mine = m_pending_handover->players.front();
        if (mine.machine_id == m_machine_id) m_last_token = mine.token;
    } else {
        m_pending_handover.reset();
    }
    stopHosting(false, now_us);
    followHost(d, now_us);
}

void PlaySession::stopHosting(bool hand_over, uint64_t now_us) {
    if (!m_host) return;
    if (hand_over) {
        // A quit on purpose: the peers get the latest game and re-elect at once (PROTOCOL.md
        // "Migration"), instead of waiting out a timeout.
        m_host->sendMigrationState(now_us);
        m_discovery->sendLeaving(now_us);
    }
    m_game->finish([this](const render::CompletedFrame& f) {
        if (m_host) m_host->onFrameComplete(f);
    });
    m_validation_errors =
        m_validation_errors || m_game->session().device().validationErrorCount() > 0;
    m_host.reset();  // Bye(HostShutdown) to every peer
    m_warm.keep(std::move(m_game));
    m_role = Role::Electing;
}

}  // namespace lantern::session
