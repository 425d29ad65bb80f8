// PeerSession: one thin-peer connection to a host (DESIGN §4): net messages and the frame
// path (PeerSession.cpp), input and the periodic figures (PeerInput.cpp). `lantern join`
// runs one (runThinPeer); `lantern play` runs one per host it follows, in the same window
// and telemetry file, which it lends through PeerContext (they outlive the connection, so
// the picture stays while the peer reconnects or its host migrates). What the host says
// about migration (Roster, snapshot, seat tokens) goes into the lent MigrationMemory.
// Main thread only; see ThinPeer.h for threads.
#pragma once

#include <array>
#include <atomic>
#include <condition_variable>
#include <deque>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "game/BotInput.h"
#include "net/ClockSync.h"
#include "net/FrameAssembler.h"
#include "net/NetThread.h"
#include "net/Wire.h"
#include "platform/InputRouter.h"
#include "platform/PeerWindow.h"
#include "session/Migration.h"
#include "session/SplitLayout.h"
#include "session/ThinPeer.h"
#include "stream/DecodeWorker.h"
#include "telemetry/DropLog.h"
#include "telemetry/TelemetrySink.h"

namespace lantern::session {

// Figures of the last summary window, for the overlay, the TelemetrySummary and the exit
// line. Lists hold µs.
struct PeerWindowStats {
    uint64_t start_us = 0;
    uint32_t frames_complete = 0, frames_partial = 0, frames_dropped = 0;
    uint32_t slices_received = 0, slices_lost = 0;
    uint32_t late = 0;  // slices of frames already closed (counted lost there)
    std::vector<double> decode_us, input_to_photon_us, age_us;
    uint32_t presents = 0;
    uint64_t bytes = 0;
};

// What a PeerSession borrows; every pointer outlives it.
struct PeerContext {
    telemetry::TelemetrySink* telemetry = nullptr;  // required
    platform::PeerWindow* window = nullptr;         // required
    platform::InputRouter* input = nullptr;         // required; player i is local player i's
    MigrationMemory* memory = nullptr;              // optional
};

// How a connection ended.
enum class PeerEnd : uint8_t {
    None,          // still running
    Refused,       // the host said Refuse (text in endReason())
    NoAnswer,      // no Welcome within the deadline, or the connection failed before one
    HostTimeout,   // ENet timed out after the Welcome (host gone or link blip)
    HostShutdown,  // Bye(HostShutdown): the host quit on purpose (a handover)
    HostClosed,    // any other Bye or close from the host
};
const char* peerEndName(PeerEnd end);

class PeerSession {
public:
    PeerSession(const ThinPeerDesc& desc, PeerContext context);
    ~PeerSession();
    // Starts the net thread and connects; writes the `role` record if desc.record_role.
    bool start(std::string& error);
    // One pass: window events, net events, input, decodes, present, periodic figures.
    void step(const platform::PeerWindowEvents& events);
    // Bye if still connected, the last frames' records, peer_exit, --screenshot.
    void finish();
    // The loop's pause between steps: returns after `max_us`, or as soon as the net thread
    // queued an event or a decode thread finished a slice since the last call, so a slice
    // is handed to the decoder, and a decoded frame presented, without waiting out a sleep.
    void waitForWork(uint64_t max_us);

    bool ended() const { return m_done; }
    PeerEnd end() const { return m_end; }
    const std::string& endReason() const { return m_end_reason; }
    int exitCode() const { return m_exit; }
    // Why the host refused (end() == Refused); AuthFailed for every PIN refusal.
    net::RefuseReason refuseReason() const { return m_refuse_reason; }
    bool welcomed() const { return m_welcomed; }
    const net::Welcome& welcome() const { return m_welcome; }
    // Every game player id this connection got, in local-player order (Welcome).
    std::vector<uint32_t> playerIds() const;
    uint64_t welcomeUs() const { return m_welcome_us; }
    uint64_t framesShown() const { return m_totals.frames_shown; }
    uint64_t presents() const { return m_presents; }
    uint64_t firstPresentUs() const { return m_first_present_us; }
    uint64_t now() const;

