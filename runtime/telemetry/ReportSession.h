// ReportSession: host and peer telemetry files joined into one stream of frames per thin
// peer, on one time axis, with the numbers a person reads (DESIGN §8, README "Report").
//
// Contract: pure functions on values, any thread. joinSession() matches each peer file to
// a host file's connection and joins their records by frame id; summarize() and
// formatSummary() reduce the result. Nothing is guessed: a stage whose record is missing
// (no host file given, an older file) is NaN, left out of means and percentiles, and
// printed as "-".
//
// Joins (README.md, "Join keys"):
//  - peer file ↔ host connection: the host's `peer_joined` (`conn`, `player`, `name`)
//    against the peer's `welcome.player` and `role.name`; among several host files the one
//    whose `host_stream_frame`s for that connection share the most frame ids wins. A peer
//    that rejoined (a new `conn`, the same player) keeps every connection it had.
//  - frames: `peer_frame.frame` = `host_stream_frame.frame` (with that `conn`) =
//    `host_frame.frame` = `host_view_frame.frame`.
//  - time: a peer's clock is put on its host's through the median of its `net.offset_us`
//    (host − peer); 0 s is the host file's first record (the peer file's, without a host).
//  - a connection no peer file matches is kept, from the host side only (frames sent).
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "telemetry/Report.h"

namespace lantern::telemetry {

// The latency of one frame, in the order its pixels travel.
enum class Stage {
    SimRecord,   // host: simulation + CPU record (host_frame + host_view_frame.record_ms)
    GpuRender,   // host: GPU timestamps of the whole frame, less its views' readback
    Readback,    // host: GPU copy to host memory (mean over views) + copy out of the ring
    QueueWait,   // host: encoder queue (submit → encode start)
    Encode,      // host: JPEG encode (with queue wait included when only the peer says)
    Send,        // host: handing the slices to the net thread
    Network,     // host send → first slice on the peer (clock offset applied)
    Reassembly,  // first → last slice
    Decode,      // peer: JPEG decode
    Present,     // peer: what is left of `age_ms` until the present that showed it
};
constexpr size_t kStageCount = 10;
// "host sim/record", "GPU render", ... in Stage order.
extern const std::array<const char*, kStageCount> kStageNames;

struct JoinedFrame {
    uint64_t frame = 0;
    double t_s = kNotMeasured;  // session seconds: its present, else when it was recorded
    bool from_peer = false;     // a peer_frame exists (else: host side only)
    bool from_host = false;     // a host_stream_frame exists
    bool shown = false, complete = false;
    uint32_t slices = 0, slice_count = 0;
    double bytes = kNotMeasured, quality = kNotMeasured, scale = kNotMeasured;
    double width = kNotMeasured, height = kNotMeasured;
    double input_to_photon_ms = kNotMeasured;
    double age_ms = kNotMeasured;          // host readback done → present of its last slice
    double first_shown_ms = kNotMeasured;  // host readback done → its first present
    double cpu_busy_ms = kNotMeasured;     // host CPU: sim + record
    double gpu_time_ms = kNotMeasured;     // host GPU, first to last timestamp
    // Between this shown frame's present and the previous shown frame's (frame time), and
    // until the next one's (how long it stayed on screen); NaN for the first/last.
    double ms_between_presents = kNotMeasured, displayed_ms = kNotMeasured;
    std::array<double, kStageCount> stage_ms{};
};

struct SessionEvent {
    double t_s = 0.0;
    std::string kind;  // quality, tier, role, migration
    std::string who;   // the peer it is about, or "host"
    std::string text;
    double quality = kNotMeasured, scale = kNotMeasured;
};

using DropKey = std::pair<std::string, std::string>;  // stage, reason

struct PeerStream {
    std::string name;     // the peer's name, else "conn N"
    std::string peer_id;  // its 16 hex digits (empty from the host side only)
    std::vector<uint64_t> conns;
    std::string peer_file, host_file;
    std::vector<JoinedFrame> frames;  // by time
    std::map<DropKey, uint64_t> peer_drops, host_drops;
    std::vector<SessionEvent> events;  // changes that concern this peer, by time
};

struct Session {
    std::vector<PeerStream> peers;
    std::vector<SessionEvent> events;         // every change, by time (tier, role, ...)
    std::map<DropKey, uint64_t> other_drops;  // host drops tied to no connection we show
    double duration_s = 0.0;                  // the last frame's time
};

Session joinSession(const Report& report);

// One set of order statistics (Report.h definitions); n = 0 when nothing was measured.
struct Stats {
    size_t n = 0;
    double p50 = kNotMeasured, p95 = kNotMeasured, p99 = kNotMeasured;
    double mean = kNotMeasured, max = kNotMeasured;
};
Stats stats(std::vector<double> values);

struct PeerReport {
    std::string name;
    uint64_t frames = 0, shown = 0, complete = 0, partial = 0, never_shown = 0;
    double seconds = 0.0;                // first to last present
    double fps = kNotMeasured;           // (shown − 1) / seconds
    double low_1pct_fps = kNotMeasured;  // 1000 / mean of the worst 1 % frame times
    Stats frame_time_ms, input_to_photon_ms, age_ms, bytes;
    std::array<Stats, kStageCount> stages;
    uint64_t drops = 0;  // Σ count, both sides
};
PeerReport summarize(const PeerStream& peer);

// The text `lantern report` and `lantern demo` print: a row per peer, then per peer the
// stages, drops by side/stage/reason and changes.
std::string formatSummary(const Session& session);

// One row per frame per peer; PresentMon's column names where a field means the same
// (README.md, "CSV").
std::string renderCsv(const Session& session);

// The page: summary, plots (ReportPlots.h), tables. Self-contained: no scripts, fonts,
// styles or images from anywhere.
std::string renderSessionHtml(const Report& report, const Session& session);

}  // namespace lantern::telemetry
