// The net thread's loop and its queues. Only run() and what it calls touch the Transport.
#include "net/NetThread.h"

#include <algorithm>
#include <chrono>
#include <limits>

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
// A paced slice due sooner than ENet's 1 ms timeout granularity is waited for with a
// sleep instead; the floor keeps a clock that stands still (tests) from spinning a core.
constexpr uint64_t kMinPacerSleepUs = 100;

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
      m_incoming(limits.incoming, limits.control_reserve),
      m_pacing_queue_bytes(limits.pacing_queue_bytes),
      m_max_receive_per_second(limits.max_receive_per_second) {}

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
    Transport::EventSink sink = [this](TransportEvent&& e) { deliver(std::move(e)); };
    while (m_running.load()) {
        uint64_t due_us = std::numeric_limits<uint64_t>::max();
        if (!m_send_paused.load()) due_us = sendQueued(*transport);
        serviceUntilDue(*transport, sink, due_us);
        std::lock_guard lock(m_stats_mutex);
        ++m_stats.service_loops;
        m_stats.oversize_received = transport->counters().oversize_received;
        m_stats.send_refused = transport->counters().send_refused;
        m_stats.half_open_reset = transport->counters().half_open_reset;
    }
    finish(*transport);
}

uint64_t NetThread::sendQueued(Transport& transport) {
    std::deque<OutgoingPacket> batch = m_outgoing.drainAll();
    uint64_t now = m_clock();
    bool sent = !batch.empty();
    std::lock_guard lock(m_peers_mutex);
    for (OutgoingPacket& p : batch) {
        auto it = m_peers.find(p.peer);
        PeerState* state = it == m_peers.end() ? nullptr : &it->second;
        if (p.disconnect) {
            if (state != nullptr) state->pacer.clear();  // ENet would refuse them anyway
            transport.disconnect(p.peer);
            continue;
        }
        if (p.channel == Channel::Frames && state != nullptr) {
            PacedPacket paced{std::move(p.bytes), p.frame_key, now};
            // push() takes the packet only when it keeps (or drops) it; unpaced, it is ours.
            if (!state->pacer.push(std::move(paced), now)) continue;
            sendNow(transport, p.peer, p.channel, paced.bytes, state);
            continue;
        }
        sendNow(transport, p.peer, p.channel, p.bytes, state);
    }
    uint64_t due_us = std::numeric_limits<uint64_t>::max();
    std::vector<PacedPacket> ready;
    for (auto& [peer, state] : m_peers) {
        ready.clear();
        state.pacer.release(now, ready);
        for (PacedPacket& r : ready) {
            // Padding is counted by the pacer, apart from the frame bytes it probes beside.
            if (r.padding)
                transport.send(peer, Channel::Frames, r.bytes);
            else
                sendNow(transport, peer, Channel::Frames, r.bytes, &state);
        }
        sent = sent || !ready.empty();
        due_us = std::min(due_us, state.pacer.nextDueUs(now));
    }
    if (sent) transport.flush();
    return due_us;
}

void NetThread::sendNow(Transport& transport, PeerId peer, Channel channel,
                        std::span<const uint8_t> bytes, PeerState* state) {
    if (!transport.send(peer, channel, bytes) || channel != Channel::Frames) return;
    if (state != nullptr) {
        state->frame_bytes_sent += bytes.size();
        ++state->frame_packets_sent;
    } else {
        m_retired.frame_bytes_sent += bytes.size();  // a peer without an entry still counts
        ++m_retired.frame_packets_sent;
    }
}

void NetThread::serviceUntilDue(Transport& transport, const Transport::EventSink& sink,
                                uint64_t due_us) {
    if (due_us >= uint64_t(kServiceTimeoutMs) * 1000) {
        transport.service(kServiceTimeoutMs, sink);
        return;
    }
    // A paced slice is due before ENet's 1 ms wait would end: poll, then sleep just that
    // long rather than holding the slice for the rest of the millisecond.
    transport.service(0, sink);
    std::this_thread::sleep_for(std::chrono::microseconds(std::max(due_us, kMinPacerSleepUs)));
}

