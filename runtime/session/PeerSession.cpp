// PeerSession: connection, messages and the frame path of a thin peer.
#include "session/PeerSession.h"

#include <SDL2/SDL.h>

#include <chrono>
#include <cstdio>
#include <cstring>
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

void PeerSession::notifyWork() {
    {
        std::lock_guard lock(m_work_mutex);
        m_work = true;
    }
    m_work_cv.notify_one();
}

void PeerSession::waitForWork(uint64_t max_us) {
    std::unique_lock lock(m_work_mutex);
    m_work_cv.wait_for(lock, std::chrono::microseconds(max_us), [this] { return m_work; });
    m_work = false;
}

void PeerSession::send(net::Channel channel, const net::Message& m) {
    std::vector<uint8_t> bytes = net::encode(m);
    if (m_connected && !bytes.empty()) m_net->send(m_host_peer, channel, std::move(bytes));
}

void PeerSession::drop(const char* stage, const char* reason, uint32_t frame) {
    if (m_drop_log) m_drop_log->add(stage, reason, 0, frame, now());
}

uint32_t PeerSession::localPlayers() const {
    return std::clamp<uint32_t>(m_desc.local_players, 1, net::kMaxLocalPlayers);
}

Size PeerSession::viewSize(uint32_t width, uint32_t height) const {
    const ViewRect r = splitLayout(localPlayers(), width, height).front();
    return {std::clamp<uint32_t>(r.width, 16, 4096), std::clamp<uint32_t>(r.height, 16, 4096)};
}

uint64_t PeerSession::decodeQueueDrops() const {
    uint64_t n = 0;
    for (const View& v : m_views) n += v.decoder->queueDrops();
    return n;
}

PeerSession::View* PeerSession::viewOf(uint8_t view_id) {
    for (View& v : m_views)
        if (v.view_id == view_id) return &v;
    return nullptr;
}

std::vector<uint32_t> PeerSession::playerIds() const {
    std::vector<uint32_t> ids;
    for (const View& v : m_views)
        if (v.player != 0) ids.push_back(v.player);
    return ids;
}

bool PeerSession::start(std::string& error) {
    m_drop_log = std::make_unique<telemetry::DropLog>(m_telemetry);
    // Every local player's view and input exist from the start (the Welcome names their
    // ids); each view decodes on its own worker, so one busy view never holds another.
    m_views.resize(localPlayers());
    for (View& v : m_views)
        v.decoder = std::make_unique<stream::DecodeWorker>([this] { return now(); }, 1024,
                                                           net::kMaxViewSide, m_desc.decode_threads,
                                                           [this] { notifyWork(); });
    m_locals.resize(localPlayers());
    net::TransportConfig config;
    config.role = net::TransportRole::Client;
    config.host = m_desc.host;
    config.port = m_desc.port;
    m_net = std::make_unique<net::NetThread>(
        config, [this] { return now(); }, net::NetQueueLimits{},
        net::SecurityConfig{m_desc.pin, m_desc.session});
    m_net->setEventNotify([this] { notifyWork(); });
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
        const Size view = viewSize(m_window->width(), m_window->height());
        h.view_width = uint16_t(view.width);
        h.view_height = uint16_t(view.height);
        h.local_players = uint8_t(localPlayers());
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
        for (View& v : m_views) {  // every view's decoder needs the tables of its quality
            stream::DecodeJob copy = job;
            v.decoder->push(std::move(copy));
        }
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
    // The host admits all of a split-screen peer's players or none; a rejoin brings back
    // those its token covers. Views beyond what it granted stay black.
    m_views[0].view_id = w.view;
    m_views[0].player = w.player_id;
    for (size_t i = 0; i < w.more.size() && i + 1 < m_views.size(); ++i) {
        m_views[i + 1].view_id = w.more[i].view;
        m_views[i + 1].player = w.more[i].player_id;
    }
    const std::string token = tokenToHex(w.rejoin_token);
    std::string others;
    for (const net::WelcomeSeat& m : w.more)
        others += ", player " + std::to_string(m.player_id) + " view " + std::to_string(m.view);
    std::printf("lantern join: welcome: player %u, view %u at %ux%u%s, rejoin token %s\n",
                w.player_id, w.view, w.view_width, w.view_height, others.c_str(), token.c_str());
    std::fflush(stdout);
    // The token is a bearer secret: the user's terminal gets it (to rejoin), telemetry never.
    m_telemetry->record("welcome", {{"player", uint64_t(w.player_id)},
                                    {"view", uint64_t(w.view)},
                                    {"width", uint64_t(w.view_width)},
                                    {"height", uint64_t(w.view_height)},
                                    {"host", m_desc.host},
                                    {"port", uint64_t(m_desc.port)},
                                    {"local_players", uint64_t(1 + w.more.size())},
                                    {"rejoin", m_desc.rejoin_token ? 1 : 0}});
    if (m_desc.handover) send(net::Channel::Control, *m_desc.handover);
}

