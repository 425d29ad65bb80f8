// PeerSession: connection, messages and the frame path of a thin peer.
#include "session/PeerSession.h"

#include <SDL2/SDL.h>

#include <chrono>
#include <cstdio>
#include <random>
#include <thread>

#include "image/Image.h"
#include "net/Utf8.h"
#include "session/Security.h"

namespace lantern::session {

const char* peerEndName(PeerEnd end) {
    switch (end) {
        case PeerEnd::None:
            return "none";
        case PeerEnd::Refused:
            return "refused";
        case PeerEnd::NoAnswer:
            return "no_answer";
        case PeerEnd::HostTimeout:
            return "host_timeout";
        case PeerEnd::HostShutdown:
            return "host_shutdown";
        case PeerEnd::HostClosed:
            return "host_closed";
    }
    return "invalid";
}

PeerSession::PeerSession(const ThinPeerDesc& desc, PeerContext context)
    : m_desc(desc),
      m_telemetry(context.telemetry),
      m_window(context.window),
      m_input(context.input),
      m_memory(context.memory) {}

PeerSession::~PeerSession() {
    if (m_net) m_net->stop();
}

uint64_t PeerSession::now() const {
    return uint64_t(int64_t(telemetry::steadyMicros()) + m_desc.clock_skew_us);
}

int64_t PeerSession::hostOffset() const {
    const auto best = m_clock.best();
    return best ? best->offset_us : 0;
}

void PeerSession::send(net::Channel channel, const net::Message& m) {
    std::vector<uint8_t> bytes = net::encode(m);
    if (m_connected && !bytes.empty()) m_net->send(m_host_peer, channel, std::move(bytes));
}

void PeerSession::drop(const char* stage, const char* reason, uint32_t frame) {
    if (m_drop_log) m_drop_log->add(stage, reason, 0, frame, now());
}

bool PeerSession::start(std::string& error) {
    m_drop_log = std::make_unique<telemetry::DropLog>(m_telemetry);
    m_decoder = std::make_unique<stream::DecodeWorker>([this] { return now(); });
    net::TransportConfig config;
    config.role = net::TransportRole::Client;
    config.host = m_desc.host;
    config.port = m_desc.port;
    m_net = std::make_unique<net::NetThread>(
        config, [this] { return now(); }, net::NetQueueLimits{},
        net::SecurityConfig{m_desc.pin, m_desc.session});
    if (!m_net->start(error)) {
        error = "cannot reach " + m_desc.host + ":" + std::to_string(m_desc.port) + ": " + error;
        return false;
    }
    m_start_us = now();
    if (!m_desc.record_role) return true;
    m_telemetry->record("role", {{"to", "peer"},
                                 {"name", m_desc.name},
                                 {"host", m_desc.host},
                                 {"port", uint64_t(m_desc.port)},
                                 {"video", m_window->videoDriver()},
                                 {"renderer", m_window->rendererName()},
                                 {"clock_skew_us", double(m_desc.clock_skew_us)}});
    std::printf("lantern join: connecting to %s:%u (%s video, %s renderer, %s)\n",
                m_desc.host.c_str(), m_desc.port, m_window->videoDriver(), m_window->rendererName(),
                m_desc.headless ? "headless" : "windowed");
    std::fflush(stdout);
    announceSecurity("lantern join", !m_desc.pin.empty(), m_telemetry);
    return true;
}

void PeerSession::handleEvent(net::NetEvent& e) {
    if (e.kind == net::NetEvent::Kind::AuthFailed) {
        // The PIN handshake failed or the host refused it; the Disconnect follows. The
        // reason is printed once, at the end (runThinPeer), naming the host.
        m_end_reason =
            "not admitted by " + m_desc.host + ":" + std::to_string(m_desc.port) + ": " + e.detail;
        m_refuse_reason = net::RefuseReason::AuthFailed;
        m_exit = 1;
        m_done = true;
        m_end = PeerEnd::Refused;
        return;
    }
    if (e.kind == net::NetEvent::Kind::Dropped) {  // failed to open: forged, replayed, plain
        drop("receive", net::dropReasonName(e.drop), 0);
        if (m_drops.record(e.drop, e.receive_us))
            std::fprintf(stderr, "lantern join: dropped a packet from the host: %s\n",
                         net::dropReasonName(e.drop));
        return;
    }
    if (e.kind == net::NetEvent::Kind::Connect) {
        m_connected = true;
        m_host_peer = e.peer;
        net::Hello h;
        h.name = net::truncateUtf8(m_desc.name, net::kMaxNameBytes);  // whole characters
        h.view_width = uint16_t(std::clamp<uint32_t>(m_window->width(), 16, 4096));
        h.view_height = uint16_t(std::clamp<uint32_t>(m_window->height(), 16, 4096));
        h.aspect = std::clamp(float(h.view_width) / float(h.view_height), 0.2f, 5.0f);
        if (m_desc.rejoin_token) {
            h.has_rejoin_token = true;
            h.rejoin_token = *m_desc.rejoin_token;
        }
        h.machine_id = m_desc.machine_id != 0 ? m_desc.machine_id : 1;
        h.host_score = m_desc.host_score;
        send(net::Channel::Control, h);
        return;
    }
    if (e.kind == net::NetEvent::Kind::Disconnect) {
        m_connected = false;
        m_done = true;
        if (m_end_reason.empty()) {
            m_end_reason = e.reason == net::DisconnectReason::Bye ? "the host closed the connection"
                                                                  : "the host stopped answering";
        }
        if (m_end == PeerEnd::None) {
            if (!m_welcomed)
                m_end = PeerEnd::NoAnswer;
            else if (m_host_shutdown)
                m_end = PeerEnd::HostShutdown;
            else
                m_end = e.reason == net::DisconnectReason::Timeout ? PeerEnd::HostTimeout
                                                                   : PeerEnd::HostClosed;
        }
        if (!m_welcomed && m_exit == 0) m_exit = 1;
        if (m_welcomed && e.reason == net::DisconnectReason::Timeout) m_exit = 3;
        return;
    }
    net::Decoded d =
        net::decode(e.bytes, net::Direction::HostToPeer, e.channel, m_drops, e.receive_us);
    if (!d.ok) {
        drop("receive", net::dropReasonName(d.reason), 0);
        if (m_drops.last_log_us == e.receive_us)
            std::fprintf(stderr, "lantern join: dropped a packet from the host: %s\n",
                         d.error.c_str());
        return;
    }
    if (!m_welcomed && !net::allowedBeforeWelcome(d.type, net::Direction::HostToPeer)) {
        drop("receive", "before_welcome", 0);
        return;
    }
    handleMessage(d, e.receive_us);
}

void PeerSession::handleMessage(net::Decoded& d, uint64_t receive_us) {
    if (m_memory) m_memory->last_receive_us = receive_us;
    if (auto* w = std::get_if<net::Welcome>(&d.message)) {
        onWelcome(*w);
    } else if (auto* r = std::get_if<net::Refuse>(&d.message)) {
        std::fprintf(stderr, "lantern join: the host refused: %s\n", r->text.c_str());
        m_end_reason = "refused: " + r->text;
        m_refuse_reason = r->reason;
        m_exit = 1;
        m_done = true;
        m_end = PeerEnd::Refused;
    } else if (auto* s = std::get_if<net::FrameSlice>(&d.message)) {
        onSlice(*s, receive_us);
    } else if (auto* pad = std::get_if<net::Padding>(&d.message)) {
        m_padding_bytes += pad->filler.size();  // the host probing the link: nothing to do
    } else if (auto* t = std::get_if<net::JpegTables>(&d.message)) {
        stream::DecodeJob job;
        job.kind = stream::DecodeJob::Kind::Tables;
        job.quality = t->quality;
        job.bytes = std::move(t->tables);
        m_decoder->push(std::move(job));
    } else if (auto* ping = std::get_if<net::Ping>(&d.message)) {
        send(net::Channel::Telemetry,
             net::Pong{ping->id, ping->t0_us, receive_us, std::max(receive_us, now())});
    } else if (auto* pong = std::get_if<net::Pong>(&d.message)) {
        if (m_pings.match(*pong, receive_us))
            m_clock.addSample(pong->t0_us, pong->t1_us, pong->t2_us, receive_us);
        else
            drop("receive", "unmatched_pong", 0);
    } else if (auto* bye = std::get_if<net::Bye>(&d.message)) {
        m_host_shutdown = bye->reason == net::ByeReason::HostShutdown;
        m_end_reason = m_host_shutdown ? "the host shut down" : "the host said bye";
    } else {
        onMigrationMessage(d);
    }
}

// Roster, snapshot chunks and seat tokens: kept for whoever takes over (Migration.h).
void PeerSession::onMigrationMessage(net::Decoded& d) {
    if (auto* roster = std::get_if<net::Roster>(&d.message)) {
        recordRoster(m_telemetry, "roster", *roster);
        if (!m_memory) return;
        // A new host's state replaces the last one's only once it speaks: until then the
        // old snapshot is what this peer would restore if it had to take over.
        if (roster->host_machine_id != m_memory->host_machine)
            m_memory->reset(roster->host_machine_id);
        m_memory->roster = std::move(*roster);
        m_memory->has_roster = true;
    } else if (auto* chunk = std::get_if<net::SnapshotChunk>(&d.message)) {
        if (!m_memory) return;
        if (m_memory->snapshots.add(*chunk) == net::SnapshotAssembler::Verdict::Refused) {
            drop("receive", "bad_snapshot_chunk", 0);
            std::fprintf(stderr, "lantern join: %s\n", m_memory->snapshots.error().c_str());
        }
    } else if (auto* tokens = std::get_if<net::SeatTokens>(&d.message)) {
        if (!m_memory) return;
        if (m_memory->standby != tokens->standby)
            m_telemetry->record("standby", {{"standby", tokens->standby ? 1 : 0}});
        m_memory->standby = tokens->standby;
        m_memory->seat_tokens = std::move(tokens->seats);
    }
}

void PeerSession::onWelcome(const net::Welcome& w) {
    m_welcomed = true;
    m_welcome = w;
    m_welcome_us = now();
    const std::string token = tokenToHex(w.rejoin_token);
    std::printf("lantern join: welcome: player %u, view %u at %ux%u, rejoin token %s\n",
                w.player_id, w.view, w.view_width, w.view_height, token.c_str());
    std::fflush(stdout);
    // The token is a bearer secret: the user's terminal gets it (to rejoin), telemetry never.
    m_telemetry->record("welcome", {{"player", uint64_t(w.player_id)},
                                    {"view", uint64_t(w.view)},
                                    {"width", uint64_t(w.view_width)},
                                    {"height", uint64_t(w.view_height)},
                                    {"host", m_desc.host},
                                    {"port", uint64_t(m_desc.port)},
                                    {"rejoin", m_desc.rejoin_token ? 1 : 0}});
    if (m_desc.handover) send(net::Channel::Control, *m_desc.handover);
}

void PeerSession::onSlice(net::FrameSlice& s, uint64_t receive_us) {
    m_window_stats.bytes += s.jpeg.size();
    m_totals.bytes += s.jpeg.size();
    const net::SliceVerdict v = m_assembler.accept(s, receive_us);
    if (v != net::SliceVerdict::Decode) {
        drop("reassemble", net::sliceVerdictName(v), s.frame_id);
        if (v == net::SliceVerdict::Superseded) ++m_totals.superseded;
        if (v == net::SliceVerdict::TooOld) {
            ++m_totals.too_old;
            ++m_window_stats.late;  // arrived after its frame was closed: late, not lost
        }
        if (v == net::SliceVerdict::StaleSize) ++m_totals.stale;
        if (v == net::SliceVerdict::Duplicate) ++m_totals.duplicate;
        return;
    }
    m_quality = s.quality;
    stream::DecodeJob job;
    job.quality = s.quality;
    job.frame_id = s.frame_id;
    job.view_width = s.view_width;
    job.view_height = s.view_height;
    job.x = s.x;
    job.y = s.y;
    job.width = s.width;  // the decoder checks the JPEG against the header's tile
    job.height = s.height;
    job.bytes = std::move(s.jpeg);
    ++m_slices_pushed;
    m_decoder->push(std::move(job));
}

void PeerSession::drainDecodes() {
    m_results.clear();
    m_decoder->drainResults(m_results);
    for (const auto& r : m_results) {
        ++m_slices_done;
        if (r.status == stream::DecodeResult::Status::Decoded) {
            m_decode_by_frame.push_back({r.frame_id, r.decode_us});
            m_window_stats.decode_us.push_back(double(r.decode_us));
        } else if (r.status == stream::DecodeResult::Status::Corrupt) {
            ++m_totals.corrupt;
            drop("decode", "corrupt_slice", r.frame_id);
        } else if (r.status == stream::DecodeResult::Status::NoTables) {
            ++m_totals.no_tables;
            drop("decode", "no_tables", r.frame_id);
        } else {
            std::fprintf(stderr, "lantern join: bad JPEG tables from the host: %s\n",
                         r.error.c_str());
            drop("decode", "bad_tables", r.frame_id);
        }
    }
}

// Presents once the newest frame is complete and decoded, or when decoded pixels have
// waited kPresentWaitUs for missing slices (a lost slice must not hold the picture back).
void PeerSession::presentIfNew() {
    constexpr uint64_t kPresentWaitUs = 8'000;
    const uint64_t version = m_decoder->version();
    const uint64_t t = now();
    const bool fresh = version != m_presented_version;
    if (fresh && m_pending_since_us == 0) m_pending_since_us = t;
    const bool all_decoded = m_slices_done == m_slices_pushed;
    const bool ready = fresh && ((all_decoded && m_assembler.newestComplete()) ||
                                 t - m_pending_since_us >= kPresentWaitUs);
    const bool overlay_due = m_window->overlayShown() && t - m_last_overlay_us > 250'000;
    if (!ready && !overlay_due) return;
    m_decoder->withFrame([&](const uint8_t* rgba, uint32_t w, uint32_t h) {
        if (auto u = m_window->upload(rgba, w, h, size_t(w) * 4); !u)
            std::fprintf(stderr, "lantern join: %s\n", u.error().c_str());
    });
    // The overlay's percentiles sort their windows: only when it is shown.
    const auto lines = m_window->overlayShown() ? overlayLines() : std::vector<std::string>{};
    m_window->present(lines);
    m_last_overlay_us = t;
    if (!ready) return;
    m_presented_version = version;
    m_pending_since_us = 0;
    const uint64_t shown_us = now();
    m_last_present_us = shown_us;
    const uint32_t newest = m_assembler.presented(shown_us);
    m_window_stats.presents += 1;
    if (fresh) {
        ++m_presents;
        if (m_first_present_us == 0) m_first_present_us = shown_us;
        if (m_memory) m_memory->last_frame_us = shown_us;
    }
    if (!m_desc.dump_dir.empty() && newest != m_last_dumped_frame && all_decoded &&
        m_assembler.wholeFrame(newest)) {
        dumpWholeFrame(newest);
        m_last_dumped_frame = newest;
    }
    retireFrames(m_assembler.takeRetired());
}

void PeerSession::dumpWholeFrame(uint32_t frame_id) {
    Image8 out;
    m_decoder->withFrame([&](const uint8_t* rgba, uint32_t w, uint32_t h) {
        out.width = w;
        out.height = h;
        out.rgba.assign(rgba, rgba + size_t(w) * h * 4);
    });
    const std::string name =
        "peer-view" + std::to_string(m_welcome.view) + "-frame" + std::to_string(frame_id) + ".png";
    if (auto w = writePng(std::filesystem::path(m_desc.dump_dir) / name, out); !w)
        std::fprintf(stderr, "lantern join: --dump-frames: %s\n", w.error().c_str());
}

void PeerSession::retireFrames(std::vector<net::FrameRecord> frames) {
    const int64_t offset = hostOffset();  // host − ours
    for (const net::FrameRecord& f : frames) {
        uint32_t decode_us = 0;
        std::erase_if(m_decode_by_frame, [&](const auto& p) {
            if (p.first == f.frame_id) decode_us += p.second;
            return p.first <= f.frame_id;
        });
        const uint32_t lost = f.slice_count - f.slices_received;
        m_window_stats.slices_received += f.slices_received;
        m_window_stats.slices_lost += lost;
        m_totals.slices += f.slices_received;
        m_totals.slices_lost += lost;
        if (f.presented_us == 0) {
            ++m_window_stats.frames_dropped;
            ++m_totals.frames_dropped;
            drop("present", "never_shown", f.frame_id);
        } else if (f.complete()) {
            ++m_window_stats.frames_complete;
            ++m_totals.frames_complete;
        } else {
            ++m_window_stats.frames_partial;
            ++m_totals.frames_partial;
        }
        double ito_ms = -1.0, age_ms = -1.0, first_ms = -1.0;
        if (f.presented_us != 0) {
            ++m_totals.frames_shown;
            const uint64_t sent = m_sent_us[f.last_input_applied % m_sent_us.size()];
            if (f.last_input_applied != 0 && sent != 0 && f.presented_us >= sent) {
                ito_ms = double(f.presented_us - sent) / 1000.0;
                m_window_stats.input_to_photon_us.push_back(ito_ms * 1000.0);
                m_totals.input_to_photon_us.push_back(ito_ms * 1000.0);
            }
            // The host's "view read back" on our clock → the present that showed the last
            // of the frame's pixels: the streaming overhead, render excluded.
            // Host stamps are the host's to choose: wrapping arithmetic, never overflow.
            const uint64_t ready = f.render_done_us - uint64_t(offset);
            age_ms = double(net::wrappingDiff(f.last_presented_us, ready)) / 1000.0;
            first_ms = double(net::wrappingDiff(f.presented_us, ready)) / 1000.0;
            m_window_stats.age_us.push_back(age_ms * 1000.0);
            m_totals.age_us.push_back(age_ms * 1000.0);
        }
        recordFrame(f, decode_us, ito_ms, age_ms, first_ms, offset);
    }
}

void PeerSession::recordFrame(const net::FrameRecord& f, uint32_t decode_us, double ito_ms,
                              double age_ms, double first_ms, int64_t offset) {
    const auto host_ms = [](uint64_t a, uint64_t b) {
        return b >= a ? double(b - a) / 1000.0 : 0.0;
    };
    m_telemetry->record(
        "peer_frame",
        {{"frame", uint64_t(f.frame_id)},
         {"tick", uint64_t(f.tick)},
         {"input_seq", uint64_t(f.last_input_applied)},
         {"slices", uint64_t(f.slices_received)},
         {"slice_count", uint64_t(f.slice_count)},
         {"complete", f.complete() ? 1 : 0},
         {"shown", f.presented_us != 0 ? 1 : 0},
         {"bytes", uint64_t(f.bytes)},
         {"quality", uint64_t(f.quality)},
         {"width", uint64_t(f.width)},
         {"height", uint64_t(f.height)},
         {"host_copy_ms", host_ms(f.render_done_us, f.readback_done_us)},
         {"host_encode_ms", host_ms(f.readback_done_us, f.encode_done_us)},
         {"host_send_ms", host_ms(f.encode_done_us, f.send_us)},
         {"network_ms",
          double(net::wrappingDiff(f.first_receive_us, f.send_us - uint64_t(offset))) / 1000.0},
         {"reassembly_ms", host_ms(f.first_receive_us, f.last_receive_us)},
         {"decode_ms", double(decode_us) / 1000.0},
         {"age_ms", age_ms},
         {"first_shown_ms", first_ms},
         {"input_to_photon_ms", ito_ms},
         {"presented_us", f.presented_us}});
}

}  // namespace lantern::session
