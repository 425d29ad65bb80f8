// The net thread's loop and its queues. Only run() and what it calls touch the Transport.
#include "net/NetThread.h"

#include <algorithm>
#include <limits>

#include <poll.h>
#include <sys/eventfd.h>
#include <unistd.h>

#include <ctime>

namespace lantern::net {
namespace {

bool isFrame(const OutgoingPacket& p) {
    return !p.disconnect && p.channel == Channel::Frames;
}
bool isFrame(const NetEvent& e) {
    return e.kind == NetEvent::Kind::Receive && e.channel == Channel::Frames;
}

constexpr uint32_t kByeFlushTimeoutMs = 1;
constexpr int kByeFlushLoops = 100;  // ~100 ms for Byes to be acknowledged
// A paced slice is waited for to the µs (ppoll); the floor keeps a clock that stands
// still (tests) from spinning a core.
constexpr uint64_t kMinPacerWaitUs = 100;

// A plain message's type byte (Wire.h framing), or None.
MessageType peekType(std::span<const uint8_t> bytes) {
    if (bytes.size() < kHeaderBytes) return MessageType::None;
    return MessageType(bytes[6]);
}

std::string seconds(uint64_t us) {
    return std::to_string((us + 999'999) / 1'000'000) + " s";
}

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

NetThread::NetThread(TransportConfig config, Clock clock, NetQueueLimits limits,
                     SecurityConfig security)
    : m_config(std::move(config)),
      m_clock(std::move(clock)),
      m_outgoing(limits.outgoing, limits.control_reserve),
      m_incoming(limits.incoming, limits.control_reserve),
      m_pacing_queue_bytes(limits.pacing_queue_bytes),
      m_max_receive_per_second(limits.max_receive_per_second),
      m_security(std::move(security)) {
    m_wake_fd = ::eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
    m_service_wait_ms = std::max<uint32_t>(limits.service_wait_ms, 1);
}

NetThread::~NetThread() {
    stop();
    if (m_wake_fd >= 0) ::close(m_wake_fd);
}

void NetThread::wake() {
    if (m_wake_fd < 0) return;
    // One write per wait: a frame's slices are sent one by one from the encoder's threads,
    // and once the eventfd is readable, more writes would only be more system calls.
    if (m_wake_pending.exchange(true, std::memory_order_acq_rel)) return;
    const uint64_t one = 1;
    // A write that failed leaves no wake to clear: the next sender tries again.
    if (::write(m_wake_fd, &one, sizeof one) < 0)
        m_wake_pending.store(false, std::memory_order_release);
}

void NetThread::waitForWork(const Transport& transport, uint64_t wait_us) {
    pollfd fds[2] = {{transport.socketFd(), POLLIN, 0}, {m_wake_fd, POLLIN, 0}};
    const nfds_t count = m_wake_fd >= 0 ? 2 : 1;
    const timespec timeout{time_t(wait_us / 1'000'000), long(wait_us % 1'000'000) * 1000};
    const int r = ::ppoll(fds, count, &timeout, nullptr);
    if (r > 0 && count == 2 && (fds[1].revents & POLLIN) != 0) {
        uint64_t wakes = 0;
        [[maybe_unused]] const ssize_t n = ::read(m_wake_fd, &wakes, sizeof wakes);
        // Cleared before the loop drains the queues again, so a sender that skipped its write
        // because a wake was pending queued its packet before that drain.
        m_wake_pending.store(false, std::memory_order_release);
        std::lock_guard lock(m_stats_mutex);
        ++m_stats.wakes;
    }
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
    if (!m_security.pin.empty() && !cryptoReady()) {
        error = "libsodium cannot start (no randomness)";
        transport.reset();
    }
    if (!transport) {
        m_running.store(false);
        started->set_value(error.empty() ? "transport creation failed" : error);
        return;
    }
    m_port.store(transport->boundPort());
    started->set_value("");
    Transport::EventSink sink = [this, t = transport.get()](TransportEvent&& e) {
        deliver(*t, std::move(e));
    };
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
            if (state != nullptr) {
                state->pacer.clear();  // ENet would refuse them anyway
                state->closed_by_us = true;
            }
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
                sealAndSend(transport, peer, Channel::Frames, r.bytes, &state);
            else
                sendNow(transport, peer, Channel::Frames, r.bytes, &state);
        }
        sent = sent || !ready.empty();
        due_us = std::min(due_us, state.pacer.nextDueUs(now));
    }
    if (sent) transport.flush();
    return due_us;
}

size_t NetThread::sealAndSend(Transport& transport, PeerId peer, Channel channel,
                              std::span<const uint8_t> bytes, PeerState* state) {
    // The one place packets leave: sealed on a PIN link, never plain before its handshake.
    std::optional<std::vector<uint8_t>> sealed;
    if (state != nullptr && state->link && state->link->state() != SecureLink::State::Open) {
        sealed = state->link->seal(channel, bytes);
    } else if (state == nullptr && !m_security.pin.empty()) {
        sealed = std::nullopt;
    } else {
        sealed.emplace();  // open: as it is (empty marks "not sealed")
    }
    if (!sealed) {
        std::lock_guard lock(m_stats_mutex);
        ++m_stats.unsealed_refused;
        return 0;
    }
    const std::span<const uint8_t> out = sealed->empty() ? bytes : *sealed;
    return transport.send(peer, channel, out) ? out.size() : 0;
}

void NetThread::sendNow(Transport& transport, PeerId peer, Channel channel,
                        std::span<const uint8_t> bytes, PeerState* state) {
    const size_t sent = sealAndSend(transport, peer, channel, bytes, state);
    if (sent == 0 || channel != Channel::Frames) return;
    if (state != nullptr) {
        state->frame_bytes_sent += sent;
        ++state->frame_packets_sent;
    } else {
        m_retired.frame_bytes_sent += sent;  // a peer without an entry still counts
        ++m_retired.frame_packets_sent;
    }
}

void NetThread::serviceUntilDue(Transport& transport, const Transport::EventSink& sink,
                                uint64_t due_us) {
    // Service first (ENet sends what sendQueued gave it and takes what arrived), then wait
    // outside ENet, where a queued packet can end the wait: ENet's own wait (select on its
    // socket) would hold that packet until its timeout.
    transport.service(0, sink);
    const uint64_t idle_us = uint64_t(m_service_wait_ms) * 1000;
    if (!m_running.load()) return;
    waitForWork(transport, std::min(idle_us, std::max(due_us, kMinPacerWaitUs)));
    transport.service(0, sink);
}

void NetThread::deliver(Transport& transport, TransportEvent&& e) {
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
        if (!onReceive(transport, out)) return;
    } else if (out.kind == NetEvent::Kind::Connect) {
        if (!onConnect(transport, out)) return;
    } else if (out.kind == NetEvent::Kind::Disconnect) {
        onDisconnect(out);
    }
    push(std::move(out));
}

void NetThread::push(NetEvent&& e) {
    const bool essential = e.kind == NetEvent::Kind::Receive ? e.channel == Channel::Control
                                                             : e.kind != NetEvent::Kind::Dropped;
    count(m_incoming.push(std::move(e), essential), false);
    if (m_event_notify) m_event_notify();
}

bool NetThread::onConnect(Transport& transport, NetEvent& e) {
    std::lock_guard lock(m_peers_mutex);
    // A PIN link seals every packet: its pacer pays for the AEAD counter and tag too.
    const size_t sealing = m_security.pin.empty() ? 0 : kAeadOverheadBytes;
    PeerState& st =
        m_peers.try_emplace(e.peer, PeerState{Pacer(m_pacing_queue_bytes, sealing)}).first->second;
    st.address = e.address;
    const bool server = m_config.role == TransportRole::Server;
    st.link.emplace(server ? SecureLink::host(m_security) : SecureLink::client(m_security));
    if (!st.link->secured()) return true;
    if (!server) {
        // The owner's first act on Connect is its Hello: it hears Connect once sealed.
        transport.send(e.peer, Channel::Control, st.link->start());
        st.held_connect = std::move(e);
        return false;
    }
    const std::string ip = ipOf(e.address);
    const uint64_t wait = m_limiter.refusedFor(ip, m_clock());
    if (wait == 0) return true;
    const PeerId peer = e.peer;
    push(std::move(e));  // the owner hears of the connection, then why it is refused
    transport.send(peer, Channel::Control,
                   SecureLink::refusal("too many wrong PINs from this address: try again in " +
                                       seconds(wait)));
    {
        std::lock_guard stats_lock(m_stats_mutex);
        ++m_stats.auth_rate_limited;
    }
    authFailed(transport, st, peer,
               "too many wrong PINs from " + ip + ": refused for another " + seconds(wait), false);
    return false;
}

bool NetThread::onReceive(Transport& transport, NetEvent& e) {
    std::lock_guard lock(m_peers_mutex);
    auto it = m_peers.find(e.peer);
    if (it == m_peers.end() || !it->second.link) return m_security.pin.empty();
    PeerState& st = it->second;
    LinkStep step = st.link->receive(e.channel, e.bytes);
    if (!step.reply.empty()) transport.send(e.peer, Channel::Control, step.reply);
    if (step.drop != DropReason::None) {
        {
            std::lock_guard stats_lock(m_stats_mutex);
            ++m_stats.security_drops[size_t(step.drop)];
        }
        NetEvent dropped;
        dropped.kind = NetEvent::Kind::Dropped;
        dropped.peer = e.peer;
        dropped.channel = e.channel;
        dropped.receive_us = e.receive_us;
        dropped.drop = step.drop;
        push(std::move(dropped));
        return false;
    }
    if (!step.failure.empty()) {
        authFailed(transport, st, e.peer, std::move(step.failure), step.wrong_guess);
        return false;
    }
    if (step.established) {
        {
            std::lock_guard stats_lock(m_stats_mutex);
            ++m_stats.auth_established;
        }
        if (st.held_connect) {
            push(std::move(*st.held_connect));
            st.held_connect.reset();
        }
    }
    if (!step.deliver) return false;
    e.bytes = std::move(step.plaintext);
    const MessageType type = peekType(e.bytes);
    if (st.link->secured() && e.channel == Channel::Control &&
        (type == MessageType::Bye || type == MessageType::Refuse))
        st.authenticated_bye = true;
    return true;
}

void NetThread::authFailed(Transport& transport, PeerState& st, PeerId peer, std::string why,
                           bool guess) {
    if (guess && m_config.role == TransportRole::Server)
        m_limiter.failed(ipOf(st.address), m_clock());
    {
        std::lock_guard stats_lock(m_stats_mutex);
        ++m_stats.auth_failed;
    }
    st.closed_by_us = true;
    st.held_connect.reset();
    transport.disconnect(peer);  // after the Refuse already queued
    NetEvent failed;
    failed.kind = NetEvent::Kind::AuthFailed;
    failed.peer = peer;
    failed.address = st.address;
    failed.detail = std::move(why);
    push(std::move(failed));
}

void NetThread::onDisconnect(NetEvent& e) {
    std::lock_guard lock(m_peers_mutex);
    auto it = m_peers.find(e.peer);
    if (it == m_peers.end()) return;
    PeerState& st = it->second;
    // ENet's disconnect data is not authenticated: on a PIN link only what we know counts.
    if (st.link && st.link->secured())
        e.reason = st.closed_by_us || st.authenticated_bye ? DisconnectReason::Bye
                                                           : DisconnectReason::Timeout;
    m_retired.frame_bytes_sent += st.frame_bytes_sent;
    m_retired.frame_packets_sent += st.frame_packets_sent;
    m_retired.pacer.addCounters(st.pacer.counters());
    m_peers.erase(it);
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
    push(std::move(flood));
    return false;
}

void NetThread::finish(Transport& transport) {
    if (m_abandon.load()) return;  // the unique_ptr destroys the host without a Bye
    sendQueued(transport);
    {
        std::lock_guard lock(m_peers_mutex);
        for (auto& [peer, st] : m_peers) st.closed_by_us = true;
    }
    transport.disconnectAll();
    auto sink = [this, &transport](TransportEvent&& e) { deliver(transport, std::move(e)); };
    for (int i = 0; i < kByeFlushLoops && transport.connectedPeers() > 0; ++i) {
        transport.service(kByeFlushTimeoutMs, sink);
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
    if (r == PushResult::Queued || r == PushResult::ReplacedOlderFrame) wake();
    return r;
}

void NetThread::disconnect(PeerId peer) {
    count(m_outgoing.push({peer, Channel::Control, {}, true}, true), true);
    wake();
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
    wake();
    if (m_thread.joinable()) m_thread.join();
}

void NetThread::abandon() {
    m_abandon.store(true);
    stop();
}

}  // namespace lantern::net
