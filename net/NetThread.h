// NetThread: the one thread that owns a Transport (and so the only caller of ENet), and
// the two bounded queues through which every other thread talks to it (DESIGN §3).
//
// Threads: construct, send(), poll(), disconnect(), stats(), setPacing(), setPadding(),
// peerStats() and the destructor may be called from any thread (the queues and the peer
// table lock); the Transport lives and dies on the net thread.
// Lifetime: start() creates the Transport on the new thread and waits for it; stop() or the
// destructor says Bye to every peer (flushing briefly) and joins; abandon() instead
// destroys the ENet host without a word, as a crash would (the remote sees a timeout).
// Time: the net code never reads the wall clock; receive times come from the clock passed
// in (µs, monotonic), so tests inject a fake one; it must be callable from any thread
// (peerStats() reads it to age the pacing queue). ENet keeps its own time internally.
// Waiting: between services the thread waits in poll() on the ENet socket and an eventfd
// that send(), disconnect() and stop() signal, for at most NetQueueLimits::service_wait_ms
// (1 ms: ENet's retransmit and ping timers are serviced at >= 1 kHz) or until the next
// paced slice is due. A packet queued while the thread waits goes out at once rather than
// when the wait ends; a datagram arriving ends the wait too. setEventNotify() lets the
// owner be woken the same way when an event is queued for it.
// Pacing: frame-channel packets of a peer with a pacing rate wait in that peer's Pacer
// (net/Pacer.h: token bucket on the injected clock, latest frame wins, bounded bytes) on
// the net thread; other channels and unpaced peers are sent as soon as they are drained.
// Queues: bounded. When full, a frame-channel packet replaces the oldest queued frame
// packet of the same peer (latest frame wins) and counts a drop; other unreliable packets
// are dropped new-first and counted; control packets and connection events may use a
// reserve above the bound, and past it are refused and counted as control overflows.
// Flood limit (NetQueueLimits::max_receive_per_second, off by default; a host sets it): a
// peer that delivers more packets than that within one second of the injected clock is
// disconnected by the net thread itself, before its flood can crowd honest peers out of
// the incoming queue; its later packets are discarded (counted) and one Flood event says
// why, ahead of the Disconnect that follows.
// Security (net/SecureLink.h, PROTOCOL.md "Session security"): with a PIN the net thread runs
// the CPace handshake on every connection and seals and opens every packet, so the owner
// sends and receives plain messages as before and nothing unsealed ever leaves. A client
// hears Connect only once the handshake completed; a host hears it at once (its strangers'
// rules time the handshake too) but no Receive before. A failed handshake is refused and
// closed here and reported once as AuthFailed (its reason in `detail`); packets that fail
// to open are dropped, counted (NetStats::security_drops) and reported as Dropped. A host
// refuses an address with too many wrong PINs before any exchange (net/AuthLimiter.h).
// With a PIN, Disconnect says Bye only after an authenticated Bye or Refuse, or our own
// disconnect: ENet's disconnect data is not authenticated.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <unordered_map>
#include <vector>

#include "net/AuthLimiter.h"
#include "net/Pacer.h"
#include "net/SecureLink.h"
#include "net/Transport.h"

