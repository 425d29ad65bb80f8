// A small non-blocking IPv4 UDP socket for the network harness tests: send datagrams to
// loopback or to a NetLab namespace's addresses, receive with a bound. Opened on the
// calling thread, so inside NetLab::runIn it lives in that node's namespace.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <string>
#include <vector>

namespace lantern::test {

inline uint64_t nowMicros() {
    return uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count());
}

inline sockaddr_in ipv4(const std::string& address, uint16_t port) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(port);
    inet_pton(AF_INET, address.c_str(), &a.sin_addr);
    return a;
}

class UdpSocket {
public:
    // Bound to address:port (port 0: any), non-blocking; broadcast allowed when asked.
    UdpSocket(const std::string& address, uint16_t port, bool broadcast = false) {
        m_fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        const int one = 1, big = 4 << 20;
        setsockopt(m_fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
        setsockopt(m_fd, SOL_SOCKET, SO_RCVBUF, &big, sizeof big);
        if (broadcast) setsockopt(m_fd, SOL_SOCKET, SO_BROADCAST, &one, sizeof one);
        const sockaddr_in a = ipv4(address, port);
        m_ok = m_fd >= 0 && bind(m_fd, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0;
    }
    ~UdpSocket() {
        if (m_fd >= 0) close(m_fd);
    }
    UdpSocket(const UdpSocket&) = delete;
    UdpSocket& operator=(const UdpSocket&) = delete;

    bool ok() const { return m_ok; }
    uint16_t port() const {
        sockaddr_in a{};
        socklen_t len = sizeof a;
        getsockname(m_fd, reinterpret_cast<sockaddr*>(&a), &len);
        return ntohs(a.sin_port);
    }
    bool sendTo(const std::string& address, uint16_t port, const std::vector<uint8_t>& bytes) {
        const sockaddr_in a = ipv4(address, port);
        return sendto(m_fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&a),
                      sizeof a) == ssize_t(bytes.size());
    }
    bool sendTo(const sockaddr_in& a, const std::vector<uint8_t>& bytes) {
        return sendto(m_fd, bytes.data(), bytes.size(), 0, reinterpret_cast<const sockaddr*>(&a),
                      sizeof a) == ssize_t(bytes.size());
    }
    // One datagram if one arrives within `timeout_ms` (0: only if one is there now).
    bool receive(std::vector<uint8_t>& out, int timeout_ms, sockaddr_in* from = nullptr) {
        pollfd p{m_fd, POLLIN, 0};
        if (poll(&p, 1, timeout_ms) <= 0) return false;
        out.resize(65536);
        sockaddr_in a{};
        socklen_t len = sizeof a;
        const ssize_t n =
            recvfrom(m_fd, out.data(), out.size(), 0, reinterpret_cast<sockaddr*>(&a), &len);
        if (n < 0) return false;
        out.resize(size_t(n));
        if (from) *from = a;
        return true;
    }

private:
    int m_fd = -1;
    bool m_ok = false;
};

}  // namespace lantern::test
