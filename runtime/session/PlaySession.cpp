// PlaySession: the loop, the start and the end of a `lantern play` run, what each election
// decision means for the role, and the role/migration records. See PlaySession.h.
#include "session/PlaySession.h"

#include <SDL2/SDL.h>

#include <chrono>
#include <cstdio>
#include <thread>

#include "session/ChildProcess.h"
#include "session/Security.h"

namespace lantern::session {

namespace {

constexpr uint64_t kPollGapUs = 5'000;        // discovery: 200 Hz is plenty for 2 Hz beacons
constexpr uint64_t kProgressGapUs = 250'000;  // the discovery progress line
constexpr uint64_t kWarmAfterUs = 1'000'000;  // two beacons heard before a warm-up starts
// A standby warms up once its player has seen the game for a moment: building a host (a
// device, a shader compile) on the same cores as the first frames would delay them, and
// on one machine (tests, the bench) those are the host's cores too.
constexpr uint64_t kStandbyWarmAfterFramesUs = 1'500'000;

double msBetween(uint64_t from_us, uint64_t to_us) {
    return to_us > from_us ? double(to_us - from_us) / 1000.0 : 0.0;
}

}  // namespace

PlaySession::PlaySession(const PlayDesc& desc, const std::atomic<bool>& stop)
    : m_desc(desc), m_stop(stop) {}

PlaySession::~PlaySession() {
    // The roles go before the window and the sink they borrow.
    m_peer.reset();
    m_host.reset();
    m_game.reset();
}

uint64_t PlaySession::now() const {
    return telemetry::steadyMicros();
}

std::string PlaySession::hex(uint64_t id) const {
    char buf[20];
    std::snprintf(buf, sizeof buf, "%016llx", (unsigned long long)id);
    return buf;
}

GameHostDesc PlaySession::gameDesc() const {
    GameHostDesc g = m_desc.game;
    g.local_players = 0;  // added (fresh) or adopted (restored) when this machine hosts
    g.remote_views = LANTERN_MAX_VIEWS;
    g.max_view_width = m_desc.width;
    g.max_view_height = m_desc.height;
    g.bots = m_desc.bot;
    g.bot_seed = m_desc.bot_seed;
    g.telemetry = nullptr;
    g.telemetry_dir.clear();
    g.warmup_frames = 2;
    return g;
}

bool PlaySession::start() {
    m_machine_id = randomMachineId();
    m_start_us = now();
    telemetry::SinkDesc sink;
    sink.directory = m_desc.telemetry_dir;
    sink.peer_id = m_machine_id;
    sink.role = telemetry::Role::Peer;
    auto created = telemetry::TelemetrySink::create(sink);
    if (!created) {
        std::fprintf(stderr, "lantern play: --telemetry-dir: %s\n", created.error().c_str());
        return false;
    }
    m_sink = std::move(created.value());
    platform::PeerWindowDesc wd;
    wd.title = "Lantern — " + m_desc.name + " (" + m_desc.session + ")";
    wd.width = m_desc.width;
    wd.height = m_desc.height;
    wd.headless = m_desc.headless;
    auto window = platform::PeerWindow::create(wd);
    if (!window) {
        std::fprintf(stderr, "lantern play: %s\n", window.error().c_str());
        return false;
    }
    m_window = std::move(window.value());
    m_window->setCapture(!m_desc.screenshot.empty());
    m_input = std::make_unique<platform::InputRouter>(m_desc.local_players);
    if (!m_desc.headless && !m_desc.bot) SDL_SetRelativeMouseMode(SDL_TRUE);
    HostScoreDesc sd;
    sd.content_dir = m_desc.game.content_dir;
    sd.device = m_desc.game.device;
    sd.override_score = m_desc.score_override;
    if (!m_desc.score_override) {
        std::printf("lantern play: host score: checking this machine...\n");
        std::fflush(stdout);
    }
    m_score = hostScore(sd);
    m_port = m_desc.port != 0 ? m_desc.port : pickFreeUdpPort();
    DiscoveryDesc dd;
    dd.session = m_desc.session;
    dd.display_name = m_desc.name;
    dd.machine_id = m_machine_id;
    dd.score = m_score.score;
    dd.host_port = m_port;
    dd.player_count = uint8_t(std::min<uint32_t>(m_desc.local_players, net::kMaxPlayers));
    dd.discovery_window_us = m_desc.discovery_window_us;
    dd.socket = m_desc.discovery;
    dd.deaf_to = m_desc.deaf_to;
    dd.deaf_until_us = m_start_us + uint64_t(m_desc.deaf_seconds * 1e6);
    // The window opens with the socket: measuring the host score (a device, perhaps a
    // calibration) and making the window must not use up the time to hear the others.
    auto discovery = Discovery::open(dd, now());
    if (!discovery) {
        std::fprintf(stderr, "lantern play: %s\n", discovery.error().c_str());
        return false;
    }
    m_discovery = std::move(discovery.value());
    std::printf("lantern play: %s (machine %s), session '%s', host score %u (%s: %s)\n",
                m_desc.name.c_str(), hex(m_machine_id).c_str(), m_desc.session.c_str(),
                m_score.score, m_score.source.c_str(), m_score.reason.c_str());
    std::printf("lantern play: discovering on %s, port %u, for %.1f s; telemetry: %s\n",
                m_discovery->targetsText().c_str(), m_discovery->socket().port(),
                double(m_desc.discovery_window_us) / 1e6, m_sink->path().c_str());
    std::fflush(stdout);
    m_sink->record("role", {{"to", "discovering"},
                            {"name", m_desc.name},
                            {"session", m_desc.session},
                            {"machine", hex(m_machine_id)},
                            {"score", uint64_t(m_score.score)},
                            {"score_source", m_score.source},
                            {"host_port", uint64_t(m_port)},
                            {"discovery_port", uint64_t(m_discovery->socket().port())},
                            {"window_ms", m_desc.discovery_window_us / 1000},
                            {"video", m_window->videoDriver()}});
    announceSecurity("lantern play", !m_desc.pin.empty(), m_sink.get());  // once per process
    return true;
}

void PlaySession::recordRole(const char* to, const std::string& reason, uint64_t now_us) {
    m_sink->setRole(std::string_view(to) == "host" ? telemetry::Role::Host : telemetry::Role::Peer);
    const net::Decision& d = m_discovery->decision();
    m_sink->record(now_us, "role",
                   {{"to", to},
                    {"reason", reason},
                    {"term", uint64_t(d.term)},
                    {"host", hex(std::string_view(to) == "host" ? m_machine_id : d.host_id)},
                    {"address", d.address},
                    {"port", uint64_t(std::string_view(to) == "host" ? m_port : d.port)},
                    {"name", m_desc.name},
                    {"machine", hex(m_machine_id)}});
}

void PlaySession::act(const net::Decision& d, uint64_t now_us) {
    // The election saw the host go before this peer's connection did (its beacons stopped,
    // or its last beacon said it left): that is the detection.
    // Or the new host's claim arrived first (its term outbids the old host's last beacon
    // before this peer's own timeout): moving to another host is a migration all the same,
    // and every peer records its parts.
    const bool moving = m_role == Role::Peer && d.kind == net::DecisionKind::Join &&
                        m_peer_host != 0 && d.host_id != m_peer_host;
    const bool host_gone = d.reason == net::DecisionReason::HostLost ||
                           d.reason == net::DecisionReason::HostSteppedDown || moving;
    if (host_gone && m_role == Role::Peer && !m_migration.active)
        beginMigration(net::decisionReasonName(d.reason), now_us);
    if (m_migration.active && !m_migration.elected &&
        (d.kind == net::DecisionKind::Host || d.kind == net::DecisionKind::Join)) {
        m_migration.elected = true;
        m_sink->record(
            now_us, "migration",
            {{"phase", "elect"},
             {"decision", net::decisionKindName(d.kind)},
             {"new_host", hex(d.kind == net::DecisionKind::Host ? m_machine_id : d.host_id)},
             {"reason", net::decisionReasonName(d.reason)},
             {"since_detect_ms", msBetween(m_migration.detect_us, now_us)}});
    }
    switch (d.kind) {
        case net::DecisionKind::Discover:
            return;
        case net::DecisionKind::Elect:
        case net::DecisionKind::NoHost:
            if (m_role == Role::Discovering) {
                m_role = Role::Electing;
                recordRole("electing", net::decisionReasonName(d.reason), now_us);
            }
            if (d.kind == net::DecisionKind::NoHost) {
                std::printf("lantern play: nobody heard can host (every score is 0); waiting\n");
                std::fflush(stdout);
            }
            return;
        case net::DecisionKind::Host:
            becomeHost(d, now_us);
            return;
        case net::DecisionKind::Join:
            if (m_role == Role::Host)
                stepDown(d, now_us);
            else
                followHost(d, now_us);
            return;
    }
}

void PlaySession::beginMigration(const char* how, uint64_t now_us) {
    m_migration = {};
    m_migration.active = true;
    m_migration.old_host = m_peer_host;
    m_migration.detect_us = now_us;
    m_migration.last_packet_us = m_memory.last_receive_us;
    m_migration.last_frame_us = m_memory.last_frame_us;
    m_migration.how = how;
    std::printf("lantern play: host %s lost (%s); electing a new one\n", hex(m_peer_host).c_str(),
                how);
    std::fflush(stdout);
    m_sink->record(now_us, "migration",
                   {{"phase", "detect"},
                    {"how", how},
                    {"old_host", hex(m_peer_host)},
                    {"since_last_packet_ms", msBetween(m_migration.last_packet_us, now_us)},
                    {"since_last_frame_ms", msBetween(m_migration.last_frame_us, now_us)},
                    {"standby", m_memory.standby ? 1 : 0},
                    {"snapshot", m_memory.snapshots.hasSnapshot() ? 1 : 0}});
}

void PlaySession::migrationFirstFrame(const char* role, uint64_t now_us) {
    if (!m_migration.active) return;
    m_migration.active = false;
    m_sink->record(now_us, "migration",
                   {{"phase", "first_frame"},
                    {"role", role},
                    {"since_detect_ms", msBetween(m_migration.detect_us, now_us)},
                    {"gap_ms", msBetween(m_migration.last_frame_us, now_us)},
                    {"since_last_packet_ms", msBetween(m_migration.last_packet_us, now_us)}});
    std::printf("lantern play: playing again %.0f ms after the host was lost (%s)\n",
                msBetween(m_migration.detect_us, now_us), role);
    std::fflush(stdout);
}

void PlaySession::framesShown(uint64_t count, const char* role, uint64_t now_us) {
    if (count == 0) return;
    if (m_frames_shown == 0) {
        m_sink->record(now_us, "first_frame",
                       {{"role", role}, {"since_start_ms", msBetween(m_start_us, now_us)}});
        std::printf("lantern play: first frame shown %.0f ms after the start (%s)\n",
                    msBetween(m_start_us, now_us), role);
        std::fflush(stdout);
    }
    m_frames_shown += count;
    migrationFirstFrame(role, now_us);
}

void PlaySession::maybeWarm(uint64_t now_us) {
    if (m_warm_started_us != 0 && !m_warm_noted && m_warm.ready()) {
        m_warm_noted = true;
        m_sink->record(now_us, "warm_host_ready",
                       {{"build_ms", msBetween(m_warm_started_us, now_us)}});
    }
    if (m_warm.started() || m_game || m_score.score == 0) return;
    // The standby (the host said so), or the likely winner once it has heard two beacons'
    // worth of the session: build the host now, on a helper thread.
    const bool likely = m_role == Role::Discovering && now_us >= m_start_us + kWarmAfterUs &&
                        m_discovery->likelyWinner(now_us);
    if (m_frames_shown > 0 && m_first_frame_us == 0) m_first_frame_us = now_us;
    const bool standby = m_memory.standby && m_first_frame_us != 0 &&
                         now_us >= m_first_frame_us + kStandbyWarmAfterFramesUs;
    if (!(likely || standby)) return;
    m_warm.start(gameDesc(), true);
    m_warm_started_us = now_us;
    m_sink->record(now_us, "warm_host", {{"why", likely ? "likely_winner" : "standby"}});
}

void PlaySession::idleStep(uint64_t now_us) {
    const bool discovering = m_role == Role::Discovering;
    if ((discovering || m_role == Role::Preparing) &&
        now_us - m_last_progress_us >= kProgressGapUs) {
        m_last_progress_us = now_us;
        const float f = m_discovery->election().discoveryProgress(now_us);
        char line[96];
        if (discovering) {
            std::printf("lantern play: discovering %3.0f%% (%zu heard)\n", double(f) * 100.0,
                        m_discovery->livePeers(now_us));
            std::fflush(stdout);
            std::snprintf(line, sizeof line, "DISCOVERING %s %3.0f%%", m_desc.session.c_str(),
                          double(f) * 100.0);
        } else {
            std::snprintf(line, sizeof line, "STARTING THE HOST OF %s", m_desc.session.c_str());
        }
        const std::vector<std::string> lines = {line};
        m_window->setOverlay(true);
        m_window->present(lines);
        m_window->setOverlay(false);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
}

void PlaySession::checkLimits(uint64_t now_us) {
    if (m_desc.seconds > 0 && now_us >= m_start_us + uint64_t(m_desc.seconds * 1e6)) m_done = true;
    if (m_desc.frames > 0 && m_frames_shown >= m_desc.frames) m_done = true;
}

int PlaySession::run() {
    if (!start()) return 1;
    while (!m_done && !m_stop.load()) {
        const platform::PeerWindowEvents ev = m_window->pollEvents(*m_input);
        if (ev.quit) break;
        uint64_t t = now();
        if (t - m_last_poll_us >= kPollGapUs) {
            m_last_poll_us = t;
            m_discovery->poll(t);
            const net::Decision& d = m_discovery->decision();
            if (d.generation != m_acted_generation) {
                m_acted_generation = d.generation;
                act(d, t);
            }
            maybeWarm(t);
        }
        if (m_done) break;
        t = now();
        if (m_role == Role::Preparing && (m_game || m_warm.ready()))
            finishBecomingHost(t);
        else if (m_role == Role::Host && m_host)
            hostStep(t);
        else if (m_role == Role::Peer && m_peer)
            peerStep(ev, t);
        else
            idleStep(t);
        checkLimits(now());
    }
    finish();
    return m_exit != 0 ? m_exit : (m_validation_errors ? 3 : 0);
}

void PlaySession::finish() {
    const uint64_t t = now();
    if (m_host) stopHosting(true, t);
    if (m_peer) {
        m_peer_presents = m_peer->presents();
        m_peer->finish();
    }
    if (!m_desc.screenshot.empty()) {
        Image8 out;
        out.rgba = m_window->captured(out.width, out.height);
        if (out.width == 0) {
            std::fprintf(stderr, "lantern play: --screenshot %s: nothing was shown\n",
                         m_desc.screenshot.c_str());
        } else if (auto w = writePng(m_desc.screenshot, out); !w) {
            std::fprintf(stderr, "lantern play: --screenshot: %s\n", w.error().c_str());
            if (m_exit == 0) m_exit = 1;
        } else {
            std::printf("wrote %s (%ux%u)\n", m_desc.screenshot.c_str(), out.width, out.height);
        }
    }
    const double secs = double(t - m_start_us) / 1e6;
    m_sink->record(
        t, "play_exit",
        {{"frames_shown", m_frames_shown}, {"seconds", secs}, {"score", uint64_t(m_score.score)}});
    m_sink->flush();
    std::printf("lantern play: %llu frames shown in %.1f s; telemetry: %s\n",
                (unsigned long long)m_frames_shown, secs, m_sink->path().c_str());
    std::fflush(stdout);
}

int runPlay(const PlayDesc& desc, const std::atomic<bool>& stop) {
    PlaySession session(desc, stop);
    return session.run();
}

}  // namespace lantern::session