namespace lantern::net {

using Clock = std::function<uint64_t()>;  // µs, monotonic

// A host's per-peer receive limit: an honest thin peer sends ~300 packets a second
// (input at <= 250 Hz, pings, pongs, summaries), so this is ~7x headroom.
inline constexpr uint32_t kHostMaxReceivePerSecond = 2000;

struct NetEvent {
    // The first three mirror TransportEvent::Kind; the others are the net thread's own.
    enum class Kind : uint8_t { Connect, Receive, Disconnect, Flood, AuthFailed, Dropped };
    Kind kind = Kind::Receive;
    PeerId peer = 0;
    std::string address;  // Connect
    Channel channel = Channel::Control;
    std::vector<uint8_t> bytes;  // Receive, undecoded: Wire.h decides what it is
    uint64_t receive_us = 0;     // Receive: the injected clock when ENet handed it over
    DisconnectReason reason = DisconnectReason::Timeout;
    // Flood: why ("2001 packets within 1 s (limit 2000/s)"); AuthFailed: why ("wrong PIN
    // (...)", "the host refused: wrong PIN", "too many wrong PINs from 10.0.0.7 ...").
    std::string detail;
    DropReason drop = DropReason::None;  // Dropped: Forged, Replayed or Unauthenticated
};

struct OutgoingPacket {
    PeerId peer = 0;
    Channel channel = Channel::Control;
    std::vector<uint8_t> bytes;
    bool disconnect = false;  // a request to say Bye to `peer`, no bytes
    // Frames channel: the caller's (view, frame id) key, growing per frame; 0 = not keyed.
    // The pacer drops waiting slices of an older key when a newer one arrives.
    uint64_t frame_key = 0;
};

enum class PushResult : uint8_t {
    Queued,
    ReplacedOlderFrame,  // queued; the oldest frame packet of that peer was dropped
    DroppedFull,         // not queued: an unreliable non-frame packet met a full queue
    ControlOverflow,     // not queued: even the control reserve is full
};

// Bounded FIFO with the latest-frame-wins policy above. Thread-safe. T is NetEvent or
// OutgoingPacket (both have peer, channel).
template <class T>
class PacketQueue {
public:
    PacketQueue(size_t capacity, size_t control_reserve)
        : m_capacity(capacity), m_reserve(control_reserve) {}
    // `essential`: control packets and connection events (never replaced, never new-first
    // dropped).
    PushResult push(T&& item, bool essential);
    bool pop(T& out);
    std::deque<T> drainAll();
    size_t size() const;

private:
    mutable std::mutex m_mutex;
    std::deque<T> m_items;
    size_t m_capacity;
    size_t m_reserve;
};

struct NetStats {
    uint64_t out_frames_replaced = 0;  // latest-wins drops, outgoing queue
    uint64_t out_dropped_full = 0;
    uint64_t out_control_overflow = 0;
    uint64_t in_frames_replaced = 0;  // latest-wins drops, incoming queue
    uint64_t in_dropped_full = 0;
    uint64_t in_control_overflow = 0;
    uint64_t oversize_received = 0;  // from the Transport
    uint64_t send_refused = 0;       // from the Transport
    uint64_t service_loops = 0;      // to check the >= 1 kHz service rate
    uint64_t wakes = 0;              // waits ended early by send(), disconnect() or stop()
    uint64_t frame_bytes_sent = 0;   // frame-channel bytes handed to ENet, all peers
    uint64_t frame_packets_sent = 0;
    uint64_t pacer_superseded = 0;  // all peers, see PeerSendStats
    uint64_t pacer_overflow = 0;
    uint64_t flood_cut = 0;        // peers disconnected for exceeding max_receive_per_second
    uint64_t flood_discarded = 0;  // their packets received after the cut, discarded
    uint64_t half_open_reset = 0;  // from the Transport
    // Security: packets dropped by reason (Forged, Replayed, Unauthenticated), handshakes.
    std::array<uint64_t, kDropReasonCount> security_drops{};
    uint64_t auth_established = 0;
    uint64_t auth_failed = 0;        // refused or failed handshakes (rate-limited ones too)
    uint64_t auth_rate_limited = 0;  // host: connections refused for too many wrong PINs
    uint64_t unsealed_refused = 0;   // sends before the handshake completed: never sent
};

// One peer's frame sending, for the adaptive controller (net/AdaptiveQuality.h). Counters
// are cumulative since the peer connected; queue fields are "now".
struct PeerSendStats {
    bool known = false;                    // false: no such connected peer (all else 0)
    uint64_t pacing_bytes_per_second = 0;  // 0 = unpaced
    uint64_t frame_bytes_sent = 0;         // frame-channel payload bytes handed to ENet
    uint64_t frame_packets_sent = 0;
    uint64_t pacer_superseded = 0;    // waiting slices dropped for a newer frame
    uint64_t pacer_overflow = 0;      // slices dropped: pacing queue full (bytes)
    uint64_t padding_bytes_sent = 0;  // Padding messages (link probes), not in frame_bytes
    uint64_t pacing_queue_bytes = 0;
    uint64_t pacing_queue_packets = 0;
    uint64_t oldest_wait_us = 0;  // age of the oldest waiting slice, 0 when none
};

struct NetQueueLimits {
    size_t outgoing = 256;
    size_t incoming = 256;
    size_t control_reserve = 256;
    size_t pacing_queue_bytes = kDefaultPacingQueueBytes;  // per peer
    uint32_t max_receive_per_second = 0;                   // per peer; 0 = no limit
    // The longest wait between two services when nothing arrives or is queued. ENet's
    // timers want >= 1 kHz; tests lengthen it to show that a queued packet does not wait.
    uint32_t service_wait_ms = 1;
};

class NetThread {
public:
    NetThread(TransportConfig config, Clock clock, NetQueueLimits limits = {},
              SecurityConfig security = {});
    ~NetThread();
    NetThread(const NetThread&) = delete;
    NetThread& operator=(const NetThread&) = delete;

    // Starts the thread and creates the Transport on it. False with `error` on failure.
    bool start(std::string& error);
    // The bound port (after start), for servers started on port 0.
    uint16_t port() const { return m_port.load(); }

