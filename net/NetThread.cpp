// The net thread's loop and its queues. Only run() and what it calls touch the Transport.
#include "net/NetThread.h"

#include <chrono>

namespace lantern::net {
namespace {

bool isFrame(const OutgoingPacket& p) {
    return !p.disconnect && p.channel == Channel::Frames;
}
bool isFrame(const NetEvent& e) {
    return e.kind == NetEvent::Kind::Receive && e.channel == Channel::Frames;
}

constexpr uint32_t kServiceTimeoutMs = 1;  // >= 1 kHz even when idle
constexpr int kByeFlushLoops = 100;        // ~100 ms for Byes to be acknowledged

}  // namespace

template <class T>
PushResult PacketQueue<T>::push(T&& item, bool essential) {
    std::lock_guard lock(m_mutex);
    if (essential) {
        if (m_items.size() >= m_capacity + m_reserve) return PushResult::ControlOverflow;
        m_items.push_back(std::move(item));
        return PushResult::Queued;
    }
    if (m_items.size() < m_capacity) {
        m_items.push_back(std::move(item));
        return PushResult::Queued;
    }
    if (!isFrame(item)) return PushResult::DroppedFull;
    // Latest frame wins: the oldest queued slice of this peer is the least useful one.
    for (auto it = m_items.begin(); it != m_items.end(); ++it) {
        if (isFrame(*it) && it->peer == item.peer) {
            m_items.erase(it);
            m_items.push_back(std::move(item));
            return PushResult::ReplacedOlderFrame;
        }
    }
    return PushResult::DroppedFull;
}

template <class T>
bool PacketQueue<T>::pop(T& out) {
    std::lock_guard lock(m_mutex);
    if (m_items.empty()) return false;
    out = std::move(m_items.front());
    m_items.pop_front();
    return true;
}

template <class T>
std::deque<T> PacketQueue<T>::drainAll() {
    std::lock_guard lock(m_mutex);
    std::deque<T> out;
    out.swap(m_items);
    return out;
}

template <class T>
size_t PacketQueue<T>::size() const {
    std::lock_guard lock(m_mutex);
    return m_items.size();
}

template class PacketQueue<OutgoingPacket>;
template class PacketQueue<NetEvent>;

NetThread::NetThread(TransportConfig config, Clock clock, NetQueueLimits limits)
    : m_config(std::move(config)),
      m_clock(std::move(clock)),
      m_outgoing(limits.outgoing, limits.control_reserve),
      m_incoming(limits.incoming, limits.control_reserve) {}

NetThread::~NetThread() {
    stop();
}

bool NetThread::start(std::string& error) {
    if (m_thread.joinable()) {
        error = "already started";
        return false;
    }
    auto started = std::make_shared<std::promise<std::string>>();
    std::future<std::string> result = started->get_future();
    m_running.store(true);
    m_thread = std::thread([this, started] { run(started); });
    error = result.get();
    if (!error.empty()) {
        m_thread.join();
        return false;
    }
    return true;
}

void NetThread::run(std::shared_ptr<std::promise<std::string>> started) {
    std::string error;
    std::unique_ptr<Transport> transport = Transport::create(m_config, error);
    if (!transport) {
        m_running.store(false);
        started->set_value(error.empty() ? "transport creation failed" : error);
        return;
    }
    m_port.store(transport->boundPort());
    started->set_value("");
    auto sink = [this](TransportEvent&& e) { deliver(std::move(e)); };
    while (m_running.load()) {
        if (!m_send_paused.load()) sendQueued(*transport);
        transport->service(kServiceTimeoutMs, sink);
        std::lock_guard lock(m_stats_mutex);
        ++m_stats.service_loops;
        m_stats.oversize_received = transport->counters().oversize_received;
        m_stats.send_refused = transport->counters().send_refused;
    }
    finish(*transport);
}

void NetThread::sendQueued(Transport& transport) {
    std::deque<OutgoingPacket> batch = m_outgoing.drainAll();
    if (batch.empty()) return;
    for (OutgoingPacket& p : batch) {
        if (p.disconnect) {
            transport.disconnect(p.peer);
        } else {
            transport.send(p.peer, p.channel, p.bytes);
        }
    }
    transport.flush();
}

void NetThread::deliver(TransportEvent&& e) {
    NetEvent out;
    out.kind = NetEvent::Kind(uint8_t(e.kind));
    out.peer = e.peer;
    out.address = std::move(e.address);
    out.channel = e.channel;
    out.bytes = std::move(e.bytes);
    out.reason = e.reason;
    if (out.kind == NetEvent::Kind::Receive) out.receive_us = m_clock();
    bool essential = out.kind != NetEvent::Kind::Receive || out.channel == Channel::Control;
    count(m_incoming.push(std::move(out), essential), false);
}

void NetThread::finish(Transport& transport) {
    if (m_abandon.load()) return;  // the unique_ptr destroys the host without a Bye
    sendQueued(transport);
    transport.disconnectAll();
    auto sink = [this](TransportEvent&& e) { deliver(std::move(e)); };
    for (int i = 0; i < kByeFlushLoops && transport.connectedPeers() > 0; ++i) {
        transport.service(kServiceTimeoutMs, sink);
    }
}

void NetThread::count(PushResult r, bool outgoing) {
    std::lock_guard lock(m_stats_mutex);
    switch (r) {
        case PushResult::Queued:
            break;
        case PushResult::ReplacedOlderFrame:
            ++(outgoing ? m_stats.out_frames_replaced : m_stats.in_frames_replaced);
            break;
        case PushResult::DroppedFull:
            ++(outgoing ? m_stats.out_dropped_full : m_stats.in_dropped_full);
            break;
        case PushResult::ControlOverflow:
            ++(outgoing ? m_stats.out_control_overflow : m_stats.in_control_overflow);
            break;
    }
}

PushResult NetThread::send(PeerId peer, Channel channel, std::vector<uint8_t> bytes) {
    bool essential = channel == Channel::Control;
    PushResult r = m_outgoing.push({peer, channel, std::move(bytes), false}, essential);
    count(r, true);
    return r;
}

void NetThread::disconnect(PeerId peer) {
    count(m_outgoing.push({peer, Channel::Control, {}, true}, true), true);
}

bool NetThread::poll(NetEvent& out) {
    return m_incoming.pop(out);
}

NetStats NetThread::stats() const {
    std::lock_guard lock(m_stats_mutex);
    return m_stats;
}

void NetThread::stop() {
    m_running.store(false);
    if (m_thread.joinable()) m_thread.join();
}

void NetThread::abandon() {
    m_abandon.store(true);
    stop();
}

}  // namespace lantern::net
