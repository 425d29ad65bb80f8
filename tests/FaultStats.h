// FaultStats: what a fault case's telemetry says (records: runtime/telemetry/README.md).
// The same definitions as tools/faults.sh's report (tools/README.md):
// - a peer's *presents* are its shown `peer_frame` records ordered by `presented_us` (the
//   first present of that frame); *slices shown* sums their `slices` (received) less the
//   peer's `decode` drops (received but not decodable, e.g. `no_tables`: a slice of a new
//   quality level that came before its tables);
// - *slices sent* to a peer sums the host's `host_stream_frame.slices` for that peer's
//   `conn` (the host's `peer_joined` record maps name → conn), counting only frame ids
//   from the peer's first to its last `peer_frame`: frames sent before it listened or
//   after it left are not the link's fault;
// - a *stall* is the longest gap between two presents; *out of order* counts presents whose
//   frame id is not above the previous present's.
// Contract: pure functions of files already written (the processes have exited).
#pragma once

#include <algorithm>
#include <map>
#include <string>
#include <vector>

#include "SessionTestUtil.h"

namespace lantern::test {

struct PeerRun {
    std::string name;
    fs::path file;
    std::vector<nlohmann::json> lines;
    std::vector<std::pair<uint64_t, uint32_t>> presents;  // (presented_us, frame)
    uint64_t slices_shown = 0, frames_shown = 0, frames_complete = 0, decode_dropped = 0;
    uint32_t first_frame = UINT32_MAX, last_frame = 0;
    std::vector<double> input_to_photon_ms, rtt_ms;
    std::map<std::string, uint64_t> drops;  // "stage/reason" → count
    double seconds = 0;                     // peer_exit.seconds
};

struct HostRun {
    fs::path file;
    std::vector<nlohmann::json> lines;
    std::map<std::string, uint64_t> conn_of;  // peer name → conn
    std::map<std::string, uint64_t> drops;
};

inline double percentileOf(std::vector<double> v, double p) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    const double rank = p / 100.0 * double(v.size() - 1);
    const size_t lo = size_t(rank);
    const size_t hi = std::min(lo + 1, v.size() - 1);
    return v[lo] + (v[hi] - v[lo]) * (rank - double(lo));
}

inline void addDrop(std::map<std::string, uint64_t>& drops, const nlohmann::json& r) {
    drops[r.value("stage", "?") + "/" + r.value("reason", "?")] += r.value("count", 1ull);
}

inline PeerRun readPeer(const fs::path& file) {
    PeerRun p;
    p.file = file;
    p.lines = readJsonl(file);
    for (const auto& r : p.lines) {
        const std::string kind = r.value("kind", "");
        if (kind == "role" && p.name.empty()) {
            p.name = r.value("name", "");
        } else if (kind == "peer_frame") {
            const uint32_t frame = r.value("frame", 0u);
            p.first_frame = std::min(p.first_frame, frame);
            p.last_frame = std::max(p.last_frame, frame);
            if (r.value("shown", 0) != 1) continue;
            p.presents.push_back({r.value("presented_us", 0ull), frame});
            p.slices_shown += r.value("slices", 0ull);
            p.frames_shown += 1;
            const uint64_t slice_count = r.value("slice_count", 0ull);
            p.frames_complete += slice_count != 0 && r.value("slices", 0ull) == slice_count;
            const double ito = r.value("input_to_photon_ms", -1.0);
            if (ito >= 0) p.input_to_photon_ms.push_back(ito);
        } else if (kind == "net") {
            if (r.contains("rtt_ms") && r["rtt_ms"].is_number() && r["rtt_ms"].get<double>() > 0)
                p.rtt_ms.push_back(r["rtt_ms"].get<double>());
        } else if (kind == "drop") {
            addDrop(p.drops, r);
            if (r.value("stage", "") == "decode") p.decode_dropped += r.value("count", 1ull);
        } else if (kind == "peer_exit") {
            p.seconds = r.value("seconds", 0.0);
        }
    }
    p.slices_shown -= std::min(p.slices_shown, p.decode_dropped);
    std::sort(p.presents.begin(), p.presents.end());
    return p;
}

