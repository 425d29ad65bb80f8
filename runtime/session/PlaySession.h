// PlaySession: `lantern play` (DESIGN §1, §6): one process that finds its session's peers,
// takes part in the election, then hosts or joins, and changes role without restarting
// when the session changes: a host that is lost is replaced by the next in line (which
// restores the last snapshot and adopts every player), a host that loses a split heal
// hands its players over and joins the winner, a peer whose link blips reconnects with
// its token. One window (an SDL 2D window in both roles: a host's own views are read back
// and drawn into it, so a role change keeps the window and the player's view goes on),
// one telemetry file with a `role` record at each change and `migration` records for a
// host loss, one score frozen for the process's life.
//
// Threads: everything here runs on the main thread (SDL, the election, the game); the
// roles bring their own threads (net thread, encoder pool, decode worker), and WarmHost
// builds a standby host on a helper thread. Time: the steady clock, read here and passed
// in to the election and the sessions.
// Files: PlaySession.cpp (the loop, start, end, decisions, records), PlayHost.cpp (the
// host role), PlayPeer.cpp (the peer role and host loss).
#pragma once

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "image/Image.h"
#include "net/DiscoverySocket.h"
#include "platform/InputRouter.h"
#include "platform/PeerWindow.h"
#include "session/Discovery.h"
#include "session/GameHost.h"
#include "session/HostScore.h"
#include "session/HostSession.h"
#include "session/Migration.h"
#include "session/PeerSession.h"
#include "session/WarmHost.h"
#include "telemetry/TelemetrySink.h"

namespace lantern::session {

struct PlayDesc {
    std::string session = "lantern";  // only peers of this session count
    std::string name = "player";      // shown to others (beacons, Hello, HUD)
    std::string pin;                  // the session's PIN ("": open); never in beacons
    uint32_t local_players = 1;
    bool headless = false;
    bool bot = false;
    uint64_t bot_seed = 1;
    double seconds = 0.0;    // 0: until the window closes or Ctrl-C; counted from the start
    uint32_t frames = 0;     // 0: no limit; frames shown (as host or as peer)
    std::string screenshot;  // the last picture shown, at exit
    std::filesystem::path telemetry_dir = ".";
    net::DiscoveryConfig discovery;  // port and interfaces (empty: every broadcast one)
    // How long to listen before the vote, counted from the first beacon sent (not from the
    // process start: the host score and the window may take a while before that).
    uint64_t discovery_window_us = net::kDiscoveryWindowUs;
    uint16_t port = net::kDefaultPort;  // ENet port when hosting; 0: a free one
    std::optional<uint32_t> score_override;
    std::optional<tier::Tier> forced_tier;  // --tier NAME: hosting at it (else calibrated)
    uint32_t width = 1280, height = 720;    // the window; also the largest view hosted
    uint32_t fps = 60;                      // host frame-rate cap
    GameHostDesc game;                      // device, renderer options, content
    // Test hook: beacons from these display names are not heard for `deaf_seconds`.
    std::vector<std::string> deaf_to;
    double deaf_seconds = 0.0;
};

// The exit code: 0 after a normal end, 1 if it could not start or was refused, 3 if
// Vulkan validation reported errors while hosting, 4 if the host refused this machine's
// PIN (another PIN, or a PIN against an open session, or none against a PIN session).
int runPlay(const PlayDesc& desc, const std::atomic<bool>& stop);

class PlaySession {
public:
    PlaySession(const PlayDesc& desc, const std::atomic<bool>& stop);
    ~PlaySession();
    int run();

private:
    // Preparing: elected, the host's game still being built (WarmHost) while the loop goes
    // on beaconing, so that the session does not take a host that is busy loading for lost.
    enum class Role : uint8_t { Discovering, Electing, Preparing, Host, Peer };
    struct Migration {
        bool active = false;
        bool elected = false;
        uint64_t old_host = 0;
        uint64_t detect_us = 0, last_packet_us = 0, last_frame_us = 0;
        std::string how;
    };

    // PlaySession.cpp
    bool start();
    void finish();
    void act(const net::Decision& d, uint64_t now_us);
    void idleStep(uint64_t now_us);
    void checkLimits(uint64_t now_us);
    void maybeWarm(uint64_t now_us);
    GameHostDesc gameDesc() const;
    void recordRole(const char* to, const std::string& reason, uint64_t now_us);
    void beginMigration(const char* how, uint64_t now_us);
    void migrationFirstFrame(const char* role, uint64_t now_us);
    void framesShown(uint64_t count, const char* role, uint64_t now_us);
    std::string hex(uint64_t id) const;
    uint64_t now() const;
    // PlayHost.cpp
    void becomeHost(const net::Decision& d, uint64_t now_us);
    void finishBecomingHost(uint64_t now_us);
    bool obtainGame();
    void restoreGame(uint64_t now_us, std::vector<AdoptedSeat>& adopted);
    void freshPlayers();
    void hostStep(uint64_t now_us);
    void onHostFrame(const render::CompletedFrame& frame);
    void stepDown(const net::Decision& d, uint64_t now_us);
    net::Handover handoverOf() const;
    void stopHosting(bool hand_over, uint64_t now_us);
    // PlayPeer.cpp
    void followHost(const net::Decision& d, uint64_t now_us);
    bool connectPeer(uint64_t now_us);
    void closePeer();
    void peerStep(const platform::PeerWindowEvents& events, uint64_t now_us);
    void onPeerEnd(uint64_t now_us);

    const PlayDesc m_desc;
    const std::atomic<bool>& m_stop;
    uint64_t m_machine_id = 0;
    uint64_t m_start_us = 0;
    uint16_t m_port = 0;
    std::unique_ptr<telemetry::TelemetrySink> m_sink;
    HostScore m_score;
    std::unique_ptr<Discovery> m_discovery;
    std::unique_ptr<platform::PeerWindow> m_window;
    std::unique_ptr<platform::InputRouter> m_input;
    Role m_role = Role::Discovering;
    uint64_t m_acted_generation = 0;
    uint64_t m_last_poll_us = 0, m_last_progress_us = 0;
    bool m_done = false;
    int m_exit = 0;
    uint64_t m_frames_shown = 0;
    uint64_t m_first_frame_us = 0;  // when the loop first saw a frame shown
    // Host role.
    WarmHost m_warm;
    uint64_t m_warm_started_us = 0;
    bool m_warm_noted = false;
    std::unique_ptr<GameHost> m_game;
    std::unique_ptr<HostSession> m_host;
    uint64_t m_next_frame_us = 0, m_last_frame_us = 0;
    Image8 m_composed;
    net::Decision m_host_decision;  // Preparing: the decision being carried out
    bool m_restore_pending = false;
    bool m_validation_errors = false;
    // Peer role.
    std::unique_ptr<PeerSession> m_peer;
    uint64_t m_peer_host = 0;
    std::string m_peer_address;
    uint16_t m_peer_port = 0;
    uint64_t m_connect_since_us = 0;
    bool m_peer_noted = false;
    uint64_t m_peer_presents = 0;                   // of the current connection, already counted
    std::map<uint64_t, net::RejoinToken> m_tokens;  // by host: the token its Welcome gave
    std::optional<net::RejoinToken> m_last_token;   // from the host this peer played on last
    std::optional<net::Handover> m_pending_handover;
    MigrationMemory m_memory;
    Migration m_migration;
};

}  // namespace lantern::session
