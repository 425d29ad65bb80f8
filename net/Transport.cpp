// ENet glue. Everything here runs on the one thread that owns the Transport.
#include "net/Transport.h"

#include <arpa/inet.h>
#include <enet/enet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <mutex>

namespace lantern::net {
namespace {

// enet_initialize is process-global (it is a no-op on Linux, but the API asks for it).
bool initializeEnetOnce() {
    static std::once_flag once;
    static bool ok = false;
    std::call_once(once, [] {
        ok = enet_initialize() == 0;
        if (ok) std::atexit(enet_deinitialize);
    });
    return ok;
}

// Ping often enough that a silent peer always has an unacknowledged reliable command in
// flight: ENet only notices a dead peer through a missing acknowledgement.
constexpr uint32_t kPingIntervalMs = 250;

uint32_t flagsFor(Channel channel) {
    switch (channel) {
        case Channel::Control:
            return ENET_PACKET_FLAG_RELIABLE;
        case Channel::Input:
            return 0;  // unreliable, sequenced (ENet's default)
        case Channel::Frames:
            // Unsequenced: slices are independent, a late one is still useful. The
            // fragment flag keeps an oversized slice from turning the channel reliable.
            return ENET_PACKET_FLAG_UNSEQUENCED | ENET_PACKET_FLAG_UNRELIABLE_FRAGMENT;
        case Channel::Telemetry:
            return 0;
    }
    return ENET_PACKET_FLAG_RELIABLE;
}

void* toData(PeerId id) {
    return reinterpret_cast<void*>(static_cast<uintptr_t>(id));
}
PeerId fromData(void* data) {
    return PeerId(reinterpret_cast<uintptr_t>(data));
}

// ENet fragments a packet longer than mtu - 4 (protocol header) - 24 (a fragment command),
// though an unsequenced send needs only an 8-byte command: with mtu 1200 a sealed slice of
// 1184 bytes would go as two fragments (and be lost whole when either is). This mtu lets it
// go whole, as a 4 + 8 + 1184 = 1196-byte datagram; a datagram into which ENet bundles
// several commands is at most this long (under IPv6's 1232-byte minimum-path payload).
constexpr size_t kEnetMtu = kMaxSliceMessageBytes + kAeadOverheadBytes + 4 + 24;  // 1212
static_assert(4 + 8 + kMaxSliceMessageBytes + kAeadOverheadBytes <= kDatagramBytes);

// Bye is told apart from a timeout by the disconnect's 32-bit data: ENet reports a timeout
// with data 0, and a remote enet_peer_disconnect with whatever the remote passed.
constexpr enet_uint32 kByeData = 0x4C42;  // "BL"

std::string formatAddress(const ENetAddress& address) {
    char ip[64] = {};
    if (enet_address_get_host_ip(&address, ip, sizeof ip) != 0) return "?";
    return std::string(ip) + ":" + std::to_string(address.port);
}

// ENet's enet_host_create says only "NULL". Why it failed is almost always the bind (the
// port is taken, or the address is not this machine's): try the same bind with a plain
// socket and report its errno; else the errno ENet left behind.
std::string bindFailureReason(const ENetAddress* address, int enet_errno) {
    const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return std::string("cannot create a UDP socket: ") + std::strerror(errno);
    sockaddr_in sin{};
    sin.sin_family = AF_INET;
    sin.sin_port = htons(address ? address->port : 0);
    sin.sin_addr.s_addr = address ? address->host : INADDR_ANY;  // ENet keeps network order
    const int rc = ::bind(fd, reinterpret_cast<const sockaddr*>(&sin), sizeof sin);
    const int bind_errno = errno;
    ::close(fd);
    if (rc != 0) return std::strerror(bind_errno);
    if (enet_errno != 0) return std::strerror(enet_errno);
    return "reason unknown (a plain UDP bind of that address works)";
}

}  // namespace

std::unique_ptr<Transport> Transport::create(const TransportConfig& config, std::string& error) {
    if (!initializeEnetOnce()) {
        error = "enet_initialize failed";
        return nullptr;
    }
    ENetAddress address{};
    address.host = ENET_HOST_ANY;
    address.port = config.port;
    bool any = config.host.empty() || config.host == "0.0.0.0";
    if (!any && enet_address_set_host(&address, config.host.c_str()) != 0) {
        error = "cannot resolve '" + config.host + "' (not an IPv4 address or a known name)";
        return nullptr;
    }
    std::unique_ptr<Transport> t(new Transport());
    t->m_config = config;
    bool server = config.role == TransportRole::Server;
    errno = 0;
    t->m_host = enet_host_create(server ? &address : nullptr, server ? config.max_peers : 1,
                                 kChannelCount, 0, 0);
    if (t->m_host == nullptr) {
        const int enet_errno = errno;
        error = "cannot create ENet host on " + (server ? config.host : std::string("0.0.0.0")) +
                ":" + std::to_string(server ? config.port : 0) + ": " +
                bindFailureReason(server ? &address : nullptr, enet_errno);
        return nullptr;
    }
    // Our datagram budget, not ENet's 1400 default: a slice must fit one datagram on any
    // path (PROTOCOL.md, kEnetMtu above). Reassembly of anything larger than the biggest
    // message is refused.
    t->m_host->mtu = enet_uint32(kEnetMtu);
    t->m_host->maximumPacketSize = config.max_packet_bytes;
    t->m_host->maximumWaitingData = config.max_packet_bytes * 64;
    if (!server) {
        ENetPeer* peer = enet_host_connect(t->m_host, &address, kChannelCount, 0);
        if (peer == nullptr) {
            error = "enet_host_connect failed";
            return nullptr;
        }
        // Named now, so a connection that never completes reports Disconnect(Timeout).
        peer->data = toData(t->m_next_id++);
        // Throttle and timeout are configured on Connect: a throttle command queued while
        // connecting breaks ENet's handshake.
    }
    return t;
}

Transport::~Transport() {
    // Without disconnectAll() first, peers just stop hearing from us: they see a timeout.
    if (m_host != nullptr) enet_host_destroy(m_host);
}

uint16_t Transport::boundPort() const {
    ENetAddress address{};
    if (enet_socket_get_address(m_host->socket, &address) != 0) return 0;
    return address.port;
}

// Throttle: ENet drops unreliable sends at random once its RTT-driven "packet throttle"
// falls below its scale (32). With deceleration 0 it never falls, with acceleration = scale
// it snaps back at once, so no unreliable packet (frames, input, telemetry) is ever dropped
// by it. ENet's throttle is per peer, not per channel: the frame channel is paced by the
// host itself (DESIGN §5), input and telemetry are tiny. Timeout: a peer is dropped once
// its oldest unacknowledged reliable command (pings every 250 ms) is timeout_ms old.
void Transport::configurePeer(ENetPeer* peer) {
    enet_peer_throttle_configure(peer, ENET_PEER_PACKET_THROTTLE_INTERVAL,
                                 ENET_PEER_PACKET_THROTTLE_SCALE, 0);
    enet_peer_timeout(peer, ENET_PEER_TIMEOUT_LIMIT, m_config.timeout_ms * 2 / 3,
                      m_config.timeout_ms);
    enet_peer_ping_interval(peer, kPingIntervalMs);
}

PeerId Transport::idOf(ENetPeer* peer) {
    if (peer->data == nullptr) peer->data = toData(m_next_id++);
    return fromData(peer->data);
}

ENetPeer* Transport::find(PeerId id) const {
    if (id == 0) return nullptr;
    for (size_t i = 0; i < m_host->peerCount; ++i) {
        ENetPeer* p = &m_host->peers[i];
        if (p->state == ENET_PEER_STATE_CONNECTED && fromData(p->data) == id) return p;
    }
    return nullptr;
}

bool Transport::send(PeerId id, Channel channel, std::span<const uint8_t> bytes) {
    ENetPeer* peer = find(id);
    if (peer == nullptr || bytes.empty() || bytes.size() > m_config.max_packet_bytes ||
        uint8_t(channel) >= kChannelCount) {
        ++m_counters.send_refused;
        return false;
    }
    ENetPacket* packet = enet_packet_create(bytes.data(), bytes.size(), flagsFor(channel));
    if (packet == nullptr || enet_peer_send(peer, uint8_t(channel), packet) != 0) {
        // enet_peer_send takes ownership only on success.
        if (packet != nullptr) enet_packet_destroy(packet);
        ++m_counters.send_refused;
        return false;
    }
    return true;
}

int Transport::socketFd() const {
    return int(m_host->socket);
}

void Transport::flush() {
    enet_host_flush(m_host);
}

void Transport::service(uint32_t timeout_ms, const EventSink& sink, int max_events) {
    ENetEvent event{};
    int r = enet_host_service(m_host, &event, timeout_ms);
    for (int n = 0; r > 0 && n < max_events; ++n) {
        handle(&event, sink);
        r = enet_host_service(m_host, &event, 0);
    }
    if (r > 0) handle(&event, sink);  // already dequeued from ENet: deliver, don't lose it
    if (m_config.role == TransportRole::Server) limitHalfOpen();
}

// A CONNECT makes ENet take a slot at once (state ACKNOWLEDGING_CONNECT) and keep it until
// our VERIFY_CONNECT is acknowledged or times out with ENet's defaults (5-30 s). A
// spoofed source never acknowledges, so: give such a slot half_open_timeout_ms (ENet's
// own timeout fields, read when it checks the unacknowledged VERIFY_CONNECT, so setting
// them after the service that made the peer is in time) and forget half-open connections
// past the per-address cap (enet_peer_reset: nothing is sent, a real client's CONNECT is
// retransmitted and then finds a slot). Runs after every service: a few dozen slots.
void Transport::limitHalfOpen() {
    const enet_uint32 limit = m_config.half_open_timeout_ms;
    for (size_t i = 0; i < m_host->peerCount; ++i) {
        ENetPeer* p = &m_host->peers[i];
        if (p->state != ENET_PEER_STATE_ACKNOWLEDGING_CONNECT) continue;
        if (p->timeoutMaximum != limit) enet_peer_timeout(p, ENET_PEER_TIMEOUT_LIMIT, limit, limit);
        if (m_config.max_half_open_per_address == 0) continue;
        size_t same = 0;  // earlier half-open slots of this address
        for (size_t k = 0; k < i; ++k) {
            const ENetPeer* q = &m_host->peers[k];
            if (q->state == ENET_PEER_STATE_ACKNOWLEDGING_CONNECT &&
                q->address.host == p->address.host)
                ++same;
        }
        if (same >= m_config.max_half_open_per_address) {
            enet_peer_reset(p);
            ++m_counters.half_open_reset;
        }
    }
}

bool Transport::handle(const void* raw, const EventSink& sink) {
    const ENetEvent& event = *static_cast<const ENetEvent*>(raw);
    TransportEvent out;
    switch (event.type) {
        case ENET_EVENT_TYPE_CONNECT:
            out.kind = TransportEvent::Kind::Connect;
            out.peer = idOf(event.peer);
            out.address = formatAddress(event.peer->address);
            configurePeer(event.peer);
            break;
        case ENET_EVENT_TYPE_RECEIVE: {
            ENetPacket* packet = event.packet;
            // Never trust a size: ENet bounds reassembly by maximumPacketSize, and we check
            // again here before copying a byte.
            if (packet->dataLength > m_config.max_packet_bytes) {
                ++m_counters.oversize_received;
                enet_packet_destroy(packet);
                return false;
            }
            if (event.channelID >= kChannelCount) {
                ++m_counters.bad_channel_received;
                enet_packet_destroy(packet);
                return false;
            }
            out.kind = TransportEvent::Kind::Receive;
            out.peer = idOf(event.peer);
            out.channel = Channel(event.channelID);
            out.bytes.assign(packet->data, packet->data + packet->dataLength);
            enet_packet_destroy(packet);
            break;
        }
        case ENET_EVENT_TYPE_DISCONNECT:
            out.kind = TransportEvent::Kind::Disconnect;
            out.peer = idOf(event.peer);
            // A disconnect we started is a bye too (ENet reports it with data 0).
            out.reason = event.data == kByeData || event.peer->eventData == kByeData
                             ? DisconnectReason::Bye
                             : DisconnectReason::Timeout;
            event.peer->data = nullptr;  // the slot may be reused for a new connection
            break;
        case ENET_EVENT_TYPE_NONE:
            return false;
    }
    sink(std::move(out));
    return true;
}

void Transport::disconnect(PeerId id) {
    if (ENetPeer* peer = find(id)) {
        peer->eventData = kByeData;                  // marks it ours, see handle()
        enet_peer_disconnect_later(peer, kByeData);  // queued Refuse/Bye go out first
    }
}

void Transport::disconnectAll() {
    for (size_t i = 0; i < m_host->peerCount; ++i) {
        ENetPeer* p = &m_host->peers[i];
        if (p->state == ENET_PEER_STATE_CONNECTED) {
            p->eventData = kByeData;
            enet_peer_disconnect_later(p, kByeData);
        }
    }
}

size_t Transport::connectedPeers() const {
    // Not host->connectedPeers: enet_peer_disconnect() lowers that at once, before the
    // disconnect command has gone out; a peer still disconnecting must keep being serviced.
    size_t n = 0;
    for (size_t i = 0; i < m_host->peerCount; ++i) {
        const ENetPeerState state = m_host->peers[i].state;
        if (state != ENET_PEER_STATE_DISCONNECTED && state != ENET_PEER_STATE_ZOMBIE) ++n;
    }
    return n;
}

}  // namespace lantern::net
