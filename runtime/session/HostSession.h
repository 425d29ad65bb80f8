// HostSession: the host's side of thin peers (DESIGN §3, §5, §9). It owns the net
// thread, the seat table, the encoder pool and the stream sender, and plugs into a
// GameHost: pump() handles what the peers said, remoteViews() tells the game which
// thin-peer views to draw this frame, and onFrameComplete() hands each finished remote
// view to the encoder pool. It never waits on encode or network: the newest frame
// replaces a waiting one, and every skip is a telemetry `drop` with its stage and reason
// (aggregated per second: telemetry/DropLog.h). Strangers (net/ConnectionGuard.h): more
// ENet slots than seats, a Hello deadline, a per-address cap on silent connections, and
// peers that flood or send junk past a limit are disconnected, each logged with its reason.
// Migration (net/PROTOCOL.md "Migration", HostMigration.cpp): every 500 ms the Roster (every
// player, the host's own too) and a game snapshot go to every peer, the seat tokens to the
// standby only; a restored game's players get parked seats (adoptSeats) that their
// machines take back with the old host's tokens; a Handover from a host that stepped down
// moves its players here with their scores; a Hello with the token of a seat whose old
// connection is still held takes that seat over.
//
// Threads: pump(), remoteViews(), onFrameComplete() and the destructor run on the main
// thread (the one that drives the GameHost). The net thread owns ENet; the encoder pool
// has its own workers; the stream sender thread turns encoded frames into FrameSlices and
// queues them on the net thread. The links table is shared by main and sender threads
// under m_links_mutex (held only for lookups, never across encode or send).
// Lifetime: borrows the GameHost (must outlive the session). The destructor says Bye
// (HostShutdown) to every peer, stops the sender and the pool and flushes telemetry.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <span>
#include <string>
#include <thread>
#include <vector>

#include "net/AdaptiveQuality.h"
#include "net/ClockSync.h"
#include "net/ConnectionGuard.h"
#include "net/NetThread.h"
#include "net/SeatTable.h"
#include "net/Wire.h"
#include "session/GameHost.h"
#include "session/TierCalibration.h"
#include "session/TierInPlay.h"
#include "stream/EncoderPool.h"
#include "telemetry/DropLog.h"
#include "tier/TierPolicy.h"

namespace lantern::session {

struct HostSessionDesc {
    std::string bind = "0.0.0.0";
    uint16_t port = net::kDefaultPort;  // 0: any free port (tests), read back with port()
    uint32_t max_peers = 8;
    uint32_t max_kbps = 0;         // per peer; 0: no hard cap, the link decides
    uint32_t encoder_workers = 0;  // 0: cores - 1, at least 1
    // Parts one frame may be split into across idle encoder workers (EncoderPoolDesc):
    // 0 the pool's default, 1 never split (LANTERN_STREAM_SERIAL=1, for benches).
    uint32_t encoder_max_parts = 0;
    std::string dump_dir;     // tests: PNGs of remote views' readbacks
    uint32_t dump_every = 0;  // every n-th frame id (0: off)
    uint64_t machine_id = 1;  // this host's discovery id: its own players in the Roster
    // Split heal: whether a Handover from this machine id may be applied (it beaconed as a
    // host of the session lately). Empty: never.
    std::function<bool(uint64_t machine_id)> accept_handover;
    std::string role_reason;  // for the `role` record: why this process hosts
    uint32_t term = 0;
    bool record_role = true;  // false: the owner writes the `role` record (lantern play)
    // The tier (DESIGN §7): calibrated (or cached) at start, before the host listens.
    bool calibrate_tier = true;             // --no-calibration: raster, not measured
    std::optional<tier::Tier> forced_tier;  // --tier NAME
    // Calibrated ahead (play's WarmHost, on its helper thread): used instead of calibrating
    // here, so that a host taking over renders no calibration frames mid-game.
    std::optional<TierCalibrationOutcome> calibration;
    // Session security (net/SecureLink.h): with a PIN every peer runs the key exchange and
    // every packet is sealed; without one the session is open (said once, see announce).
    std::string pin;
    std::string session;            // the session name bound into the key exchange (play's)
    bool announce_security = true;  // false: the owner says "open" / "PIN" once (play)
};

// A restored player whose machine is not connected yet (HostSession::adoptSeats).
struct AdoptedSeat {
    game::PlayerId player = game::kNoPlayer;
    std::string name;
    net::RejoinToken token{};
    uint64_t machine_id = 0;
};

class HostSession {
public:
    static Result<std::unique_ptr<HostSession>> create(GameHost& game, const HostSessionDesc& desc);
    ~HostSession();
    HostSession(const HostSession&) = delete;
    HostSession& operator=(const HostSession&) = delete;

