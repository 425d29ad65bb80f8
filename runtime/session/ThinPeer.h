// ThinPeer: `lantern join` (DESIGN §4). Connects to a host, sends Hello with its window
// size, then: SDL input → Input messages (sequence, peer time, last 4 repeated) at 60 Hz
// and on change; FrameSlices → FrameAssembler (drop what a newer frame already covers) →
// DecodeWorker → streaming texture → present; Ping/Pong for RTT and clock offset;
// TelemetrySummary to the host twice a second; F3 overlay; Bye on close or Ctrl-C.
// It never creates a Vulkan instance and links nothing that would load libvulkan.
//
// Threads: run() is the main thread (SDL, net events, present); the net thread owns ENet;
// the decode worker owns libjpeg; the telemetry writer owns the file.
// Time: one clock for everything, steady µs plus an optional injected skew (tests check
// that the ping/pong offset finds it).
#pragma once

#include <array>
#include <atomic>
#include <filesystem>
#include <optional>
#include <string>

#include "net/Messages.h"

namespace lantern::session {

struct ThinPeerDesc {
    std::string host = "127.0.0.1";
    uint16_t port = net::kDefaultPort;
    std::string name = "peer";
    uint32_t width = 640, height = 360;
    bool headless = false;
    bool bot = false;       // scripted input instead of devices
    uint64_t bot_seed = 1;  // local player i's bot: bot_seed + i
    // Players on this peer (split-screen across machines, 1-4): one connection, one view
    // each, laid out in the window like local split-screen; names "name", "name 2", ...
    uint32_t local_players = 1;
    double seconds = 0.0;  // 0: until the window closes or Ctrl-C
    std::filesystem::path telemetry_dir = ".";
    std::string dump_dir;       // tests: PNGs of frames shown whole
    double turn_at = -1.0;      // tests: no input except one 90° turn this long after Welcome
    int64_t clock_skew_us = 0;  // tests: this process's clock runs this far ahead
    std::optional<net::RejoinToken> rejoin_token;
    std::string screenshot;  // the last presented frame, at exit
    bool overlay = false;    // F3 overlay shown from the start
    // `lantern play`: who this peer is to the host (Hello) and to the election.
    uint64_t machine_id = 0;  // 0: a random one (`lantern join`)
    uint32_t host_score = 0;
    double welcome_timeout_s = 5.0;
    std::optional<net::Handover> handover;  // sent right after the Welcome (split heal)
    bool record_role = true;                // write the `role` record at start (join)
    // Session security (net/SecureLink.h): the host's PIN ("" : an open session) and the
    // session this peer expects ("": whichever the host names, `lantern join`).
    std::string pin;
    std::string session;
    // Decode threads per view (stream::DecodeWorker): 0 its default, 1 one thread (the
    // bench's side-by-side serial run, LANTERN_STREAM_SERIAL=1).
    uint32_t decode_threads = 0;
};

// `lantern join`: one connection, its own window and telemetry file. Returns the process
// exit code: 0 after a clean session, 1 if the host refused or could not be reached, 2 for
// bad arguments (checked by the command), 3 if the host vanished.
int runThinPeer(const ThinPeerDesc& desc, const std::atomic<bool>& stop);
// A random non-zero 64-bit id (a machine id for discovery and Hello).
uint64_t randomMachineId();

std::string tokenToHex(const net::RejoinToken& token);
std::optional<net::RejoinToken> tokenFromHex(const std::string& hex);

}  // namespace lantern::session
