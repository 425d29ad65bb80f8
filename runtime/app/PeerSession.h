// PeerSession: the state of one `lantern join` run, split out of ThinPeer.cpp so each
// part stays readable: net messages and the frame path (PeerSession.cpp), input and
// the periodic figures (PeerInput.cpp). Main thread only; see ThinPeer.h for threads.
#pragma once

#include <array>
#include <atomic>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "app/ThinPeer.h"
#include "game/BotInput.h"
#include "net/ClockSync.h"
#include "net/FrameAssembler.h"
#include "net/NetThread.h"
#include "net/Wire.h"
#include "platform/InputRouter.h"
#include "platform/PeerWindow.h"
#include "stream/DecodeWorker.h"
#include "telemetry/DropLog.h"
#include "telemetry/TelemetrySink.h"

namespace lantern::app {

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

class PeerSession {
public:
    PeerSession(const ThinPeerDesc& desc, const std::atomic<bool>& stop);
    ~PeerSession();
    int run();

    uint64_t now() const;

private:
    bool start(std::string& error);
    void loop();
    void handleEvent(net::NetEvent& e);
    void handleMessage(net::Decoded& d, uint64_t receive_us);
    void onWelcome(const net::Welcome& w);
    void onSlice(net::FrameSlice& s, uint64_t receive_us);
    void drainDecodes();
    void presentIfNew();
    void retireFrames(std::vector<net::FrameRecord> frames);
    void recordFrame(const net::FrameRecord& f, uint32_t decode_us, double ito_ms, double age_ms,
                     double first_ms, int64_t offset);
    void dumpWholeFrame(uint32_t frame_id);
    void sendInput(bool changed);
    net::InputSample nextSample();
    void periodic();
    void sendSummary();
    std::vector<std::string> overlayLines() const;
    void drop(const char* stage, const char* reason, uint32_t frame);
    void send(net::Channel channel, const net::Message& m);
    void finish();
    int64_t hostOffset() const;  // host clock − ours, 0 before the first pong

    const ThinPeerDesc& m_desc;
    const std::atomic<bool>& m_stop;
    std::unique_ptr<telemetry::TelemetrySink> m_telemetry;
    std::unique_ptr<telemetry::DropLog> m_drop_log;  // `drop` records, one per reason per second
    std::unique_ptr<net::NetThread> m_net;
    std::unique_ptr<platform::PeerWindow> m_window;
    std::unique_ptr<platform::InputRouter> m_input;
    std::unique_ptr<stream::DecodeWorker> m_decoder;
    net::FrameAssembler m_assembler;
    net::ClockSync m_clock;
    net::PingTracker m_pings;  // only a Pong for one of these becomes a clock sample
    net::DropCounters m_drops;
    net::PeerId m_host_peer = 0;
    bool m_connected = false, m_welcomed = false, m_done = false;
    int m_exit = 0;
    net::Welcome m_welcome;
    std::string m_end_reason;
    uint64_t m_start_us = 0, m_welcome_us = 0;
    // Input.
    uint32_t m_sequence = 0;
    std::array<net::InputSample, net::kMaxInputsPerMessage> m_recent{};
    std::array<uint64_t, 4096> m_sent_us{};  // by sequence % size: input-to-photon
    uint64_t m_last_input_us = 0;
    bool m_turned = false;
    std::unique_ptr<game::BotInput> m_bot;
    // Frames.
    uint64_t m_presented_version = 0;
    uint64_t m_slices_pushed = 0, m_slices_done = 0;
    uint32_t m_last_dumped_frame = 0;
    uint64_t m_pending_since_us = 0;
    uint64_t m_last_present_us = 0;
    uint8_t m_quality = 0;
    std::vector<stream::DecodeResult> m_results;
    std::vector<std::pair<uint32_t, uint32_t>> m_decode_by_frame;  // (frame, µs) not yet retired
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

}  // namespace lantern::app