    uint16_t port() const { return m_net->port(); }
    // Net events, parking and expiry, pings, roster, adaptive quality. Main thread.
    void pump(uint64_t now_us);
    std::span<const RemoteView> remoteViews() const { return m_remote_views; }
    void onFrameComplete(const render::CompletedFrame& frame);
    size_t playingPeers() const { return m_seats.playing(); }
    // A new per-peer hard cap (0: none) from the host's console; every controller follows
    // it from its next window.
    void setMaxKbps(uint32_t max_kbps);
    // One line per peer for the console (fps sent, kbps, quality, scale, RTT).
    std::string statusLine() const;
    // Migration: parked seats for players of a restored game (10 s to come back).
    void adoptSeats(std::span<const AdoptedSeat> seats, uint64_t now_us);
    // Roster, snapshot and the standby's tokens now (the periodic ones, or a handover
    // before a shutdown on purpose).
    void sendMigrationState(uint64_t now_us);
    net::Roster roster() const;
    const std::vector<net::Seat>& seats() const { return m_seats.seats(); }
    uint64_t standbyMachine() const { return m_standby_machine; }

    struct Link;  // one connected thin peer: seat, clock, controller, counters (HostLink.h)

private:
    HostSession(GameHost& game, const HostSessionDesc& desc);
    void handle(net::NetEvent& event, uint64_t now_us);
    void handleMessage(Link& link, net::Decoded& decoded, uint64_t receive_us);
    void refusedAuth(const net::NetEvent& event);
    void admit(Link& link, const net::Hello& hello, uint64_t now_us);
    void applyHandover(Link& link, const net::Handover& handover, uint64_t now_us);
    void chooseStandby();
    void recordRoster(const net::Roster& roster, const char* kind);
    void applyInput(Link& link, const net::Input& input);
    void dropLink(net::PeerId peer, const char* reason, uint64_t now_us);
    // Disconnects `peer` (unless the net thread already cut it) and logs why.
    void kick(net::PeerId peer, const std::string& reason, bool already_cut);
    void expireSeats(uint64_t now_us);
    void periodic(uint64_t now_us);
    void adapt(Link& link, uint64_t now_us);
    net::LinkReport linkReport(Link& link, uint64_t now_us, const net::PeerSendStats& stats,
                               uint64_t sent_frames);
    uint64_t applyDecision(Link& link, const net::QualityDecision& decision);
    void recordWindow(const Link& link, const net::LinkReport& report,
                      const net::QualityDecision& decision, uint64_t pacing);
    void trimQuality(Link& link, uint64_t interval_us);
    void rebuildViews();
    void submitView(Link& link, uint8_t local, const render::ViewImage& image,
                    const FrameViews& views, uint64_t done_us);
    // The encoder pool's stream key of a connection's local player's view, and back: one
    // stream per view (latest frame wins per view, not across a peer's views).
    static uint32_t streamKey(net::PeerId peer, uint8_t local) {
        return peer | uint32_t(local) << 24;
    }
    static net::PeerId streamPeer(uint32_t stream) { return stream & 0xFFFFFFu; }
    void send(net::PeerId peer, net::Channel channel, const net::Message& message);
    void senderLoop();
    void sendEncoded(stream::EncodedFrame& frame);
    void recordStreamFrame(const stream::EncodedFrame& frame, size_t slices, size_t bytes,
                           uint64_t send_start, uint64_t send_done);
    void dumpView(const render::ViewImage& image, uint8_t view, uint64_t frame);
    void drop(const char* stage, const char* reason, net::PeerId peer, uint64_t frame);
    Link* linkOf(net::PeerId peer);

    GameHost& m_game;
    HostSessionDesc m_desc;
    telemetry::TelemetrySink* m_telemetry = nullptr;
    std::unique_ptr<telemetry::DropLog> m_drop_log;  // main and sender threads
    net::ConnectionGuard m_guard;                    // main thread
    std::unique_ptr<net::NetThread> m_net;
    std::unique_ptr<stream::EncoderPool> m_pool;
    net::SeatTable m_seats;
    mutable std::mutex m_links_mutex;
    std::vector<std::unique_ptr<Link>> m_links;
    std::vector<RemoteView> m_remote_views;
    std::vector<net::PeerId> m_view_peers;  // per remote view: its link's peer
    bool m_views_dirty = false;             // a seat, size or scale changed since the last build
    std::optional<TierInPlay> m_tier;       // set by create(); main thread
    std::thread m_sender;
    std::atomic<bool> m_running{true};
    uint64_t m_last_periodic_us = 0;
    uint64_t m_last_roster_us = 0;
    net::PeerId m_standby_peer = 0;  // the link that gets the seat tokens (0: none)
    uint64_t m_standby_machine = 0;
};

}  // namespace lantern::session