    // `frame_key`: see OutgoingPacket (frames channel only; ignored elsewhere).
    PushResult send(PeerId peer, Channel channel, std::vector<uint8_t> bytes,
                    uint64_t frame_key = 0);
    void disconnect(PeerId peer);  // Bye; the Disconnect event follows
    bool poll(NetEvent& out);
    // `notify` runs on the net thread after each event is queued for poll() (e.g. to wake
    // the owner's loop); it must be cheap and must not call back into this NetThread.
    // Call before start().
    void setEventNotify(std::function<void()> notify) { m_event_notify = std::move(notify); }
    std::deque<NetEvent> drainEvents() { return m_incoming.drainAll(); }
    // While paused the net thread keeps servicing ENet but stops handing out outgoing
    // packets: lets tests fill the outgoing queue deterministically.
    void pauseSending(bool paused) { m_send_paused.store(paused); }
    NetStats stats() const;
    // Paces `peer`'s frame channel at `bytes_per_second` (payload + Pacer::overheadBytes()
    // per packet); 0 = unpaced, the default. Ignored for a peer not (or no longer)
    // connected: the table entry is made on Connect and removed on Disconnect.
    void setPacing(PeerId peer, uint64_t bytes_per_second);
    // Adds Padding messages at `bytes_per_second` on `peer`'s frame channel while its
    // pacing queue is empty (a link probe, Pacer::setPadding); 0 = none.
    void setPadding(PeerId peer, uint64_t bytes_per_second);
    PeerSendStats peerStats(PeerId peer) const;

    void stop();     // Bye to all, flush up to ~100 ms, join
    void abandon();  // destroy the host without Bye (crash), join

private:
    void run(std::shared_ptr<std::promise<std::string>> started);
    struct PeerState {
        Pacer pacer;
        uint64_t frame_bytes_sent = 0;
        uint64_t frame_packets_sent = 0;
        // Flood limit: packets delivered in the window that began at window_start_us.
        uint64_t window_start_us = 0;
        uint32_t window_packets = 0;
        bool flooded = false;
        std::optional<SecureLink> link;
        std::string address;
        bool closed_by_us = false;             // we disconnected it: its Disconnect is a Bye
        bool authenticated_bye = false;        // a sealed Bye or Refuse arrived from it
        std::optional<NetEvent> held_connect;  // client: until the handshake completes
    };
    // False when the packet must be discarded: its peer is over (or was cut for) the limit.
    bool admitReceive(PeerId peer, uint64_t now_us);
    // Sends or paces what other threads queued, then what the pacers release; returns µs
    // until the next paced packet is due (UINT64_MAX: none waiting).
    uint64_t sendQueued(Transport& transport);
    void sendNow(Transport& transport, PeerId peer, Channel channel, std::span<const uint8_t> bytes,
                 PeerState* state);
    // Seals (or refuses, before a PIN handshake) and sends; the bytes sent, 0 if not sent.
    size_t sealAndSend(Transport& transport, PeerId peer, Channel channel,
                       std::span<const uint8_t> bytes, PeerState* state);
    void serviceUntilDue(Transport& transport, const Transport::EventSink& sink, uint64_t due_us);
    // Waits in poll() for the socket, a wake() or `wait_us`; clears the wake.
    void waitForWork(const Transport& transport, uint64_t wait_us);
    void wake();  // any thread: ends the net thread's current or next wait
    void deliver(Transport& transport, TransportEvent&& e);
    // Security steps of deliver(); false: the event goes no further (held, handled, dropped).
    bool onConnect(Transport& transport, NetEvent& e);
    bool onReceive(Transport& transport, NetEvent& e);
    void onDisconnect(NetEvent& e);
    void authFailed(Transport& transport, PeerState& st, PeerId peer, std::string why, bool guess);
    void push(NetEvent&& e);
    void finish(Transport& transport);
    void count(PushResult r, bool outgoing);

    TransportConfig m_config;
    Clock m_clock;
    int m_wake_fd = -1;  // eventfd; -1 if none could be made (then waits end by time)
    std::atomic<bool> m_wake_pending{false};  // the eventfd was written and not yet read
    uint32_t m_service_wait_ms;
    std::function<void()> m_event_notify;
    PacketQueue<OutgoingPacket> m_outgoing;
    PacketQueue<NetEvent> m_incoming;
    std::thread m_thread;
    std::atomic<bool> m_running{false};
    std::atomic<bool> m_abandon{false};
    std::atomic<bool> m_send_paused{false};
    std::atomic<uint16_t> m_port{0};
    mutable std::mutex m_stats_mutex;
    NetStats m_stats;
    // Lock order: m_peers_mutex before m_stats_mutex. Entries live from Connect to
    // Disconnect; only the net thread adds or removes them.
    mutable std::mutex m_peers_mutex;
    std::unordered_map<PeerId, PeerState> m_peers;
    PeerState m_retired;  // counters of disconnected peers, so NetStats totals keep them
    size_t m_pacing_queue_bytes;
    uint32_t m_max_receive_per_second;
    SecurityConfig m_security;
    AuthLimiter m_limiter;  // net thread only
};

}  // namespace lantern::net