void NetThread::deliver(TransportEvent&& e) {
    NetEvent out;
    out.kind = NetEvent::Kind(uint8_t(e.kind));
    out.peer = e.peer;
    out.address = std::move(e.address);
    out.channel = e.channel;
    out.bytes = std::move(e.bytes);
    out.reason = e.reason;
    if (out.kind == NetEvent::Kind::Receive) {
        out.receive_us = m_clock();
        if (!admitReceive(out.peer, out.receive_us)) return;
    }
    if (out.kind == NetEvent::Kind::Connect) {
        std::lock_guard lock(m_peers_mutex);
        m_peers.try_emplace(out.peer, PeerState{Pacer(m_pacing_queue_bytes)});
    } else if (out.kind == NetEvent::Kind::Disconnect) {
        std::lock_guard lock(m_peers_mutex);
        if (auto it = m_peers.find(out.peer); it != m_peers.end()) {
            m_retired.frame_bytes_sent += it->second.frame_bytes_sent;
            m_retired.frame_packets_sent += it->second.frame_packets_sent;
            m_retired.pacer.addCounters(it->second.pacer.counters());
            m_peers.erase(it);
        }
    }
    bool essential = out.kind != NetEvent::Kind::Receive || out.channel == Channel::Control;
    count(m_incoming.push(std::move(out), essential), false);
}

bool NetThread::admitReceive(PeerId peer, uint64_t now_us) {
    if (m_max_receive_per_second == 0) return true;
    std::string why;
    {
        std::lock_guard lock(m_peers_mutex);
        auto it = m_peers.find(peer);
        if (it == m_peers.end()) return true;
        PeerState& st = it->second;
        if (st.flooded) {
            std::lock_guard stats_lock(m_stats_mutex);
            ++m_stats.flood_discarded;
            return false;
        }
        if (st.window_packets == 0 || now_us - st.window_start_us >= 1'000'000) {
            st.window_start_us = now_us;
            st.window_packets = 0;
        }
        if (++st.window_packets <= m_max_receive_per_second) return true;
        st.flooded = true;
        why = std::to_string(st.window_packets) + " packets within 1 s (limit " +
              std::to_string(m_max_receive_per_second) + "/s)";
    }
    {
        std::lock_guard stats_lock(m_stats_mutex);
        ++m_stats.flood_cut;
    }
    // Cut on the next loop (sendQueued), like any disconnect; tell the owner first.
    m_outgoing.push({peer, Channel::Control, {}, true}, true);
    NetEvent flood;
    flood.kind = NetEvent::Kind::Flood;
    flood.peer = peer;
    flood.detail = std::move(why);
    count(m_incoming.push(std::move(flood), true), false);
    return false;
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

PushResult NetThread::send(PeerId peer, Channel channel, std::vector<uint8_t> bytes,
                           uint64_t frame_key) {
    bool essential = channel == Channel::Control;
    if (channel != Channel::Frames) frame_key = 0;
    PushResult r = m_outgoing.push({peer, channel, std::move(bytes), false, frame_key}, essential);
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
    std::lock_guard peers_lock(m_peers_mutex);
    std::lock_guard lock(m_stats_mutex);
    NetStats s = m_stats;
    s.frame_bytes_sent = m_retired.frame_bytes_sent;
    s.frame_packets_sent = m_retired.frame_packets_sent;
    s.pacer_superseded = m_retired.pacer.counters().superseded;
    s.pacer_overflow = m_retired.pacer.counters().overflow;
    for (const auto& [peer, state] : m_peers) {
        s.frame_bytes_sent += state.frame_bytes_sent;
        s.frame_packets_sent += state.frame_packets_sent;
        s.pacer_superseded += state.pacer.counters().superseded;
        s.pacer_overflow += state.pacer.counters().overflow;
    }
    return s;
}

void NetThread::setPacing(PeerId peer, uint64_t bytes_per_second) {
    uint64_t now = m_clock();
    std::lock_guard lock(m_peers_mutex);
    if (auto it = m_peers.find(peer); it != m_peers.end())
        it->second.pacer.setRate(bytes_per_second, now);
}

void NetThread::setPadding(PeerId peer, uint64_t bytes_per_second) {
    uint64_t now = m_clock();
    std::lock_guard lock(m_peers_mutex);
    if (auto it = m_peers.find(peer); it != m_peers.end())
        it->second.pacer.setPadding(bytes_per_second, now);
}

PeerSendStats NetThread::peerStats(PeerId peer) const {
    uint64_t now = m_clock();
    std::lock_guard lock(m_peers_mutex);
    auto it = m_peers.find(peer);
    if (it == m_peers.end()) return {};
    const PeerState& st = it->second;
    PeerSendStats out;
    out.known = true;
    out.pacing_bytes_per_second = st.pacer.rate();
    out.frame_bytes_sent = st.frame_bytes_sent;
    out.frame_packets_sent = st.frame_packets_sent;
    out.pacer_superseded = st.pacer.counters().superseded;
    out.pacer_overflow = st.pacer.counters().overflow;
    out.padding_bytes_sent = st.pacer.counters().padding_bytes;
    out.pacing_queue_bytes = st.pacer.queuedBytes();
    out.pacing_queue_packets = st.pacer.queuedPackets();
    out.oldest_wait_us = st.pacer.oldestWaitUs(now);
    return out;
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
