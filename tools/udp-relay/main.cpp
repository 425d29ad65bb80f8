// udp-relay: delay and jitter for the fault tests (this kernel has no netem). Listens on
// one IPv4 address:port and forwards every datagram, whole, to another; answers go back
// to the client they belong to (one upstream socket per client address, like a NAT), so
// ENet runs over it unchanged. Each direction has its own DelayLine (delay ± jitter,
// seeded, bounded queue).
//
// Safety: both ends must be loopback (127/8), or test addresses (10.213/16) routed over a
// test lab's `lab0` in a namespace without any gateway route (the tests' own namespaces:
// nothing can leave them); datagrams from other sources are ignored and counted. It stops after
// --seconds (bounded even when nobody stops it), on SIGINT/SIGTERM, and prints one JSON
// line of counts at exit.
#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

#include "DelayLine.h"

using lantern::relay::DelayConfig;
using lantern::relay::DelayLine;
using lantern::relay::DelayStats;
using lantern::relay::Held;

namespace {

constexpr uint32_t kMaxSeconds = 86400;
constexpr size_t kMaxClientsLimit = 256;
constexpr int kMaxReceivesPerWake = 256;  // so a flood cannot starve the releases

volatile sig_atomic_t g_stop = 0;
void onSignal(int) {
    g_stop = 1;
}

uint64_t nowUs() {
    return uint64_t(std::chrono::duration_cast<std::chrono::microseconds>(
                        std::chrono::steady_clock::now().time_since_epoch())
                        .count());
}

// A test lab's link (tests/NetNamespaces.h, tools/netns-lab.sh): the route to `a` goes out
// of an interface named lab0, and this namespace has no gateway route at all (no default),
// so nothing sent to it can leave for a real network. /proc/net/route is this namespace's.
bool onTestLabLink(in_addr a) {
    FILE* f = std::fopen("/proc/net/route", "r");
    if (f == nullptr) return false;
    char line[256];
    bool gateway = false;
    int best_len = -1;  // the longest prefix that matches `a` decides its interface
    std::string best_iface;
    std::fgets(line, sizeof line, f);  // the header
    while (std::fgets(line, sizeof line, f)) {
        char iface[64] = {};
        unsigned dest = 0, gw = 0, flags = 0, refcnt = 0, use = 0, metric = 0, mask = 0;
        if (std::sscanf(line, "%63s %x %x %x %u %u %u %x", iface, &dest, &gw, &flags, &refcnt, &use,
                        &metric, &mask) != 8)
            continue;
        if ((flags & 0x2) != 0 || gw != 0) gateway = true;  // RTF_GATEWAY: a way out
        // Values are the raw network-order words, like in_addr::s_addr.
        const int len = __builtin_popcount(mask);
        if ((a.s_addr & mask) == dest && len > best_len) best_len = len, best_iface = iface;
    }
    std::fclose(f);
    return best_iface == "lab0" && !gateway;
}

bool isLoopback(in_addr a) {
    return (ntohl(a.s_addr) >> 24) == 127;
}
bool isTestRange(in_addr a) {
    return (ntohl(a.s_addr) >> 16) == ((10u << 8) | 213u);
}

struct Options {
    sockaddr_in listen{}, to{};
    DelayConfig up, down;  // up: client → target; down: target → client
    uint32_t seconds = 60;
    size_t max_clients = 16;
};

bool parseEndpoint(const std::string& text, sockaddr_in& out, std::string& error) {
    const size_t colon = text.rfind(':');
    out = {};
    out.sin_family = AF_INET;
    char* end = nullptr;
    const unsigned long port =
        colon == std::string::npos ? 0 : std::strtoul(text.c_str() + colon + 1, &end, 10);
    if (colon == std::string::npos || end == nullptr || *end != '\0' || port == 0 || port > 65535 ||
        inet_pton(AF_INET, text.substr(0, colon).c_str(), &out.sin_addr) != 1) {
        error = "'" + text + "' is not IPV4:PORT";
        return false;
    }
    out.sin_port = htons(uint16_t(port));
    return true;
}

bool parseNumber(const char* text, uint64_t max, uint64_t& out) {
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(text, &end, 10);
    if (errno != 0 || end == text || *end != '\0' || v > max) return false;
    out = v;
    return true;
}

int usage(const std::string& why) {
    std::fprintf(stderr,
                 "udp-relay: %s\n"
                 "usage: udp-relay --listen IP:PORT --to IP:PORT [--delay-ms D] [--jitter-ms J]\n"
                 "         [--up-delay-ms D] [--up-jitter-ms J] [--down-delay-ms D]\n"
                 "         [--down-jitter-ms J] [--keep-order] [--seed S] [--seconds T]\n"
                 "         [--max-queue N] [--max-clients N]\n"
                 "  up = from clients to --to, down = back; --delay-ms/--jitter-ms set both.\n"
                 "  Addresses: 127/8, or 10.213/16 inside a network namespace of a test.\n",
                 why.c_str());
    return 2;
}

// Parses argv; returns 0 on success, else the exit code (after printing why).
int parseOptions(int argc, char** argv, Options& o) {
    bool have_listen = false, have_to = false;
    uint64_t delay = 0, jitter = 0, seed = 1, max_queue = 4096;
    int64_t up_delay = -1, up_jitter = -1, down_delay = -1, down_jitter = -1;
    bool keep_order = false;
    for (int i = 1; i < argc; ++i) {
        const std::string flag = argv[i];
        if (flag == "--keep-order") {
            keep_order = true;
            continue;
        }
        if (flag == "--help") return usage("delay and jitter for UDP, for tests"), 0;
        if (i + 1 >= argc) return usage(flag + " needs a value");
        const char* value = argv[++i];
        std::string error;
        uint64_t n = 0;
        const auto number = [&](uint64_t max) {
            if (parseNumber(value, max, n)) return true;
            error = flag + ": '" + value + "' is not a number in [0, " + std::to_string(max) + "]";
            return false;
        };
        bool ok = true;
        if (flag == "--listen") {
            ok = have_listen = parseEndpoint(value, o.listen, error);
        } else if (flag == "--to") {
            ok = have_to = parseEndpoint(value, o.to, error);
        } else if (flag == "--delay-ms") {
            ok = number(10'000), delay = n;
        } else if (flag == "--jitter-ms") {
            ok = number(10'000), jitter = n;
        } else if (flag == "--up-delay-ms") {
            ok = number(10'000), up_delay = int64_t(n);
        } else if (flag == "--up-jitter-ms") {
            ok = number(10'000), up_jitter = int64_t(n);
        } else if (flag == "--down-delay-ms") {
            ok = number(10'000), down_delay = int64_t(n);
        } else if (flag == "--down-jitter-ms") {
            ok = number(10'000), down_jitter = int64_t(n);
        } else if (flag == "--seed") {
            ok = number(UINT64_MAX), seed = n;
        } else if (flag == "--seconds") {
            ok = number(kMaxSeconds) && n > 0, o.seconds = uint32_t(n);
            if (!ok && error.empty()) error = "--seconds must be at least 1";
        } else if (flag == "--max-queue") {
            ok = number(1'000'000) && n > 0, max_queue = n;
            if (!ok && error.empty()) error = "--max-queue must be at least 1";
        } else if (flag == "--max-clients") {
            ok = number(kMaxClientsLimit) && n > 0, o.max_clients = n;
            if (!ok && error.empty()) error = "--max-clients must be at least 1";
        } else {
            return usage("unknown argument '" + flag + "'");
        }
        if (!ok) return usage(error);
    }
    if (!have_listen || !have_to) return usage("--listen and --to are required");
    for (const sockaddr_in* a : {&o.listen, &o.to}) {
        if (isLoopback(a->sin_addr) || (isTestRange(a->sin_addr) && onTestLabLink(a->sin_addr)))
            continue;
        char text[INET_ADDRSTRLEN] = {};
        inet_ntop(AF_INET, &a->sin_addr, text, sizeof text);
        return usage(std::string("refusing ") + text +
                     (isTestRange(a->sin_addr)
                          ? ": 10.213/16 only on a test lab's lab0 link in a namespace with no "
                            "route out, and this is not one"
                          : ": only loopback (127/8) or the tests' 10.213/16 namespace addresses"));
    }
    const auto direction = [&](int64_t d, int64_t j, uint64_t salt) {
        DelayConfig c;
        c.delay_us = uint32_t((d >= 0 ? uint64_t(d) : delay) * 1000);
        c.jitter_us = uint32_t((j >= 0 ? uint64_t(j) : jitter) * 1000);
        c.keep_order = keep_order;
        c.max_datagrams = max_queue;
        c.seed = seed * 2 + salt;
        return c;
    };
    o.up = direction(up_delay, up_jitter, 0);
    o.down = direction(down_delay, down_jitter, 1);
    return -1;
}

struct Client {
    sockaddr_in address{};
    int fd = -1;  // connected to the target: the kernel keeps other senders out
};

bool sameAddress(const sockaddr_in& a, const sockaddr_in& b) {
    return a.sin_addr.s_addr == b.sin_addr.s_addr && a.sin_port == b.sin_port;
}

std::string format(const sockaddr_in& a) {
    char text[INET_ADDRSTRLEN] = {};
    inet_ntop(AF_INET, &a.sin_addr, text, sizeof text);
    return std::string(text) + ":" + std::to_string(ntohs(a.sin_port));
}

std::string statsJson(const DelayStats& s) {
    char text[320];
    std::snprintf(text, sizeof text,
                  "{\"received\":%llu,\"forwarded\":%llu,\"dropped_full\":%llu,"
                  "\"reordered\":%llu,\"held_min_ms\":%.3f,\"held_mean_ms\":%.3f,"
                  "\"held_max_ms\":%.3f}",
                  (unsigned long long)s.received, (unsigned long long)s.forwarded,
                  (unsigned long long)s.dropped_full, (unsigned long long)s.reordered,
                  s.forwarded ? double(s.held_min_us) / 1000.0 : 0.0,
                  s.forwarded ? double(s.held_sum_us) / double(s.forwarded) / 1000.0 : 0.0,
                  double(s.held_max_us) / 1000.0);
    return text;
}

class Relay {
public:
    explicit Relay(const Options& o) : m_options(o), m_up(o.up), m_down(o.down) {}
    ~Relay() {
        if (m_listen >= 0) close(m_listen);
        for (Client& c : m_clients) close(c.fd);
    }

    bool start(std::string& error) {
        m_listen = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        if (m_listen < 0 || bind(m_listen, reinterpret_cast<const sockaddr*>(&m_options.listen),
                                 sizeof m_options.listen) != 0) {
            error = "cannot listen on " + format(m_options.listen) + ": " + std::strerror(errno);
            return false;
        }
        return true;
    }

    void run() {
        const uint64_t end_us = nowUs() + uint64_t(m_options.seconds) * 1'000'000;
        std::vector<pollfd> fds;
        while (!g_stop) {
            uint64_t now = nowUs();
            if (now >= end_us) break;
            release(now);
            uint64_t wake = end_us;
            if (!m_up.empty()) wake = std::min(wake, m_up.nextReleaseUs());
            if (!m_down.empty()) wake = std::min(wake, m_down.nextReleaseUs());
            fds.assign(1, pollfd{m_listen, POLLIN, 0});
            for (const Client& c : m_clients) fds.push_back(pollfd{c.fd, POLLIN, 0});
            const uint64_t wait_us = wake > now ? wake - now : 0;
            const timespec timeout{time_t(wait_us / 1'000'000), long(wait_us % 1'000'000) * 1000};
            if (ppoll(fds.data(), fds.size(), &timeout, nullptr) < 0 && errno != EINTR) break;
            now = nowUs();
            if (fds[0].revents & POLLIN) receiveFromClients(now);
            for (size_t i = 1; i < fds.size(); ++i)
                if (fds[i].revents & (POLLIN | POLLERR)) receiveFromTarget(i - 1, now);
        }
    }

    void report() const {
        std::printf(
            "{\"relay\":\"%s->%s\",\"clients\":%zu,\"refused_clients\":%llu,"
            "\"foreign_sources\":%llu,\"send_errors\":%llu,\"up\":%s,\"down\":%s}\n",
            format(m_options.listen).c_str(), format(m_options.to).c_str(), m_clients.size(),
            (unsigned long long)m_refused_clients, (unsigned long long)m_foreign,
            (unsigned long long)m_send_errors, statsJson(m_up.stats()).c_str(),
            statsJson(m_down.stats()).c_str());
        std::fflush(stdout);
    }

private:
    // The slot of this client address, opening its upstream socket on first sight.
    int clientSlot(const sockaddr_in& from) {
        for (size_t i = 0; i < m_clients.size(); ++i)
            if (sameAddress(m_clients[i].address, from)) return int(i);
        if (m_clients.size() >= m_options.max_clients) return -1;
        const int fd = socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
        if (fd < 0) return -1;
        if (connect(fd, reinterpret_cast<const sockaddr*>(&m_options.to), sizeof m_options.to) !=
            0) {
            close(fd);
            return -1;
        }
        m_clients.push_back({from, fd});
        return int(m_clients.size() - 1);
    }

    void receiveFromClients(uint64_t now) {
        for (int n = 0; n < kMaxReceivesPerWake; ++n) {
            sockaddr_in from{};
            socklen_t len = sizeof from;
            const ssize_t got = recvfrom(m_listen, m_buffer, sizeof m_buffer, MSG_TRUNC,
                                         reinterpret_cast<sockaddr*>(&from), &len);
            if (got < 0) return;  // EAGAIN: drained
            if (size_t(got) > sizeof m_buffer || from.sin_family != AF_INET) continue;
            if (!isLoopback(from.sin_addr) && !isTestRange(from.sin_addr)) {
                ++m_foreign;
                continue;
            }
            const int slot = clientSlot(from);
            if (slot < 0) {
                ++m_refused_clients;
                continue;
            }
            m_up.push(now, uint32_t(slot), m_buffer, size_t(got));
        }
    }

    void receiveFromTarget(size_t slot, uint64_t now) {
        for (int n = 0; n < kMaxReceivesPerWake; ++n) {
            const ssize_t got = recv(m_clients[slot].fd, m_buffer, sizeof m_buffer, MSG_TRUNC);
            if (got < 0) {
                if (errno == EAGAIN || errno == EWOULDBLOCK) return;  // drained
                ++m_send_errors;  // ECONNREFUSED: the target is not (yet) listening
                continue;
            }
            if (size_t(got) > sizeof m_buffer) continue;
            m_down.push(now, uint32_t(slot), m_buffer, size_t(got));
        }
    }

    void release(uint64_t now) {
        Held h;
        while (m_up.popDue(now, h))
            if (send(m_clients[h.client].fd, h.bytes.data(), h.bytes.size(), 0) < 0)
                ++m_send_errors;
        while (m_down.popDue(now, h)) {
            const sockaddr_in& to = m_clients[h.client].address;
            if (sendto(m_listen, h.bytes.data(), h.bytes.size(), 0,
                       reinterpret_cast<const sockaddr*>(&to), sizeof to) < 0)
                ++m_send_errors;
        }
    }

    Options m_options;
    DelayLine m_up, m_down;
    int m_listen = -1;
    std::vector<Client> m_clients;
    uint64_t m_refused_clients = 0, m_foreign = 0, m_send_errors = 0;
    uint8_t m_buffer[65536];
};

}  // namespace

int main(int argc, char** argv) {
    Options options;
    if (const int rc = parseOptions(argc, argv, options); rc >= 0) return rc;
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigaction(SIGINT, &sa, nullptr);
    sigaction(SIGTERM, &sa, nullptr);
    Relay relay(options);
    std::string error;
    if (!relay.start(error)) {
        std::fprintf(stderr, "udp-relay: %s\n", error.c_str());
        return 1;
    }
    std::printf("udp-relay: %s -> %s, up %u±%u ms, down %u±%u ms%s, for %u s\n",
                format(options.listen).c_str(), format(options.to).c_str(),
                options.up.delay_us / 1000, options.up.jitter_us / 1000,
                options.down.delay_us / 1000, options.down.jitter_us / 1000,
                options.up.keep_order ? " (order kept)" : "", options.seconds);
    std::fflush(stdout);
    relay.run();
    relay.report();
    return 0;
}