inline HostRun readHost(const fs::path& file) {
    HostRun h;
    h.file = file;
    h.lines = readJsonl(file);
    for (const auto& r : h.lines) {
        const std::string kind = r.value("kind", "");
        if (kind == "peer_joined") h.conn_of[r.value("name", "")] = r.value("conn", 0ull);
        if (kind == "drop") addDrop(h.drops, r);
    }
    return h;
}

// Every peer's telemetry in `dir`, and the one host's.
inline std::vector<PeerRun> readPeers(const fs::path& dir) {
    std::vector<PeerRun> out;
    for (const auto& f : telemetryFiles(dir, "peer")) out.push_back(readPeer(f));
    std::sort(out.begin(), out.end(),
              [](const PeerRun& a, const PeerRun& b) { return a.name < b.name; });
    return out;
}
inline HostRun readOnlyHost(const fs::path& dir) {
    const auto files = telemetryFiles(dir, "host");
    REQUIRE_MESSAGE(files.size() == 1, "host telemetry files in " << dir.string());
    return readHost(files[0]);
}

inline uint64_t slicesSent(const HostRun& h, const PeerRun& p) {
    const auto conn = h.conn_of.find(p.name);
    if (conn == h.conn_of.end()) return 0;
    uint64_t sent = 0;
    for (const auto& r : records(h.lines, "host_stream_frame")) {
        const uint32_t frame = r.value("frame", 0u);
        if (r.value("conn", 0ull) == conn->second && frame >= p.first_frame &&
            frame <= p.last_frame)
            sent += r.value("slices", 0ull);
    }
    return sent;
}

inline double longestGapSeconds(const PeerRun& p) {
    if (p.presents.size() < 2) return 1e9;
    uint64_t gap = 0;
    for (size_t i = 1; i < p.presents.size(); ++i)
        gap = std::max(gap, p.presents[i].first - p.presents[i - 1].first);
    return double(gap) / 1e6;
}

inline size_t outOfOrder(const PeerRun& p) {
    size_t n = 0;
    for (size_t i = 1; i < p.presents.size(); ++i)
        if (p.presents[i].second <= p.presents[i - 1].second) ++n;
    return n;
}

// The host's `net` records for one conn: (t_us, kbps_sent).
inline std::vector<std::pair<uint64_t, double>> sentRate(const HostRun& h, uint64_t conn) {
    std::vector<std::pair<uint64_t, double>> out;
    for (const auto& r : records(h.lines, "net"))
        if (r.value("conn", 0ull) == conn && r.contains("kbps_sent"))
            out.push_back({r["t_us"].get<uint64_t>(), r["kbps_sent"].get<double>()});
    return out;
}

// What a streamed frame looked like: JPEG quality times its pixel share (scale²).
inline double frameLevel(const nlohmann::json& r) {
    const double s = r.value("scale", 1.0);
    return r.value("quality", 0.0) * s * s;
}

// Mean frameLevel of the host's frames for `conn` with t_us in [from, to).
inline double meanLevel(const HostRun& h, uint64_t conn, uint64_t from, uint64_t to,
                        int* count = nullptr) {
    double sum = 0;
    int n = 0;
    for (const auto& r : records(h.lines, "host_stream_frame")) {
        const uint64_t t = r["t_us"].get<uint64_t>();
        if (r.value("conn", 0ull) != conn || t < from || t >= to) continue;
        sum += frameLevel(r);
        ++n;
    }
    if (count) *count = n;
    return n ? sum / n : 0.0;
}

// Seconds from `from_us` to the first controller decision (`quality` record) for `conn`
// whose quality × scale² reaches `level`; a negative value if none did.
inline double secondsToLevel(const HostRun& h, uint64_t conn, uint64_t from_us, double level) {
    for (const auto& r : records(h.lines, "quality")) {
        const uint64_t t = r["t_us"].get<uint64_t>();
        if (r.value("conn", 0ull) == conn && t >= from_us && frameLevel(r) >= level)
            return double(t - from_us) / 1e6;
    }
    return -1.0;
}

}  // namespace lantern::test
