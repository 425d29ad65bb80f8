// HostSession::Link: what the host knows about one connected thin peer. Private to
// HostSession's .cpp files. Threads: the main thread owns every field; the stream sender
// reads peer/view/welcomed and reads-writes tables_sent and the sent_* counters, all under
// HostSession::m_links_mutex (which the main thread also takes when it changes a link's
// membership or those fields).
#pragma once

#include <array>
#include <string>
#include <utility>
#include <vector>

#include "session/HostSession.h"

namespace lantern::session {

struct HostSession::Link {
    net::PeerId peer = 0;
    std::string address;
    bool welcomed = false;
    bool said_bye = false;
    game::PlayerId player = game::kNoPlayer;  // local player 0's (players[0])
    uint8_t view = 0;                         // local player 0's (views[0])
    // Every local player of the connection (a split-screen peer brings up to 4), in
    // local-index order, and each one's FrameSlice view id: one stream per view.
    std::vector<game::PlayerId> players;
    std::vector<uint8_t> views;
    uint64_t forged_inputs = 0;  // Inputs naming a local index this connection does not have
    uint64_t machine_id = 0;     // from its Hello
    uint32_t host_score = 0;
    bool handover_done = false;
    net::DropCounters drops;
    net::ClockSync clock;
    net::PingTracker pings;  // only a Pong for one of these becomes a clock sample
    uint32_t rtt_us = 0;
    net::TelemetrySummary summary;
    uint64_t summaries = 0;
    uint64_t inputs = 0;
    // Stream settings, chosen by the adaptive controller (main thread).
    net::AdaptiveQuality adaptive;
    int quality = 75;
    float scale = 1.0f;
    float fps_cap = 60.0f;
    uint64_t last_submit_us = 0;  // the newest submit of any of its views
    std::array<uint64_t, net::kMaxLocalPlayers> view_submit_us{};  // per local player: fps cap
    // Counters for the controller's window (main thread).
    uint32_t frames_offered = 0;
    uint32_t frames_submitted = 0;
    uint64_t window_start_us = 0;
    uint64_t prev_bytes_sent = 0, prev_frames_sent = 0, prev_slices_sent = 0;
    uint64_t prev_superseded = 0, prev_sent_bytes = 0, prev_summaries = 0;
    uint64_t prev_padding_bytes = 0;  // NetThread padding bytes at the window start
    uint64_t carried_superseded = 0;  // pacer drops the peer has not reported on yet
    // Sender thread, under m_links_mutex.
    std::array<bool, 101> tables_sent{};
    uint64_t sent_frames = 0, sent_slices = 0, sent_bytes = 0;
    // Per-frame rate control: the last frame's bytes and the quality it was encoded at,
    // and every frame's (bytes, quality) since the controller's last window.
    uint64_t last_frame_bytes = 0;
    uint32_t last_frame_id = 0;
    int last_frame_quality = 0;
    std::vector<std::pair<uint32_t, int>> window_frames;
    // Main thread: the controller's budget and the per-frame trim on its quality.
    double budget_Bps = 0.0;  // 0: no budget yet (first window)
    int trim = 0;
};

net::AdaptiveConfig adaptiveConfig(uint32_t max_kbps, uint32_t width, uint32_t height);
void recordSummary(telemetry::TelemetrySink* sink, const HostSession::Link& link);

}  // namespace lantern::session