void PeerSession::onSlice(net::FrameSlice& s, uint64_t receive_us) {
    m_window_stats.bytes += s.jpeg.size();
    m_totals.bytes += s.jpeg.size();
    View* view = viewOf(s.view);
    if (view == nullptr || view->player == 0) {
        drop("reassemble", "unknown_view", s.frame_id);  // not a view the Welcome gave us
        return;
    }
    const net::SliceVerdict v = view->assembler.accept(s, receive_us);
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
    view->quality = s.quality;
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
    ++view->slices_pushed;
    view->decoder->push(std::move(job));
}

void PeerSession::drainDecodes() {
    for (View& view : m_views) {
        m_results.clear();
        view.decoder->drainResults(m_results);
        for (const auto& r : m_results) {
            ++view.slices_done;
            if (r.status == stream::DecodeResult::Status::Decoded) {
                view.decode_by_frame.push_back({r.frame_id, r.decode_us, r.done_us});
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
}

// Presents once a view's newest frame is complete and decoded, or when decoded pixels
// have waited kPresentWaitUs for missing slices (a lost slice must not hold the picture
// back). A split-screen peer presents when any view is ready: the others show their last.
void PeerSession::presentIfNew() {
    constexpr uint64_t kPresentWaitUs = 8'000;
    const uint64_t t = now();
    bool any_ready = false;
    std::vector<bool> ready(m_views.size(), false);
    for (size_t i = 0; i < m_views.size(); ++i) {
        View& v = m_views[i];
        const bool fresh = v.decoder->version() != v.presented_version;
        if (fresh && v.pending_since_us == 0) v.pending_since_us = t;
        const bool all_decoded = v.slices_done == v.slices_pushed;
        ready[i] = fresh && ((all_decoded && v.assembler.newestComplete()) ||
                             t - v.pending_since_us >= kPresentWaitUs);
        any_ready = any_ready || ready[i];
    }
    const bool overlay_due = m_window->overlayShown() && t - m_last_overlay_us > 250'000;
    if (!any_ready && !overlay_due) return;
    uploadViews();
    // The overlay's percentiles sort their windows: only when it is shown.
    const auto lines = m_window->overlayShown() ? overlayLines() : std::vector<std::string>{};
    m_window->present(lines);
    m_last_overlay_us = t;
    if (!any_ready) return;
    const uint64_t shown_us = now();
    m_last_present_us = shown_us;
    m_window_stats.presents += 1;
    ++m_presents;
    if (m_first_present_us == 0) m_first_present_us = shown_us;
    if (m_memory) m_memory->last_frame_us = shown_us;
    for (size_t i = 0; i < m_views.size(); ++i) {
        if (!ready[i]) continue;
        View& v = m_views[i];
        v.presented_version = v.decoder->version();
        v.pending_since_us = 0;
        const uint32_t newest = v.assembler.presented(shown_us);
        if (!m_desc.dump_dir.empty() && newest != v.last_dumped_frame &&
            v.slices_done == v.slices_pushed && v.assembler.wholeFrame(newest)) {
            dumpWholeFrame(v, newest);
            v.last_dumped_frame = newest;
        }
        retireFrames(v, v.assembler.takeRetired());
    }
}

// One view: its frame as it is (the window scales it). Several: each view scaled into its
// split-screen rectangle of a window-sized picture (nearest pixel: the host renders each
// view at its rectangle's size, so this is a copy unless the adaptive scale shrank it).
void PeerSession::uploadViews() {
    const uint32_t ww = m_window->width(), wh = m_window->height();
    if (m_views.size() == 1) {
        m_views[0].decoder->withFrame([&](const uint8_t* rgba, uint32_t w, uint32_t h) {
            if (auto u = m_window->upload(rgba, w, h, size_t(w) * 4); !u)
                std::fprintf(stderr, "lantern join: %s\n", u.error().c_str());
        });
        return;
    }
    m_composed.assign(size_t(ww) * wh * 4, 0);
    for (size_t i = 0; i < ww * size_t(wh); ++i) m_composed[i * 4 + 3] = 255;
    const std::vector<ViewRect> rects = splitLayout(uint32_t(m_views.size()), ww, wh);
    for (size_t i = 0; i < m_views.size() && i < rects.size(); ++i) {
        const ViewRect r = rects[i];
        m_views[i].decoder->withFrame([&](const uint8_t* rgba, uint32_t w, uint32_t h) {
            if (rgba == nullptr || w == 0 || h == 0 || r.width == 0 || r.height == 0) return;
            for (uint32_t y = 0; y < r.height && r.y + int32_t(y) < int32_t(wh); ++y) {
                const uint32_t sy = uint32_t(uint64_t(y) * h / r.height);
                uint8_t* row = m_composed.data() + (size_t(r.y + int32_t(y)) * ww + r.x) * 4;
                const uint8_t* src = rgba + size_t(sy) * w * 4;
                for (uint32_t x = 0; x < r.width && r.x + int32_t(x) < int32_t(ww); ++x)
                    std::memcpy(row + size_t(x) * 4, src + size_t(uint64_t(x) * w / r.width) * 4,
                                4);
            }
        });
    }
    if (auto u = m_window->upload(m_composed.data(), ww, wh, size_t(ww) * 4); !u)
        std::fprintf(stderr, "lantern join: %s\n", u.error().c_str());
}

void PeerSession::dumpWholeFrame(View& view, uint32_t frame_id) {
    Image8 out;
    view.decoder->withFrame([&](const uint8_t* rgba, uint32_t w, uint32_t h) {
        out.width = w;
        out.height = h;
        out.rgba.assign(rgba, rgba + size_t(w) * h * 4);
    });
    const std::string name =
        "peer-view" + std::to_string(view.view_id) + "-frame" + std::to_string(frame_id) + ".png";
    if (auto w = writePng(std::filesystem::path(m_desc.dump_dir) / name, out); !w)
        std::fprintf(stderr, "lantern join: --dump-frames: %s\n", w.error().c_str());
}

void PeerSession::retireFrames(View& view, std::vector<net::FrameRecord> frames) {
    const int64_t offset = hostOffset();  // host − ours
    const size_t local = size_t(&view - m_views.data());
    const auto& sent_us = m_locals[local].sent_us;  // this view's player's inputs
    for (const net::FrameRecord& f : frames) {
        FrameTimes times;
        std::erase_if(view.decode_by_frame, [&](const View::Decoded& d) {
            if (d.frame == f.frame_id) {
                times.decode_us += d.decode_us;
                times.decoded_us = std::max(times.decoded_us, d.done_us);
            }
            return d.frame <= f.frame_id;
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
        double& ito_ms = times.ito_ms;
        double& age_ms = times.age_ms;
        double& first_ms = times.first_ms;
        if (f.presented_us != 0) {
            ++m_totals.frames_shown;
            const uint64_t sent = sent_us[f.last_input_applied % sent_us.size()];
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
        recordFrame(view, f, times, offset);
    }
}

// `complete` is not written: it is slices == slice_count (kMaxFields), and `decoded_ms`
// takes its place, so that copy + encode + send + network + reassembly + decoded + the
// present that follows add up to age_ms (decode_ms is CPU time, summed over threads).
void PeerSession::recordFrame(const View& view, const net::FrameRecord& f, const FrameTimes& times,
                              int64_t offset) {
    const auto host_ms = [](uint64_t a, uint64_t b) {
        return b >= a ? double(b - a) / 1000.0 : 0.0;
    };
    const double decoded_ms = times.decoded_us == 0 || f.last_receive_us == 0
                                  ? -1.0
                                  : host_ms(f.last_receive_us, times.decoded_us);
    m_telemetry->record(
        "peer_frame",
        {{"frame", uint64_t(f.frame_id)},
         {"view", uint64_t(view.view_id)},
         {"local", uint64_t(&view - m_views.data())},
         {"player", uint64_t(view.player)},
         {"tick", uint64_t(f.tick)},
         {"input_seq", uint64_t(f.last_input_applied)},
         {"slices", uint64_t(f.slices_received)},
         {"slice_count", uint64_t(f.slice_count)},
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
         {"decode_ms", double(times.decode_us) / 1000.0},
         {"decoded_ms", decoded_ms},
         {"age_ms", times.age_ms},
         {"first_shown_ms", times.first_ms},
         {"input_to_photon_ms", times.ito_ms},
         {"presented_us", f.presented_us}});
}

}  // namespace lantern::session
