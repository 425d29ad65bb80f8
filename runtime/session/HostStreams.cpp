// HostSession's frame path: finished remote view → copy out of the readback ring →
// encoder pool (latest frame wins) → stream sender thread → JpegTables once per quality
// → one FrameSlice datagram per tile, paced by the net thread. Plus the adaptive
// controller's window. Every skip is a `drop` record with stage and reason.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <thread>

#include "image/Image.h"
#include "session/HostLink.h"

namespace lantern::session {

void HostSession::onFrameComplete(const render::CompletedFrame& frame) {
    const FrameViews* views = m_game.viewsOf(frame.frame);
    if (views == nullptr) return;
    const uint64_t done_us = telemetry::steadyMicros();
    for (const render::ViewImage& image : frame.images) {
        if (image.view < views->local_views || image.view >= views->owners.size()) continue;
        const game::PlayerId player = views->owners[image.view].player;
        for (auto& l : m_links) {
            if (!l->welcomed) continue;
            const auto it = std::find(l->players.begin(), l->players.end(), player);
            const uint8_t local = uint8_t(it - l->players.begin());
            if (it != l->players.end() && m_seats.seatOf(l->peer, local) != nullptr) {
                submitView(*l, local, image, *views, done_us);
                break;
            }
        }
    }
}

// Per-frame rate control on top of the controller's 500 ms windows, as a video encoder
// does: the frame's byte budget is the controller's rate times the time since the last
// frame, so a scene that gets busier (a player turns to the courtyard) or a render loop
// that slows down moves JPEG quality within a frame or two. Bounded to ±15 around the
// controller's quality, which keeps the choice of scale and frame rate to the controller.
void HostSession::trimQuality(Link& link, uint64_t interval_us) {
    uint64_t bytes = 0;
    int used = 0;
    {
        std::lock_guard lock(m_links_mutex);
        bytes = link.last_frame_bytes;
        used = link.last_frame_quality;
    }
    if (link.budget_Bps <= 0.0 || bytes == 0 || interval_us == 0 || used == 0) return;
    const double seconds = std::clamp(double(interval_us) / 1e6, 1.0 / 60.0, 0.5);
    const double target = link.budget_Bps * seconds;
    const int current =
        std::clamp(link.quality + link.trim, stream::kMinQuality, stream::kMaxQuality);
    if (used != current) return;  // the last frame is not the one this trim produced yet
    const int before = link.trim;
    if (double(bytes) > 1.15 * target)
        link.trim -= 5;
    else if (double(bytes) < 0.7 * target)
        link.trim += 5;
    link.trim = std::clamp(link.trim, -15, 15);
    const int now_used =
        std::clamp(link.quality + link.trim, stream::kMinQuality, stream::kMaxQuality);
    if (now_used == current || !m_telemetry) return;  // no change a frame would show
    // A trim changes the quality frames go out at: a person reading the file sees it and
    // why, beside the controller's own changes (source "trim" against "controller").
    char reason[112];
    std::snprintf(reason, sizeof reason, "trim %+d: frame %.1f kB %s budget %.1f kB", link.trim,
                  double(bytes) / 1000.0, link.trim < before ? "> 1.15 x" : "< 0.7 x",
                  target / 1000.0);
    m_telemetry->record("quality", {{"conn", uint64_t(link.peer)},
                                    {"source", "trim"},
                                    {"quality", uint64_t(now_used)},
                                    {"scale", double(link.scale)},
                                    {"fps_cap", uint64_t(link.fps_cap)},
                                    {"reason", reason}});
}

// One stream per view: a split-screen peer's views are encoded and sent as separate
// streams (own encoder slot, own frame ids per view id) under the connection's one
// controller, whose budget and pacing cover the link (all of its views together).
void HostSession::submitView(Link& link, uint8_t local, const render::ViewImage& image,
                             const FrameViews& views, uint64_t done_us) {
    if (local == 0) link.frames_offered += 1;  // the controller's figures: per frame, not view
    // The frame-rate cap, per view: a small slack so a 30 fps cap on a 60 fps loop keeps
    // every other frame.
    const double period_us = 1e6 / double(std::max(1.0f, link.fps_cap));
    uint64_t& view_last_us = link.view_submit_us[local];
    if (view_last_us != 0 && double(done_us - view_last_us) < period_us * 0.9) {
        drop("encode", "rate_cap", link.peer, views.frame);
        return;
    }
    // The link is still busy with an earlier frame: sending this one would only supersede
    // that frame's last slices in the pacer (the peer would see a torn frame and count the
    // missing slices as loss). Skip it; the next frame after the pacer drains goes whole.
    const net::PeerSendStats ps = m_net->peerStats(link.peer);
    if (local == 0 && ps.pacing_bytes_per_second > 0 &&
        ps.pacing_queue_bytes > ps.pacing_bytes_per_second / 100) {
        drop("encode", "pacer_busy", link.peer, views.frame);
        return;
    }
    view_last_us = done_us;
    if (local == 0) {
        // The per-frame trim and the controller's counters follow local player 0's view:
        // the others of the frame go at the same quality.
        const uint64_t interval_us = link.last_submit_us != 0 ? done_us - link.last_submit_us : 0;
        link.last_submit_us = done_us;
        link.frames_submitted += 1;
        trimQuality(link, interval_us);
    }
    const net::Seat* seat = m_seats.seatOf(link.peer, local);
    const uint32_t game_seq = views.owners[image.view].input_sequence;
    const uint8_t view_id = seat != nullptr ? seat->view : link.view;
    stream::EncodeJob job;
    job.meta.stream = streamKey(link.peer, local);
    job.meta.view = view_id;
    job.meta.frame_id = uint32_t(views.frame);
    job.meta.tick = views.tick;
    job.meta.last_input_applied =
        seat != nullptr && game_seq > seat->input_base ? game_seq - seat->input_base : 0;
    job.meta.render_done_us = done_us;
    job.meta.scale = link.scale;
    job.width = image.width;
    job.height = image.height;
    job.rgba = m_pool->takeBuffer(size_t(image.width) * image.height * 4);
    std::memcpy(job.rgba.data(), image.rgba, job.rgba.size());
    job.meta.readback_done_us = telemetry::steadyMicros();
    job.config.quality =
        std::clamp(link.quality + link.trim, stream::kMinQuality, stream::kMaxQuality);
    if (m_desc.dump_every != 0 && views.frame % m_desc.dump_every == 0)
        dumpView(image, view_id, views.frame);
    const stream::SubmitResult r = m_pool->submit(std::move(job));
    if (r.outcome == stream::SubmitOutcome::ReplacedWaiting)
        drop("encode", "encoder_busy", link.peer, r.dropped.frame_id);
}

void HostSession::dumpView(const render::ViewImage& image, uint8_t view, uint64_t frame) {
    Image8 out;
    out.width = image.width;
    out.height = image.height;
    out.rgba.assign(image.rgba, image.rgba + size_t(image.width) * image.height * 4);
    const std::string name =
        "host-view" + std::to_string(view) + "-frame" + std::to_string(frame) + ".png";
    if (auto w = writePng(std::filesystem::path(m_desc.dump_dir) / name, out); !w)
        std::fprintf(stderr, "lantern host: --dump-frames: %s\n", w.error().c_str());
}

void HostSession::senderLoop() {
    stream::EncodedFrame frame;
    while (m_running.load()) {
        // Wakes as soon as a frame is encoded; the timeout only bounds how long a stop waits.
        if (m_pool->waitPoll(frame, 20'000)) {
            sendEncoded(frame);
            m_pool->recycle(std::move(frame.rgba));
        }
    }
}

void HostSession::sendEncoded(stream::EncodedFrame& f) {
    const net::PeerId peer = streamPeer(f.meta.stream);
    if (!f.error.empty()) {
        drop("encode", "encode_failed", peer, f.meta.frame_id);
        return;
    }
    if (f.tiles.size() > net::kMaxSlicesPerFrame) {
        drop("encode", "too_many_slices", peer, f.meta.frame_id);
        return;
    }
    bool need_tables = false;
    {
        std::lock_guard lock(m_links_mutex);
        Link* link = linkOf(peer);
        if (link == nullptr || !link->welcomed) {
            drop("send", "peer_gone", peer, f.meta.frame_id);
            return;
        }
        need_tables = !link->tables_sent[size_t(f.quality)];
        link->tables_sent[size_t(f.quality)] = true;
    }
    if (need_tables)
        send(peer, net::Channel::Control,
             net::JpegTables{uint8_t(f.quality), m_pool->tables(f.quality)});
    net::FrameSlice s;
    s.view = f.meta.view;
    s.frame_id = f.meta.frame_id;
    s.tick = f.meta.tick;
    s.last_input_applied = f.meta.last_input_applied;
    s.slice_count = uint8_t(f.tiles.size());
    s.view_width = uint16_t(f.width);
    s.view_height = uint16_t(f.height);
    s.quality = uint8_t(f.quality);
    s.render_done_us = f.meta.render_done_us;
    s.readback_done_us = std::max(f.meta.readback_done_us, s.render_done_us);
    s.encode_done_us = std::max(f.encode_done_us, s.readback_done_us);
    const uint64_t send_start = telemetry::steadyMicros();
    size_t bytes = 0, slices = 0, oversize = 0;
    for (size_t i = 0; i < f.tiles.size(); ++i) {
        stream::EncodedTile& t = f.tiles[i];
        s.slice_index = uint8_t(i);
        s.x = t.x, s.y = t.y, s.width = t.width, s.height = t.height;
        s.send_us = std::max(telemetry::steadyMicros(), s.encode_done_us);
        s.jpeg = std::move(t.jpeg);
        std::vector<uint8_t> wire = net::encode(s);
        if (wire.empty()) {
            ++oversize;  // a tile over the datagram budget: the controller lowers quality
            continue;
        }
        bytes += wire.size();
        ++slices;
        m_net->send(peer, net::Channel::Frames, std::move(wire), uint64_t(s.frame_id) + 1);
    }
    if (oversize > 0) drop("send", "slice_over_budget", peer, f.meta.frame_id);
    const uint64_t send_done = telemetry::steadyMicros();
    {
        std::lock_guard lock(m_links_mutex);
        if (Link* link = linkOf(peer)) {
            link->sent_frames += 1;
            // A split-screen peer's views of one frame count as one frame's bytes for the
            // per-frame trim (their sum is what the link carries).
            const bool same_frame =
                link->views.size() > 1 && link->last_frame_id == f.meta.frame_id;
            link->last_frame_bytes = same_frame ? link->last_frame_bytes + bytes : bytes;
            link->last_frame_id = f.meta.frame_id;
            link->last_frame_quality = f.quality;
            if (link->window_frames.size() < 1024)
                link->window_frames.push_back({uint32_t(bytes), f.quality});
            link->sent_slices += slices;
            link->sent_bytes += bytes;
        }
    }
    recordStreamFrame(f, slices, bytes, send_start, send_done);
}

void HostSession::recordStreamFrame(const stream::EncodedFrame& f, size_t slices, size_t bytes,
                                    uint64_t send_start, uint64_t send_done) {
    const net::PeerId peer = streamPeer(f.meta.stream);
    if (!m_telemetry) return;
    const auto ms = [](uint64_t a, uint64_t b) { return b > a ? double(b - a) / 1000.0 : 0.0; };
    m_telemetry->record("host_stream_frame",
                        {{"frame", uint64_t(f.meta.frame_id)},
                         {"conn", uint64_t(peer)},
                         {"view", uint64_t(f.meta.view)},
                         {"tick", uint64_t(f.meta.tick)},
                         {"input_seq", uint64_t(f.meta.last_input_applied)},
                         {"width", uint64_t(f.width)},
                         {"height", uint64_t(f.height)},
                         {"scale", double(f.meta.scale)},
                         {"quality", uint64_t(f.quality)},
                         {"slices", uint64_t(slices)},
                         {"bytes", uint64_t(bytes)},
                         {"copy_ms", ms(f.meta.render_done_us, f.meta.readback_done_us)},
                         {"queue_wait_ms", ms(f.submit_us, f.encode_start_us)},
                         {"encode_ms", ms(f.encode_start_us, f.encode_done_us)},
                         {"send_ms", ms(send_start, send_done)},
                         {"done_to_sent_ms", ms(f.meta.render_done_us, send_done)}});
}

}  // namespace lantern::session

namespace lantern::session {

net::AdaptiveConfig adaptiveConfig(uint32_t max_kbps, uint32_t width, uint32_t height) {
    net::AdaptiveConfig c;
    c.max_kbps = max_kbps;
    // A LAN: start high and back off on evidence (loss, queueing) rather than crawl up.
    c.initial_kbps = 100'000;
    // Quality steps of 5 and a render loop whose rate swings leave the sent rate below the
    // target on average; aiming a little higher lands it in the middle of 60-95 % of a cap.
    c.target_utilization = 0.9;
    // The controller learns bytes per frame within a window or two; start it near the
    // truth for this view size (~60 kB at q90 for 640x360 of the arena).
    c.initial_bytes_per_frame = 60'000.0 * double(width) * double(height) / (640.0 * 360.0);
    c.min_quality = stream::kMinQuality;
    c.max_quality = stream::kMaxQuality;
    return c;
}

void recordSummary(telemetry::TelemetrySink* sink, const HostSession::Link& l) {
    if (sink == nullptr) return;
    const net::TelemetrySummary& s = l.summary;
    sink->record("peer_summary",
                 {{"conn", uint64_t(l.peer)},
                  {"window_ms", double(s.window_us) / 1000.0},
                  {"frames_complete", uint64_t(s.frames_complete)},
                  {"frames_partial", uint64_t(s.frames_partial)},
                  {"frames_dropped", uint64_t(s.frames_dropped)},
                  {"slices_received", uint64_t(s.slices_received)},
                  {"slices_lost", uint64_t(s.slices_lost)},
                  {"decode_p50_ms", double(s.decode_p50_us) / 1000.0},
                  {"input_to_photon_p50_ms", double(s.input_to_photon_p50_us) / 1000.0},
                  {"input_to_photon_p95_ms", double(s.input_to_photon_p95_us) / 1000.0},
                  {"age_p50_ms", double(s.frame_age_p50_us) / 1000.0},
                  {"age_p95_ms", double(s.frame_age_p95_us) / 1000.0},
                  {"rtt_ms", double(s.rtt_p50_us) / 1000.0}});
}

// One controller window per peer (DESIGN §9): the net thread's send counters, the sender's
// frame counts and the peer's latest summary in; quality, scale, fps cap and pacing out.
// The controller's evidence for one window: the net thread's send counters, the
// sender's frame counts and sizes, and the peer's latest summary.
net::LinkReport HostSession::linkReport(Link& link, uint64_t now_us, const net::PeerSendStats& ps,
                                        uint64_t sent_frames) {
    net::LinkReport r;
    r.now_us = now_us;
    r.window_us = now_us - link.window_start_us;
    r.bytes_sent = ps.frame_bytes_sent - link.prev_bytes_sent;
    r.frames_sent = uint32_t(sent_frames - link.prev_frames_sent);
    r.frames_offered = link.frames_offered;
    r.slices_sent = uint32_t(ps.frame_packets_sent - link.prev_slices_sent);
    const uint64_t superseded = ps.pacer_superseded - link.prev_superseded;
    if (link.summaries != link.prev_summaries) {  // fresh feedback from the peer
        r.slices_received = link.summary.slices_received;
        // Slices our own pacer dropped for a newer frame never left this machine: the peer
        // counts them missing, but they are not the network's loss (that would make the
        // controller cut the rate for its own latest-frame-wins policy).
        const uint64_t ours = superseded + link.carried_superseded;
        r.slices_lost =
            uint32_t(link.summary.slices_lost > ours ? link.summary.slices_lost - ours : 0);
        link.carried_superseded = 0;
    } else {
        link.carried_superseded += superseded;  // the peer reports these in a later window
    }
    r.rtt_us = link.rtt_us;
    r.pacer_oldest_wait_us = uint32_t(std::min<uint64_t>(ps.oldest_wait_us, UINT32_MAX));
    r.pacer_superseded = superseded;
    r.padding_bytes_sent = ps.padding_bytes_sent - link.prev_padding_bytes;
    // The controller's byte model is per its own quality: frames the trim encoded at
    // another quality are scaled back to it before they teach the model.
    std::vector<std::pair<uint32_t, int>> frames;
    {
        std::lock_guard lock(m_links_mutex);
        frames.swap(link.window_frames);
    }
    double normalised = 0.0;
    for (const auto& [bytes, q] : frames) {
        normalised += double(bytes) * link.adaptive.predictBytesPerFrame(link.quality, link.scale) /
                      std::max(1.0, link.adaptive.predictBytesPerFrame(q, link.scale));
    }
    r.mean_bytes_per_frame = frames.empty() ? 0.0 : normalised / double(frames.size());
    return r;
}

// Settings for the next window; returns the pacing rate handed to the net thread.
uint64_t HostSession::applyDecision(Link& link, const net::QualityDecision& d) {
    if (d.settings.quality != link.quality || float(d.settings.scale) != link.scale) link.trim = 0;
    link.quality = d.settings.quality;
    if (float(d.settings.scale) != link.scale) m_views_dirty = true;
    link.scale = float(d.settings.scale);
    link.fps_cap = float(d.settings.fps_cap);
    // What a frame may cost: the controller's chosen rate; under a hard cap, 90 % of the
    // cap (the controller's coarse steps and the render loop's swings otherwise leave
    // much of it unused).
    link.budget_Bps = d.predicted_bps / 8.0;
    if (m_desc.max_kbps != 0)
        link.budget_Bps = std::max(link.budget_Bps, 0.9 * double(d.deliverable_bps) / 8.0);
    // Pace a frame out well inside its interval (2.5x the chosen rate, as WebRTC's pacer
    // does) and never slower than the link estimate, which starts LAN-class (100 Mbit/s)
    // and only falls on evidence; never above a hard cap. Pacing at an estimate that only
    // grew with what we sent cost ~20 ms a frame at 640x360 (docs/bench/README.md).
    uint64_t pacing =
        std::max<uint64_t>(d.pacing_bytes_per_second, uint64_t(2.5 * d.predicted_bps / 8));
    if (m_desc.max_kbps != 0)
        pacing = std::min<uint64_t>(pacing, uint64_t(m_desc.max_kbps) * 1000 / 8);
    m_net->setPacing(link.peer, pacing);
    m_net->setPadding(link.peer, d.padding_bytes_per_second);
    return pacing;
}

void HostSession::recordWindow(const Link& link, const net::LinkReport& r,
                               const net::QualityDecision& d, uint64_t pacing) {
    if (!m_telemetry) return;
    const double secs = double(r.window_us) / 1e6;
    if (d.changed) {
        m_telemetry->record("quality", {{"conn", uint64_t(link.peer)},
                                        {"source", "controller"},
                                        {"quality", uint64_t(d.settings.quality)},
                                        {"scale", d.settings.scale},
                                        {"fps_cap", uint64_t(d.settings.fps_cap)},
                                        {"deliverable_kbps", double(d.deliverable_bps) / 1000.0},
                                        {"predicted_kbps", d.predicted_bps / 1000.0},
                                        {"reason", d.reason}});
    }
    m_telemetry->record(
        "net", {{"conn", uint64_t(link.peer)},
                {"rtt_ms", double(link.rtt_us) / 1000.0},
                {"offset_us", link.clock.best() ? double(link.clock.best()->offset_us) : 0.0},
                {"kbps_sent", double(r.bytes_sent) * 8.0 / secs / 1000.0},
                {"fps_sent", double(r.frames_sent) / secs},
                {"fps_offered", double(r.frames_offered) / secs},
                {"slices_sent", uint64_t(r.slices_sent)},
                {"slices_lost", uint64_t(r.slices_lost)},
                {"pacer_wait_ms", double(r.pacer_oldest_wait_us) / 1000.0},
                {"pacer_superseded", r.pacer_superseded},
                {"pacing_kbps", double(pacing) * 8.0 / 1000.0},
                {"padding_kbps", double(r.padding_bytes_sent) * 8.0 / secs / 1000.0},
                {"quality", uint64_t(d.settings.quality)},
                {"trim", double(link.trim)},
                {"scale", d.settings.scale}});
}

// One controller window per peer (DESIGN §9): evidence in; quality, scale, fps cap and
// pacing out.
void HostSession::adapt(Link& link, uint64_t now_us) {
    const net::PeerSendStats ps = m_net->peerStats(link.peer);
    uint64_t sent_frames = 0, sent_bytes = 0;
    {
        std::lock_guard lock(m_links_mutex);
        sent_frames = link.sent_frames;
        sent_bytes = link.sent_bytes;
    }
    if (link.window_start_us == 0) {
        link.window_start_us = now_us;
        return;
    }
    const net::LinkReport r = linkReport(link, now_us, ps, sent_frames);
    const net::QualityDecision& d = link.adaptive.update(r);
    recordWindow(link, r, d, applyDecision(link, d));
    link.window_start_us = now_us;
    link.prev_bytes_sent = ps.frame_bytes_sent;
    link.prev_frames_sent = sent_frames;
    link.prev_sent_bytes = sent_bytes;
    link.prev_slices_sent = ps.frame_packets_sent;
    link.prev_superseded = ps.pacer_superseded;
    link.prev_padding_bytes = ps.padding_bytes_sent;
    link.prev_summaries = link.summaries;
    link.frames_offered = 0;
    link.frames_submitted = 0;
}

}  // namespace lantern::session
