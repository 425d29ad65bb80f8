// Transport: one ENet host with Lantern's four channels (PROTOCOL.md, "Channels").
//
// Bytes in, bytes out: decoding and validation belong to Wire.h. The transport only
// enforces the channel modes, a hard size bound on every packet in either direction, the
// ~1.5 s peer timeout and "no throttle drops" (see Transport.cpp, configurePeer), and, on
// a server, the limits on half-open connections (a CONNECT whose handshake never
// completes, e.g. from a spoofed address): each is forgotten after half_open_timeout_ms
// instead of ENet's ~30 s, and one address holds at most max_half_open_per_address.
//
// Threads: NOT thread-safe, like ENet itself. Exactly one thread may create, use and
// destroy a Transport; in Lantern that is the NetThread (NetThread.h), which owns it.
// Ownership/lifetime: owns the ENetHost; destroying the Transport destroys the host
// without telling peers (they see a timeout) unless disconnectAll() ran first.
// Time: stamps nothing itself; the caller passes receive times (no wall clock here).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "net/Messages.h"

typedef struct _ENetHost ENetHost;
typedef struct _ENetPeer ENetPeer;

namespace lantern::net {

// Our own connection id: never reused within a process run (ENet reuses peer slots).
// 0 means "no peer".
using PeerId = uint32_t;

// Largest message any row of the receive table allows (JpegTables, 2061) with headroom;
// anything larger is refused on send and dropped on receive.
inline constexpr size_t kDefaultMaxPacketBytes = 4096;
inline constexpr uint32_t kPeerTimeoutMs = 1500;
// A half-open connection (our VERIFY_CONNECT never acknowledged) holds an ENet slot for
// at most this long; ENet's default is 5-30 s (~31 s measured), long enough for eight
// spoofed datagrams to keep a host's every slot busy.
inline constexpr uint32_t kHalfOpenTimeoutMs = 1500;
inline constexpr size_t kMaxHalfOpenPerAddress = 2;

enum class TransportRole : uint8_t { Server, Client };
enum class DisconnectReason : uint8_t { Timeout, Bye };

struct TransportConfig {
    TransportRole role = TransportRole::Server;
    // Server: address to bind ("127.0.0.1", or "" / "0.0.0.0" for any); port 0 picks a
    // free port (read it back with boundPort()). Client: the server to connect to.
    std::string host = "127.0.0.1";
    uint16_t port = 0;
    // Server: ENet peer slots, half-open and unadmitted connections included (a host
    // gives more slots than seats and decides "full" itself); a client uses 1.
    size_t max_peers = 8;
    size_t max_packet_bytes = kDefaultMaxPacketBytes;
    uint32_t timeout_ms = kPeerTimeoutMs;
    uint32_t half_open_timeout_ms = kHalfOpenTimeoutMs;         // server
    size_t max_half_open_per_address = kMaxHalfOpenPerAddress;  // server; 0 = no cap
};

struct TransportEvent {
    enum class Kind : uint8_t { Connect, Receive, Disconnect };
    Kind kind = Kind::Receive;
    PeerId peer = 0;
    std::string address;  // Connect: "ip:port"
    Channel channel = Channel::Control;
    std::vector<uint8_t> bytes;  // Receive
    DisconnectReason reason = DisconnectReason::Timeout;
};

struct TransportCounters {
    uint64_t oversize_received = 0;  // packets above max_packet_bytes, dropped unread
    uint64_t bad_channel_received = 0;
    uint64_t send_refused = 0;     // unknown peer, oversize, or ENet refused the packet
    uint64_t half_open_reset = 0;  // half-open connections forgotten: over the per-address cap
};

class Transport {
public:
    using EventSink = std::function<void(TransportEvent&&)>;

    // Creates the host (and, for a client, starts connecting). Returns nullptr with a
    // reason in `error` if the address does not resolve or the socket cannot bind; a bind
    // failure names the system's reason ("Address already in use").
    static std::unique_ptr<Transport> create(const TransportConfig& config, std::string& error);
    ~Transport();
    Transport(const Transport&) = delete;
    Transport& operator=(const Transport&) = delete;

    // The port actually bound (useful after binding port 0).
    uint16_t boundPort() const;
    // The ENet host's UDP socket, for the owner to wait on (poll) between services; it
    // stays ENet's: never read, written or closed through this.
    int socketFd() const;
    // Queues one packet with the channel's ENet mode; false (and counted) if refused.
    bool send(PeerId peer, Channel channel, std::span<const uint8_t> bytes);
    // Sends queued packets now instead of at the next service.
    void flush();
    // One enet_host_service with `timeout_ms`, then every already-pending event; each
    // event goes to `sink`. At most `max_events` events per call so a flood cannot starve
    // the caller's outgoing work.
    void service(uint32_t timeout_ms, const EventSink& sink, int max_events = 256);
    // Polite disconnect (the remote sees reason Bye); the local Disconnect event follows
    // from service() once acknowledged or timed out.
    void disconnect(PeerId peer);
    void disconnectAll();
    // Peers connected or still disconnecting (their bye not yet acknowledged).
    size_t connectedPeers() const;
    const TransportCounters& counters() const { return m_counters; }

private:
    Transport() = default;
    bool handle(const void* enet_event, const EventSink& sink);
    void configurePeer(ENetPeer* peer);
    void limitHalfOpen();
    PeerId idOf(ENetPeer* peer);
    ENetPeer* find(PeerId peer) const;

    ENetHost* m_host = nullptr;
    TransportConfig m_config;
    PeerId m_next_id = 1;
    TransportCounters m_counters;
};

}  // namespace lantern::net
