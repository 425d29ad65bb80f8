// PeerSession: the loop, input, the periodic figures and the end of a thin peer's run.
#include <SDL2/SDL.h>

#include <cmath>
#include <cstdio>
#include <random>

#include "game/BotInput.h"
#include "session/InputWire.h"
#include "session/PeerSession.h"
#include "session/Play.h"
#include "telemetry/Report.h"

namespace lantern::session {

namespace {

constexpr uint64_t kInputPeriodUs = 16'667;  // 60 Hz, DESIGN §4
constexpr uint64_t kMinInputGapUs = 4'000;   // on change, at most 250 Hz
constexpr float kQuarterTurn = 1.5707964f;

uint32_t p(std::vector<double> v, double pct) {
    return uint32_t(std::min(telemetry::percentile(std::move(v), pct), 4.0e9));
}

}  // namespace

std::string tokenToHex(const net::RejoinToken& token) {
    static const char* kHex = "0123456789abcdef";
    std::string s;
    for (uint8_t b : token) {
        s += kHex[b >> 4];
        s += kHex[b & 15];
    }
    return s;
}

std::optional<net::RejoinToken> tokenFromHex(const std::string& hex) {
    if (hex.size() != 32) return std::nullopt;
    net::RejoinToken t{};
    for (size_t i = 0; i < t.size(); ++i) {
        unsigned v = 0;
        if (std::sscanf(hex.substr(i * 2, 2).c_str(), "%2x", &v) != 1) return std::nullopt;
        t[i] = uint8_t(v);
    }
    return t;
}

net::InputSample PeerSession::nextSample(uint8_t local) {
    net::InputSample s;
    Local& l = m_locals[local];
    if (m_desc.turn_at >= 0.0) {
        // Test script: stand still, then one quarter turn right, logged with its sequence.
        const double since = double(now() - m_welcome_us) / 1e6;
        if (!l.turned && m_welcomed && since >= m_desc.turn_at) {
            l.turned = true;
            s.look_x = kQuarterTurn;
            m_telemetry->record("input_turn", {{"seq", uint64_t(l.sequence + 1)},
                                               {"local", uint64_t(local)},
                                               {"look_x", double(s.look_x)}});
        }
        return s;
    }
    if (m_desc.bot) {
        // Each local player's bot has its own seed, so they wander apart.
        if (!l.bot) l.bot = std::make_unique<game::BotInput>(m_desc.bot_seed + local);
        return toWireSample(l.bot->next());
    }
    // Devices split like local split-screen (platform/InputRouter): player i's.
    return toWireSample(toPlayerInput(m_input->take(local)));
}

// Every local player's input goes at once, one Input each, with its own sequence: the
// host applies it to that player of this connection (Input.local_index).
void PeerSession::sendInput(bool changed) {
    const uint64_t t = now();
    const uint64_t gap = t - m_last_input_us;
    if (!m_welcomed || !(gap >= kInputPeriodUs || (changed && gap >= kMinInputGapUs))) return;
    m_last_input_us = t;
    for (size_t local = 0; local < m_locals.size(); ++local) {
        if (m_views[local].player == 0) continue;  // the host did not seat this one
        Local& l = m_locals[local];
        const net::InputSample sample = nextSample(uint8_t(local));
        ++l.sequence;
        for (size_t i = l.recent.size() - 1; i > 0; --i) l.recent[i] = l.recent[i - 1];
        l.recent[0] = sample;
        l.sent_us[l.sequence % l.sent_us.size()] = t;
        net::Input in;
        in.local_index = uint8_t(local);
        in.sequence = l.sequence;
        in.peer_time_us = t;
        in.count = uint8_t(std::min<uint32_t>(l.sequence, net::kMaxInputsPerMessage));
        in.samples = l.recent;
        send(net::Channel::Input, in);
    }
}

void PeerSession::periodic() {
    const uint64_t t = now();
    if (m_connected && t - m_last_ping_us >= 250'000) {
        m_last_ping_us = t;
        send(net::Channel::Telemetry, m_pings.issue(t));
    }
    m_drop_log->tick(t);
    if (m_welcomed && t - m_last_summary_us >= 500'000) sendSummary();
}

void PeerSession::sendSummary() {
    const uint64_t t = now();
    PeerWindowStats& w = m_window_stats;
    net::TelemetrySummary s;
    s.window_us =
        uint32_t(std::min<uint64_t>(t - (w.start_us ? w.start_us : m_welcome_us), UINT32_MAX));
    s.frames_complete = w.frames_complete;
    s.frames_partial = w.frames_partial;
    s.frames_dropped = w.frames_dropped;
    s.slices_received = w.slices_received + std::min(w.late, w.slices_lost);
    s.slices_lost = w.slices_lost - std::min(w.late, w.slices_lost);
    s.decode_p50_us = p(w.decode_us, 50);
    s.decode_p95_us = std::max(s.decode_p50_us, p(w.decode_us, 95));
    s.input_to_photon_p50_us = p(w.input_to_photon_us, 50);
    s.input_to_photon_p95_us = std::max(s.input_to_photon_p50_us, p(w.input_to_photon_us, 95));
    s.frame_age_p50_us = p(w.age_us, 50);
    s.frame_age_p95_us = std::max(s.frame_age_p50_us, p(w.age_us, 95));
    const auto best = m_clock.best();
    s.rtt_p50_us = s.rtt_p95_us = best ? uint32_t(std::min<int64_t>(best->rtt_us, UINT32_MAX)) : 0;
    send(net::Channel::Telemetry, s);
    m_telemetry->record("net",
                        {{"rtt_ms", best ? double(best->rtt_us) / 1000.0 : -1.0},
                         {"offset_us", double(hostOffset())},
                         {"clock_samples", uint64_t(m_clock.sampleCount())},
                         {"kbps_in", double(w.bytes) * 8.0 / (double(s.window_us) / 1e6) / 1000.0},
                         {"frames_complete", uint64_t(w.frames_complete)},
                         {"frames_partial", uint64_t(w.frames_partial)},
                         {"frames_dropped", uint64_t(w.frames_dropped)},
                         {"slices_lost", uint64_t(w.slices_lost)},
                         {"decode_queue_drops", decodeQueueDrops()}});
    m_last_stats = std::move(m_window_stats);
    m_window_stats = PeerWindowStats{};
    m_window_stats.start_us = t;
    m_last_summary_us = t;
}

std::vector<std::string> PeerSession::overlayLines() const {
    const PeerWindowStats& w = m_last_stats;
    const double secs = std::max(1e-3, double(m_last_summary_us - w.start_us) / 1e6);
    char buf[4][96];
    std::snprintf(buf[0], sizeof buf[0], "FPS %.1f  IN->PHOTON %.0f/%.0f MS",
                  double(w.presents) / secs,
                  telemetry::percentile(w.input_to_photon_us, 50) / 1000.0,
                  telemetry::percentile(w.input_to_photon_us, 95) / 1000.0);
    std::snprintf(buf[1], sizeof buf[1], "STREAM %.0f/%.0f MS  DECODE %.1f MS  RTT %.1f MS",
                  telemetry::percentile(w.age_us, 50) / 1000.0,
                  telemetry::percentile(w.age_us, 95) / 1000.0,
                  telemetry::percentile(w.decode_us, 50) / 1000.0,
                  m_clock.best() ? double(m_clock.best()->rtt_us) / 1000.0 : 0.0);
    std::snprintf(buf[2], sizeof buf[2], "Q%u %ux%u%s  %.0f KBIT/S", unsigned(m_views[0].quality),
                  m_views[0].assembler.width(), m_views[0].assembler.height(),
                  m_views.size() > 1 ? (" X" + std::to_string(m_views.size())).c_str() : "",
                  double(w.bytes) * 8.0 / secs / 1000.0);
    std::snprintf(buf[3], sizeof buf[3], "DROPS: PARTIAL %u LOST %u SKIPPED %u CORRUPT %llu",
                  w.frames_partial, w.slices_lost, w.frames_dropped,
                  (unsigned long long)m_totals.corrupt);
    return {buf[0], buf[1], buf[2], buf[3]};
}

void PeerSession::step(const platform::PeerWindowEvents& ev) {
    if (m_done) return;
    if (ev.resized && m_welcomed) {
        const Size view = viewSize(ev.width, ev.height);  // each view's rectangle
        send(net::Channel::Control,
             net::Resize{uint16_t(view.width), uint16_t(view.height),
                         std::clamp(float(view.width) / float(view.height), 0.2f, 5.0f)});
    }
    for (net::NetEvent& e : m_net->drainEvents()) handleEvent(e);
    sendInput(ev.resized);
    drainDecodes();
    presentIfNew();
    periodic();
    const uint64_t welcome_deadline = m_start_us + uint64_t(m_desc.welcome_timeout_s * 1e6);
    if (!m_welcomed && !m_done && now() >= welcome_deadline) {
        char text[64];
        std::snprintf(text, sizeof text, " within %.0f s", m_desc.welcome_timeout_s);
        m_end_reason = "no answer from " + m_desc.host + ":" + std::to_string(m_desc.port) + text;
        m_exit = 1;
        m_done = true;
        m_end = PeerEnd::NoAnswer;
    }
}

void PeerSession::finish() {
    if (m_finished || !m_net) return;
    m_finished = true;
    if (m_connected) send(net::Channel::Control, net::Bye{net::ByeReason::Quit});
    m_net->stop();  // flushes the Bye, then disconnects
    for (View& v : m_views) retireFrames(v, v.assembler.takeAll());
    if (!m_desc.screenshot.empty()) {
        Image8 out;
        const auto& pixels = m_window->captured(out.width, out.height);
        out.rgba = pixels;
        if (out.width == 0) {
            std::fprintf(stderr, "lantern join: --screenshot %s: nothing was presented\n",
                         m_desc.screenshot.c_str());
        } else if (auto w = writePng(m_desc.screenshot, out); !w) {
            std::fprintf(stderr, "lantern join: --screenshot: %s\n", w.error().c_str());
        }
    }
    const double secs = double(now() - (m_welcome_us ? m_welcome_us : m_start_us)) / 1e6;
    const Totals& t = m_totals;
    m_telemetry->record(
        "peer_exit",
        {{"frames_shown", t.frames_shown},
         {"frames_complete", t.frames_complete},
         {"frames_partial", t.frames_partial},
         {"frames_dropped", t.frames_dropped},
         {"slices", t.slices},
         {"slices_lost", t.slices_lost},
         {"corrupt", t.corrupt},
         {"bytes", t.bytes},
         {"seconds", secs},
         {"input_to_photon_p50_ms", telemetry::percentile(t.input_to_photon_us, 50) / 1000.0},
         {"input_to_photon_p95_ms", telemetry::percentile(t.input_to_photon_us, 95) / 1000.0},
         {"age_p50_ms", telemetry::percentile(t.age_us, 50) / 1000.0},
         {"age_p95_ms", telemetry::percentile(t.age_us, 95) / 1000.0},
         {"reason", m_end_reason.empty() ? "quit" : m_end_reason},
         {"end", peerEndName(m_end)}});
    m_drop_log->flush();
    m_telemetry->flush();
    std::printf(
        "lantern join: %llu frames shown in %.1f s (%.1f fps), %llu partial, %llu skipped, "
        "input-to-photon p50 %.0f ms; %s; telemetry: %s\n",
        (unsigned long long)t.frames_shown, secs, secs > 0 ? double(t.frames_shown) / secs : 0.0,
        (unsigned long long)t.frames_partial, (unsigned long long)t.frames_dropped,
        telemetry::percentile(t.input_to_photon_us, 50) / 1000.0,
        m_end_reason.empty() ? "quit" : m_end_reason.c_str(), m_telemetry->path().c_str());
    std::fflush(stdout);
}

uint64_t randomMachineId() {
    std::random_device device;
    uint64_t id = 0;
    while (id == 0) id = (uint64_t(device()) << 32) ^ device() ^ telemetry::steadyMicros();
    return id;
}

int runThinPeer(const ThinPeerDesc& desc_in, const std::atomic<bool>& stop) {
    ThinPeerDesc desc = desc_in;
    if (desc.machine_id == 0) desc.machine_id = randomMachineId();
    telemetry::SinkDesc sink;
    sink.directory = desc.telemetry_dir;
    sink.peer_id = desc.machine_id;
    sink.role = telemetry::Role::Peer;
    const int64_t skew = desc.clock_skew_us;
    sink.clock = [skew] { return uint64_t(int64_t(telemetry::steadyMicros()) + skew); };
    auto telemetry = telemetry::TelemetrySink::create(sink);
    if (!telemetry) {
        std::fprintf(stderr, "lantern join: --telemetry-dir: %s\n", telemetry.error().c_str());
        return 1;
    }
    platform::PeerWindowDesc wd;
    wd.title = "Lantern — " + desc.name + " @ " + desc.host;
    wd.width = desc.width;
    wd.height = desc.height;
    wd.headless = desc.headless;
    auto window = platform::PeerWindow::create(wd);
    if (!window) {
        std::fprintf(stderr, "lantern join: %s\n", window.error().c_str());
        return 1;
    }
    (*window)->setOverlay(desc.overlay);
    (*window)->setCapture(!desc.screenshot.empty());
    platform::InputRouter input(std::clamp<uint32_t>(desc.local_players, 1, net::kMaxLocalPlayers));
    if (!desc.headless && !desc.bot) SDL_SetRelativeMouseMode(SDL_TRUE);
    MigrationMemory memory;
    PeerSession session(desc, {telemetry->get(), window->get(), &input, &memory});
    std::string error;
    if (!session.start(error)) {
        std::fprintf(stderr, "lantern join: %s\n", error.c_str());
        return 1;
    }
    // --seconds counts from the Welcome: time spent waiting for a host that is still
    // starting is not playing time.
    const uint64_t run_us = desc.seconds > 0 ? uint64_t(desc.seconds * 1e6) : 0;
    while (!session.ended() && !stop.load()) {
        const platform::PeerWindowEvents ev = (*window)->pollEvents(input);
        if (ev.quit) break;
        session.step(ev);
        if (run_us != 0 && session.welcomed() && session.now() >= session.welcomeUs() + run_us)
            break;
        session.waitForWork(500);  // SDL input is polled at >= ~2 kHz, as before
    }
    if (!session.endReason().empty() && session.exitCode() != 0)
        std::fprintf(stderr, "lantern join: %s\n", session.endReason().c_str());
    session.finish();
    return session.exitCode();
}

}  // namespace lantern::session