    // One view of this connection (one per local player): its own frame ids, assembler,
    // decoder and presentation state; they are laid out in the window by splitLayout.
    struct View {
        uint8_t view_id = 0;  // the id its FrameSlices carry (Welcome)
        uint32_t player = 0;
        net::FrameAssembler assembler;
        std::unique_ptr<stream::DecodeWorker> decoder;
        uint64_t presented_version = 0;
        uint64_t slices_pushed = 0, slices_done = 0;
        uint32_t last_dumped_frame = 0;
        uint64_t pending_since_us = 0;
        uint8_t quality = 0;
        struct Decoded {
            uint32_t frame = 0, decode_us = 0;
            uint64_t done_us = 0;  // when its pixels were in the frame buffer
        };
        std::vector<Decoded> decode_by_frame;  // slices decoded, frames not retired
    };
    // One local player's input stream: its own sequence (per player on the host), its
    // own bot (seeded apart) and send times for its input-to-photon.
    struct Local {
        uint32_t sequence = 0;
        std::array<net::InputSample, net::kMaxInputsPerMessage> recent{};
        std::array<uint64_t, 4096> sent_us{};  // by sequence % size: input-to-photon
        bool turned = false;
        std::unique_ptr<game::BotInput> bot;
    };

private:
    void handleEvent(net::NetEvent& e);
    void handleMessage(net::Decoded& d, uint64_t receive_us);
    void onWelcome(const net::Welcome& w);
    void onSlice(net::FrameSlice& s, uint64_t receive_us);
    void drainDecodes();
    void presentIfNew();
    void uploadViews();
    void retireFrames(View& view, std::vector<net::FrameRecord> frames);
    struct FrameTimes {
        uint32_t decode_us = 0;   // the frame's slices' decode times, summed
        uint64_t decoded_us = 0;  // when its last slice was decoded; 0 if none was
        double ito_ms = -1.0, age_ms = -1.0, first_ms = -1.0;
    };
    void recordFrame(const View& view, const net::FrameRecord& f, const FrameTimes& times,
                     int64_t offset);
    void notifyWork();  // net and decode threads: ends the current or next waitForWork
    void dumpWholeFrame(View& view, uint32_t frame_id);
    void sendInput(bool changed);
    net::InputSample nextSample(uint8_t local);
    View* viewOf(uint8_t view_id);
    uint32_t localPlayers() const;
    uint64_t decodeQueueDrops() const;
    // The size each view asks the host for: its split-screen rectangle in the window.
    Size viewSize(uint32_t width, uint32_t height) const;
    void periodic();
    void sendSummary();
    std::vector<std::string> overlayLines() const;
    void drop(const char* stage, const char* reason, uint32_t frame);
    void send(net::Channel channel, const net::Message& m);
    void onMigrationMessage(net::Decoded& d);
    int64_t hostOffset() const;  // host clock − ours, 0 before the first pong

    const ThinPeerDesc m_desc;
    telemetry::TelemetrySink* m_telemetry;
    platform::PeerWindow* m_window;
    platform::InputRouter* m_input;
    MigrationMemory* m_memory;
    // Before the net thread and decoders, which signal it until they are gone.
    std::mutex m_work_mutex;
    std::condition_variable m_work_cv;
    bool m_work = false;
    std::unique_ptr<telemetry::DropLog> m_drop_log;  // `drop` records, one per reason per second
    std::unique_ptr<net::NetThread> m_net;
    std::vector<View> m_views;  // local-player order; [0] exists from start()
    net::ClockSync m_clock;
    net::PingTracker m_pings;  // only a Pong for one of these becomes a clock sample
    net::DropCounters m_drops;
    uint64_t m_padding_bytes = 0;  // Padding received: the host's link probes
    net::PeerId m_host_peer = 0;
    bool m_connected = false, m_welcomed = false, m_done = false, m_finished = false;
    int m_exit = 0;
    PeerEnd m_end = PeerEnd::None;
    net::RefuseReason m_refuse_reason = net::RefuseReason::BadHello;
    bool m_host_shutdown = false;  // the host's Bye said HostShutdown
    uint64_t m_presents = 0, m_first_present_us = 0;
    net::Welcome m_welcome;
    std::string m_end_reason;
    uint64_t m_start_us = 0, m_welcome_us = 0;
    // Input.
    std::vector<Local> m_locals;  // one per local player
    uint64_t m_last_input_us = 0;
    // Frames.
    uint64_t m_last_present_us = 0;
    std::vector<stream::DecodeResult> m_results;
    std::vector<uint8_t> m_composed;  // split-screen: the views laid out (window size)
    // Periodic.
    uint64_t m_last_ping_us = 0, m_last_summary_us = 0, m_last_overlay_us = 0;
    PeerWindowStats m_window_stats;
    PeerWindowStats m_last_stats;  // the previous window, for the overlay
    struct Totals {
        uint64_t frames_shown = 0, frames_complete = 0, frames_partial = 0, frames_dropped = 0;
        uint64_t slices = 0, slices_lost = 0, corrupt = 0, no_tables = 0, bytes = 0;
        uint64_t superseded = 0, too_old = 0, stale = 0, duplicate = 0;
        std::vector<double> input_to_photon_us, age_us;
    } m_totals;
};

}  // namespace lantern::session
