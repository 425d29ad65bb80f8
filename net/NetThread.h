// NetThread: the one thread that owns a Transport (and so the only caller of ENet), and
// the two bounded queues through which every other thread talks to it (DESIGN §3).
//
// Threads: construct, send(), poll(), disconnect(), stats() and the destructor may be
// called from any thread (the queues lock); the Transport lives and dies on the net thread.
// Lifetime: start() creates the Transport on the new thread and waits for it; stop() or the
// destructor says Bye to every peer (flushing briefly) and joins; abandon() instead
// destroys the ENet host without a word, as a crash would (the remote sees a timeout).
// Time: the net code never reads the wall clock; receive times come from the clock passed
// in (µs, monotonic), so tests inject a fake one. ENet keeps its own time internally.
// Queues: bounded. When full, a frame-channel packet replaces the oldest queued frame
// packet of the same peer (latest frame wins) and counts a drop; other unreliable packets
// are dropped new-first and counted; control packets and connection events may use a
// reserve above the bound, and past it are refused and counted as control overflows.
#pragma once

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <future>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#include "net/Transport.h"

namespace lantern::net {

using Clock = std::function<uint64_t()>;  // µs, monotonic

struct NetEvent {
    enum class Kind : uint8_t { Connect, Receive, Disconnect };
    Kind kind = Kind::Receive;
    PeerId peer = 0;
    std::string address;  // Connect
    Channel channel = Channel::Control;
    std::vector<uint8_t> bytes;  // Receive, undecoded: Wire.h decides what it is
    uint64_t receive_us = 0;     // Receive: the injected clock when ENet handed it over
    DisconnectReason reason = DisconnectReason::Timeout;
};

struct OutgoingPacket {
    PeerId peer = 0;
    Channel channel = Channel::Control;
    std::vector<uint8_t> bytes;
    bool disconnect = false;  // a request to say Bye to `peer`, no bytes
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
};

struct NetQueueLimits {
    size_t outgoing = 256;
    size_t incoming = 256;
    size_t control_reserve = 256;
};

class NetThread {
public:
    NetThread(TransportConfig config, Clock clock, NetQueueLimits limits = {});
    ~NetThread();
    NetThread(const NetThread&) = delete;
    NetThread& operator=(const NetThread&) = delete;

    // Starts the thread and creates the Transport on it. False with `error` on failure.
    bool start(std::string& error);
    // The bound port (after start), for servers started on port 0.
    uint16_t port() const { return m_port.load(); }

    PushResult send(PeerId peer, Channel channel, std::vector<uint8_t> bytes);
    void disconnect(PeerId peer);  // Bye; the Disconnect event follows
    bool poll(NetEvent& out);
    std::deque<NetEvent> drainEvents() { return m_incoming.drainAll(); }
    // While paused the net thread keeps servicing ENet but stops handing out outgoing
    // packets: lets tests fill the outgoing queue deterministically.
    void pauseSending(bool paused) { m_send_paused.store(paused); }
    NetStats stats() const;

    void stop();     // Bye to all, flush up to ~100 ms, join
    void abandon();  // destroy the host without Bye (crash), join

private:
    void run(std::shared_ptr<std::promise<std::string>> started);
    void sendQueued(Transport& transport);
    void deliver(TransportEvent&& e);
    void finish(Transport& transport);
    void count(PushResult r, bool outgoing);

    TransportConfig m_config;
    Clock m_clock;
    PacketQueue<OutgoingPacket> m_outgoing;
    PacketQueue<NetEvent> m_incoming;
    std::thread m_thread;
    std::atomic<bool> m_running{false};
    std::atomic<bool> m_abandon{false};
    std::atomic<bool> m_send_paused{false};
    std::atomic<uint16_t> m_port{0};
    mutable std::mutex m_stats_mutex;
    NetStats m_stats;
};

}  // namespace lantern::net
