// Half-open ENet connections for the hardening tests: raw UDP datagrams shaped like an
// ENet 1.3 CONNECT, sent from sockets bound to loopback addresses (127.0.0.2, ...: all of
// 127/8 is this machine's), which never answer the host's VERIFY_CONNECT, as a spoofed
// source would not. Loopback only, a bounded number of datagrams.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace lantern::test {

class HalfOpenConnects {
public:
    HalfOpenConnects() = default;
    ~HalfOpenConnects() {
        for (int fd : m_fds) close(fd);
    }
    HalfOpenConnects(const HalfOpenConnects&) = delete;
    HalfOpenConnects& operator=(const HalfOpenConnects&) = delete;

    // `count` CONNECTs to 127.0.0.1:`port`, each from its own socket on `from_ip` (so
    // each is a new connection to ENet). False if a socket could not be made or bound.
    bool send(const std::string& from_ip, uint16_t port, int count) {
        for (int i = 0; i < count; ++i) {
            const int fd = socket(AF_INET, SOCK_DGRAM, 0);
            if (fd < 0) return false;
            m_fds.push_back(fd);
            sockaddr_in src{};
            src.sin_family = AF_INET;
            if (inet_pton(AF_INET, from_ip.c_str(), &src.sin_addr) != 1) return false;
            if (bind(fd, reinterpret_cast<sockaddr*>(&src), sizeof src) != 0) return false;
            sockaddr_in dst{};
            dst.sin_family = AF_INET;
            dst.sin_port = htons(port);
            dst.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
            const std::vector<uint8_t> d = datagram(++m_connect_id);
            if (sendto(fd, d.data(), d.size(), 0, reinterpret_cast<sockaddr*>(&dst), sizeof dst) !=
                ssize_t(d.size()))
                return false;
        }
        return true;
    }

private:
    // ENet 1.3 wire layout (enet/protocol.h), network byte order: protocol header (peer id
    // 0xFFF = "none yet", with the sent-time flag; sent time), then one CONNECT command
    // (command 2 with the acknowledge flag, channel 0xFF, reliable sequence 1) and its
    // fields. No checksum: ENet's default host has none.
    static std::vector<uint8_t> datagram(uint32_t connect_id) {
        std::vector<uint8_t> b;
        const auto u8 = [&](uint8_t v) { b.push_back(v); };
        const auto u16 = [&](uint16_t v) { u8(uint8_t(v >> 8)), u8(uint8_t(v)); };
        const auto u32 = [&](uint32_t v) { u16(uint16_t(v >> 16)), u16(uint16_t(v)); };
        u16(0x8000 | 0x0FFF);       // ENET_PROTOCOL_HEADER_FLAG_SENT_TIME | MAXIMUM_PEER_ID
        u16(1234);                  // sent time
        u8(0x80 | 2);               // CONNECT | ENET_PROTOCOL_COMMAND_FLAG_ACKNOWLEDGE
        u8(0xFF);                   // channel
        u16(1);                     // reliable sequence number
        u16(0);                     // outgoing peer id
        u8(0xFF), u8(0xFF);         // incoming / outgoing session id
        u32(1200);                  // mtu
        u32(32768);                 // window size
        u32(4);                     // channel count
        u32(0), u32(0);             // bandwidth in / out
        u32(5000), u32(2), u32(2);  // throttle interval, acceleration, deceleration
        u32(connect_id);
        u32(0);  // data
        return b;
    }

    std::vector<int> m_fds;
    uint32_t m_connect_id = 0x5EED0000u;
};

}  // namespace lantern::test
