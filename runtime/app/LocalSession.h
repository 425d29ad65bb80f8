// LocalSession: one host and N thin peers as separate `lantern` processes on loopback
// (`lantern demo`, `lantern bench --stream`), and what their telemetry files say at the
// end. Contract: main thread; starts children with posix_spawn from /proc/self/exe,
// their output goes to <out>/host.log and <out>/peerK.log; waits for the peers, then
// stops the host with SIGINT (it says Bye and flushes). No child outlives the call.
#pragma once

#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "core/Result.h"

namespace lantern::app {

struct LocalSessionDesc {
    uint32_t peers = 2;
    double seconds = 10.0;
    bool headless = true;
    std::filesystem::path out_dir;
    uint32_t width = 640, height = 360;
    uint32_t max_kbps = 0;
    std::vector<std::string> host_args;  // extra flags for `lantern host`
};

struct PeerSummary {
    std::string name;
    std::filesystem::path telemetry;
    std::filesystem::path log;
    int exit_code = -1;
    uint64_t frames_shown = 0, frames_complete = 0, frames_partial = 0, frames_dropped = 0;
    double seconds = 0.0;
    std::vector<double> input_to_photon_ms, age_ms, bytes, decode_ms;
    // Every numeric field of the shown peer_frame records by name (quality, host_encode_ms,
    // network_ms, ...), for `bench --stream`'s breakdown.
    std::map<std::string, std::vector<double>> shown_fields;
    std::map<std::string, uint64_t> drops;  // "stage/reason" → count
};

struct LocalSessionResult {
    uint16_t port = 0;  // the host binds port 0; this is the one its log reported
    std::filesystem::path host_telemetry, host_log;
    int host_exit_code = -1;
    std::vector<PeerSummary> peers;
    std::map<std::string, uint64_t> host_drops;
    std::vector<double> host_bytes_per_frame, host_encode_ms;
    // Every numeric field of the host_stream_frame records by name (slices, quality, ...).
    std::map<std::string, std::vector<double>> host_stream_fields;
};

Result<LocalSessionResult> runLocalSession(const LocalSessionDesc& desc);
// The table `lantern demo` prints: one row per peer.
std::string formatSessionTable(const LocalSessionResult& result);

}  // namespace lantern::app
