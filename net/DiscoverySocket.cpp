// DiscoverySocket.cpp: POSIX sockets and getifaddrs. See DiscoverySocket.h.
#include "net/DiscoverySocket.h"

#include <arpa/inet.h>
#include <ifaddrs.h>
#include <net/if.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>

namespace lantern::net {
namespace {

// 127.255.255.255: the loopback network's broadcast address. With SO_REUSEADDR every
// socket on the port hears it; 127.0.0.1 would reach only one of them.
constexpr uint32_t kLoopbackBroadcast = 0x7FFFFFFFu;

std::string errnoText(int err) {
    return std::strerror(err);
}

Ipv4Endpoint endpointOf(const sockaddr_in& a) {
    return {ntohl(a.sin_addr.s_addr), ntohs(a.sin_port)};
}

sockaddr_in sockaddrOf(const Ipv4Endpoint& e) {
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(e.ip);
    a.sin_port = htons(e.port);
    return a;
}

void addTarget(std::vector<BroadcastTarget>& out, const char* name, uint32_t broadcast) {
    for (const BroadcastTarget& t : out)
        if (t.interface == name && t.to.ip == broadcast) return;  // one per address
    out.push_back({name, if_nametoindex(name), {broadcast, 0}});
}

// The broadcast address of one getifaddrs entry, if it is an IPv4 address of an interface
// that is up and can broadcast (loopback counts: it broadcasts to 127.255.255.255).
bool broadcastOf(const ifaddrs& ifa, uint32_t& broadcast) {
    if (!ifa.ifa_addr || ifa.ifa_addr->sa_family != AF_INET || !(ifa.ifa_flags & IFF_UP))
        return false;
    if (ifa.ifa_flags & IFF_LOOPBACK) {
        broadcast = kLoopbackBroadcast;
        return true;
    }
    if (!(ifa.ifa_flags & IFF_BROADCAST) || !ifa.ifa_broadaddr) return false;
    broadcast = ntohl(reinterpret_cast<const sockaddr_in*>(ifa.ifa_broadaddr)->sin_addr.s_addr);
    return true;
}

// Why `name` has no target: missing (naming those that exist), down, or no IPv4 broadcast.
std::string whyNoTarget(const ifaddrs* list, const std::string& name) {
    std::vector<std::string> names;
    bool found = false, up = false;
    for (const ifaddrs* ifa = list; ifa; ifa = ifa->ifa_next) {
        if (std::find(names.begin(), names.end(), ifa->ifa_name) == names.end())
            names.push_back(ifa->ifa_name);
        if (name != ifa->ifa_name) continue;
        found = true;
        up = up || (ifa->ifa_flags & IFF_UP);
    }
    if (!found) {
        std::string have;
        for (const std::string& n : names) have += (have.empty() ? "" : ", ") + n;
        return "discovery: no interface named '" + name + "' (have: " + have + ")";
    }
    if (!up) return "discovery: interface '" + name + "' is down";
    return "discovery: interface '" + name + "' has no IPv4 broadcast address";
}

}  // namespace

std::vector<std::string> parseInterfaceList(std::string_view list, std::string& error) {
    std::vector<std::string> names;
    if (list == "all") return names;
    if (list.empty()) {
        error = "discovery: empty interface list (use 'all' or names)";
        return names;
    }
    size_t start = 0;
    while (start <= list.size()) {
        const size_t comma = std::min(list.find(',', start), list.size());
        const std::string name(list.substr(start, comma - start));
        if (name.empty() || name.size() >= IFNAMSIZ) {
            error = "discovery: bad interface name '" + name + "' in '" + std::string(list) + "'";
            return {};
        }
        if (std::find(names.begin(), names.end(), name) == names.end()) names.push_back(name);
        start = comma + 1;
    }
    return names;
}

std::vector<BroadcastTarget> resolveBroadcastTargets(const std::vector<std::string>& interfaces,
                                                     std::string& error) {
    ifaddrs* list = nullptr;
    if (getifaddrs(&list) != 0) {
        error = "discovery: cannot list network interfaces: " + errnoText(errno);
        return {};
    }
    std::vector<BroadcastTarget> targets;
    for (const ifaddrs* ifa = list; ifa; ifa = ifa->ifa_next) {
        uint32_t broadcast = 0;
        if (!broadcastOf(*ifa, broadcast)) continue;
        const bool wanted = interfaces.empty() || std::find(interfaces.begin(), interfaces.end(),
                                                            ifa->ifa_name) != interfaces.end();
        if (wanted) addTarget(targets, ifa->ifa_name, broadcast);
    }
    for (const std::string& name : interfaces) {
        auto has = [&](const BroadcastTarget& t) { return t.interface == name; };
        if (std::none_of(targets.begin(), targets.end(), has)) {
            error = whyNoTarget(list, name);
            targets.clear();
            break;
        }
    }
    freeifaddrs(list);
    return targets;
}

std::unique_ptr<DiscoverySocket> DiscoverySocket::open(const DiscoveryConfig& config,
                                                       std::string& error) {
    std::unique_ptr<DiscoverySocket> s(new DiscoverySocket());
    s->m_interfaces = config.interfaces;
    std::string why;
    s->m_targets = resolveBroadcastTargets(config.interfaces, why);
    if (!why.empty()) {
        error = why;
        return nullptr;
    }
    const std::string where = "UDP 0.0.0.0:" + std::to_string(config.port);
    auto fail = [&](const char* what) {
        error = std::string("discovery: ") + what + " " + where + ": " + errnoText(errno);
        return nullptr;
    };
    s->m_fd = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
    if (s->m_fd < 0) return fail("cannot open");
    const int on = 1;
    // SO_REUSEADDR: every process on the port gets each broadcast. SO_BROADCAST: sending to
    // a broadcast address is refused without it. IP_PKTINFO: the arrival interface, so a
    // datagram from an interface that was not chosen can be dropped.
    if (setsockopt(s->m_fd, SOL_SOCKET, SO_REUSEADDR, &on, sizeof on) != 0 ||
        setsockopt(s->m_fd, SOL_SOCKET, SO_BROADCAST, &on, sizeof on) != 0 ||
        setsockopt(s->m_fd, IPPROTO_IP, IP_PKTINFO, &on, sizeof on) != 0)
        return fail("cannot set socket options on");
    sockaddr_in any = sockaddrOf({INADDR_ANY, config.port});
    if (::bind(s->m_fd, reinterpret_cast<const sockaddr*>(&any), sizeof any) != 0)
        return fail("cannot bind");
    socklen_t len = sizeof any;
    if (getsockname(s->m_fd, reinterpret_cast<sockaddr*>(&any), &len) != 0)
        return fail("cannot read the port of");
    s->m_port = ntohs(any.sin_port);
    for (BroadcastTarget& t : s->m_targets) t.to.port = s->m_port;
    return s;
}

DiscoverySocket::~DiscoverySocket() {
    if (m_fd >= 0) ::close(m_fd);
}

bool DiscoverySocket::refreshTargets(std::string& error) {
    std::string why;
    std::vector<BroadcastTarget> targets = resolveBroadcastTargets(m_interfaces, why);
    if (!why.empty()) {
        error = why;
        return false;
    }
    for (BroadcastTarget& t : targets) t.to.port = m_port;
    m_targets = std::move(targets);
    return true;
}

size_t DiscoverySocket::send(std::span<const uint8_t> bytes, std::string& error) {
    error.clear();
    size_t reached = 0;
    for (const BroadcastTarget& t : m_targets) {
        const sockaddr_in to = sockaddrOf(t.to);
        const ssize_t n = ::sendto(m_fd, bytes.data(), bytes.size(), 0,
                                   reinterpret_cast<const sockaddr*>(&to), sizeof to);
        if (n == ssize_t(bytes.size())) {
            ++reached, ++m_counters.sent;
            continue;
        }
        ++m_counters.send_failed;
        if (error.empty())
            error = "discovery: cannot send to " + t.to.text() + " (" + t.interface +
                    "): " + (n < 0 ? errnoText(errno) : "short send");
    }
    return reached;
}

bool DiscoverySocket::chosen(unsigned ifindex) const {
    if (m_interfaces.empty()) return true;  // the default listens everywhere
    return std::any_of(m_targets.begin(), m_targets.end(),
                       [&](const BroadcastTarget& t) { return t.ifindex == ifindex; });
}

size_t DiscoverySocket::receive(std::vector<Datagram>& out, size_t max_datagrams) {
    size_t got = 0;
    // Bounded in attempts, not only in datagrams kept, so neither junk from other
    // interfaces nor queued errors can keep the caller here.
    for (size_t attempt = 0; attempt < max_datagrams; ++attempt) {
        uint8_t buffer[kDiscoveryReceiveBytes];
        alignas(cmsghdr) uint8_t control[CMSG_SPACE(sizeof(in_pktinfo))];
        sockaddr_in from{};
        iovec iov{buffer, sizeof buffer};
        msghdr msg{};
        msg.msg_name = &from;
        msg.msg_namelen = sizeof from;
        msg.msg_iov = &iov;
        msg.msg_iovlen = 1;
        msg.msg_control = control;
        msg.msg_controllen = sizeof control;
        const ssize_t n = ::recvmsg(m_fd, &msg, 0);
        if (n < 0) {
            if (errno == EAGAIN || errno == EWOULDBLOCK) break;
            ++m_counters.receive_errors;
            continue;
        }
        unsigned ifindex = 0;
        for (cmsghdr* c = CMSG_FIRSTHDR(&msg); c; c = CMSG_NXTHDR(&msg, c))
            if (c->cmsg_level == IPPROTO_IP && c->cmsg_type == IP_PKTINFO)
                ifindex = unsigned(reinterpret_cast<const in_pktinfo*>(CMSG_DATA(c))->ipi_ifindex);
        if (!chosen(ifindex)) {
            ++m_counters.other_interface;
            continue;
        }
        out.push_back({std::vector<uint8_t>(buffer, buffer + n), endpointOf(from)});
        ++m_counters.received, ++got;
    }
    return got;
}

}  // namespace lantern::net
