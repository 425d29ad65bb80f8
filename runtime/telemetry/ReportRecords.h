// ReportRecords: the records of one telemetry file that the per-peer report joins, kept
// as small typed structs rather than JSON (a soak's files hold ~10^5 frame records).
//
// Contract: plain values filled by loadReport() (Report.h), one FileRecords per file, in
// the order the files were given. Times are the file's own monotonic µs (only comparable
// within one file; ReportSession maps them onto the host's clock). A numeric field that a
// record lacks, writes as null, or (for input-to-photon and age) writes as -1 because it
// was not measured, is NaN here: "not measured" must never be averaged as 0.
#pragma once

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

namespace lantern::telemetry {

constexpr double kNotMeasured = std::numeric_limits<double>::quiet_NaN();
inline bool measured(double v) {
    return !std::isnan(v);
}

// `peer_frame`: one frame on a thin peer, once closed (README.md, "Record schema").
struct PeerFrameRecord {
    uint64_t t_us = 0;
    uint64_t frame = 0;
    uint64_t presented_us = 0;  // 0 = never shown
    bool complete = false;
    bool shown = false;
    uint32_t slices = 0, slice_count = 0;
    double bytes = kNotMeasured, quality = kNotMeasured;
    double width = kNotMeasured, height = kNotMeasured;
    double host_copy_ms = kNotMeasured, host_encode_ms = kNotMeasured;
    double host_send_ms = kNotMeasured, network_ms = kNotMeasured;
    double reassembly_ms = kNotMeasured, decode_ms = kNotMeasured;
    double decoded_ms = kNotMeasured;  // last slice received → its frame's last slice decoded
    double age_ms = kNotMeasured, first_shown_ms = kNotMeasured;
    double input_to_photon_ms = kNotMeasured;
};

// `host_stream_frame`: one view frame queued for one connection.
struct HostStreamRecord {
    uint64_t t_us = 0;
    uint64_t frame = 0;
    uint64_t conn = 0;
    double bytes = kNotMeasured, quality = kNotMeasured, scale = kNotMeasured;
    double width = kNotMeasured, height = kNotMeasured, slices = kNotMeasured;
    double copy_ms = kNotMeasured, queue_wait_ms = kNotMeasured;
    double encode_ms = kNotMeasured, send_ms = kNotMeasured;
};

// `host_frame` and that frame's `host_view_frame`s, folded per frame id: the view index
// of host_view_frame is the render request's, which no record ties to a connection, so
// per-view figures are averaged over the frame's views.
struct HostFrameRecord {
    double sim_and_record_ms = kNotMeasured;  // host_frame
    double record_ms = kNotMeasured;          // host_view_frame (CPU record of the frame)
    double gpu_frame_ms = kNotMeasured;       // first to last GPU timestamp, all views
    double gpu_readback_sum_ms = 0.0;         // Σ over views of gpu_readback_ms
    uint32_t views = 0;                       // host_view_frame records seen
};

// `drop`, aggregated by DropLog: `count` drops (1 for an older record without it).
struct DropRecord {
    uint64_t t_us = 0;
    std::string stage, reason;
    uint64_t conn = 0;  // 0 = none (peer files, host drops not tied to a connection)
    uint64_t count = 1;
};

// A change a person wants marked on the time axis: `quality` (the controller's decision
// for `conn`), `tier`, a `role` record after a file's first, `migration`. Text is made
// from the record's own fields, so kinds other engineers add read sensibly as they are.
struct ChangeRecord {
    uint64_t t_us = 0;
    std::string kind;
    uint64_t conn = 0;  // 0 = not about one connection
    std::string text;
    double quality = kNotMeasured, scale = kNotMeasured, fps_cap = kNotMeasured;
};

// `peer_joined`: who a host connection is.
struct SeatRecord {
    uint64_t conn = 0;
    uint64_t player = 0;
    std::string name;
};

struct FileRecords {
    std::filesystem::path path;
    std::string first_role;  // role of the first record: "host", "peer", "local"
    std::string peer_id;     // the writer's `peer`
    std::string name;        // a peer's `role.name`
    uint64_t player = 0;     // a peer's `welcome.player`
    uint64_t first_t_us = UINT64_MAX;
    bool seen_role_record = false;
    std::vector<PeerFrameRecord> peer_frames;
    std::vector<HostStreamRecord> host_streams;
    std::map<uint64_t, HostFrameRecord> host_frames;  // frame id →
    std::vector<DropRecord> drops;
    std::vector<ChangeRecord> changes;
    std::vector<SeatRecord> seats;
    std::vector<double> clock_offsets_us;  // a peer's `net.offset_us` (host − peer)

    bool isHost() const { return !host_streams.empty() || !seats.empty(); }
    bool isPeer() const { return !peer_frames.empty(); }
};

}  // namespace lantern::telemetry
