// FaultSession: the processes of one network fault case — a headless host and thin peers
// (bots), each in a NetLab namespace (node 0 hosts, node i > 0 is peer i), or all on
// loopback when `lab` is null — plus tools/udp-relay where a case wants delay, and every
// process's telemetry in one folder for FaultStats.h to read.
//
// How a process is started is one function (Launcher): today `lantern host` / `lantern
// join`; a `lantern play` variant supplies its own (each node runs play, the election
// picks the host) and reuses the faults and the checks, which read roles from telemetry.
//
// Contract: test thread only. Every process is killed (SIGKILL) when the session is
// destroyed, before the NetLab that holds their namespaces; declare the NetLab first.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <memory>
#include <string>
#include <vector>

#include "NetNamespaces.h"
#include "SessionTestUtil.h"
#include "net/Messages.h"

namespace lantern::test {

inline std::string relayProgram() {
    return std::string(LANTERN_BINARY_DIR) + "/udp-relay";
}

inline std::string ipProgram() {
    static const std::string path = [] {
        std::string p = runCommand({"sh", "-c", "command -v ip"}, 5.0).output;
        while (!p.empty() && (p.back() == '\n' || p.back() == ' ')) p.pop_back();
        return p.empty() ? std::string("/usr/sbin/ip") : p;
    }();
    return path;
}

// The relay's last line: its counts as JSON (null if it has not exited yet).
inline nlohmann::json relayCounts(const Process& relay) {
    const std::string log = relay.log();
    const size_t at = log.rfind("\n{");
    if (at == std::string::npos) return {};
    return nlohmann::json::parse(log.substr(at + 1), nullptr, false);
}

enum class Role : uint8_t { Host, Peer };

struct LaunchSpec {
    Role role = Role::Peer;
    uint32_t node = 0;               // NetLab node (ignored on loopback)
    std::string name;                // peer name; "host" for the host
    std::string host_address;        // what a peer dials (HOST:PORT); the host's bind address
    uint16_t port = 0;               // the host's port
    std::vector<std::string> extra;  // role-specific flags (size, seconds, fps, ...)
};
// The `lantern` arguments (after the program) for one process.
using Launcher = std::vector<std::string> (*)(const LaunchSpec&, const fs::path& dir);

inline std::vector<std::string> hostJoinLauncher(const LaunchSpec& s, const fs::path& dir) {
    std::vector<std::string> a;
    if (s.role == Role::Host) {
        // --seconds: a host outlives no test, even one killed before it could stop it.
        a = {"host",   "--headless",           "--bind",    s.host_address,
             "--port", std::to_string(s.port), "--seconds", "300"};
    } else {
        a = {"join", s.host_address, "--headless", "--bot", "--name", s.name};
    }
    a.insert(a.end(), {"--telemetry-dir", dir.string()});
    a.insert(a.end(), s.extra.begin(), s.extra.end());
    return a;
}

class FaultSession {
public:
    // `lab` null: every process on loopback. `name` names the output folder.
    FaultSession(const std::string& name, NetLab* lab, Launcher launcher = hostJoinLauncher)
        : m_dir(sessionDir("netfault-" + name)), m_lab(lab), m_launcher(launcher) {
        // On loopback the host binds port 0 and startHost() reads back the port it got.
        m_port = lab ? net::kDefaultPort : 0;
    }

    const fs::path& dir() const { return m_dir; }
    NetLab* lab() const { return m_lab; }
    uint16_t port() const { return m_port; }
    std::string hostAddress() const { return m_lab ? m_lab->address(0) : "127.0.0.1"; }
    std::string hostEndpoint() const { return hostAddress() + ":" + std::to_string(m_port); }

    // `lantern host --headless` on node 0; with `console`, write() feeds its stdin.
    Process& startHost(std::vector<std::string> extra, bool console = false) {
        LaunchSpec s{Role::Host, 0, "host", hostAddress(), m_port, std::move(extra)};
        m_host = spawn(0, m_launcher(s, m_dir), m_dir / "host.log", console);
        if (m_port == 0) {
            m_port = listeningPort(*m_host, 60);
            REQUIRE_MESSAGE(m_port != 0, m_host->log());
        }
        return *m_host;
    }
    Process& host() { return *m_host; }

    // A relay on `node` (loopback: in this namespace) from 127.0.0.1:<port> to the host;
    // returns the endpoint a peer on that node dials. Waits until it listens.
    std::string startRelay(uint32_t node, std::vector<std::string> relay_args) {
        const uint16_t port = uint16_t(m_lab ? 47400 + node : freeLoopbackUdpPort());
        const std::string listen = "127.0.0.1:" + std::to_string(port);
        std::vector<std::string> args = {"--listen", listen, "--to", hostEndpoint()};
        args.insert(args.end(), relay_args.begin(), relay_args.end());
        const fs::path log = m_dir / ("relay" + std::to_string(node) + ".log");
        m_relays.push_back(spawnProgram(node, relayProgram(), std::move(args), log, false));
        REQUIRE_MESSAGE(m_relays.back()->waitForLog("udp-relay: ", 10), m_relays.back()->log());
        return listen;
    }
    Process& relay(size_t i) { return *m_relays.at(i); }

    // `lantern join --bot --headless` on `node`, dialing `endpoint` (default: the host).
    Process& startPeer(uint32_t node, const std::string& name, std::vector<std::string> extra,
                       std::string endpoint = {}) {
        LaunchSpec s{Role::Peer, node,
                     name,       endpoint.empty() ? hostEndpoint() : endpoint,
                     m_port,     std::move(extra)};
        m_peers.push_back(spawn(node, m_launcher(s, m_dir), m_dir / (name + ".log"), false));
        return *m_peers.back();
    }
    Process& peer(size_t i) { return *m_peers.at(i); }
    size_t peerCount() const { return m_peers.size(); }

    // Every peer exits 0 within `seconds`; then the host is stopped with SIGINT and exits 0.
    void finish(double seconds) {
        for (auto& p : m_peers) CHECK_MESSAGE(p->wait(seconds) == 0, p->log());
        m_host->signal(SIGINT);
        CHECK_MESSAGE(m_host->wait(30) == 0, m_host->log());
        for (auto& r : m_relays) {
            r->signal(SIGINT);
            CHECK_MESSAGE(r->wait(10) == 0, r->log());
        }
    }

private:
    std::unique_ptr<Process> spawn(uint32_t node, std::vector<std::string> args,
                                   const fs::path& log, bool console) {
        return spawnProgram(node, lanternProgram(), std::move(args), log, console);
    }
    std::unique_ptr<Process> spawnProgram(uint32_t node, const std::string& program,
                                          std::vector<std::string> args, const fs::path& log,
                                          bool console) {
        if (!m_lab) return std::make_unique<Process>(std::move(args), log, program, console);
        args.insert(args.begin(), {"netns", "exec", m_lab->ns(node), program});
        return std::make_unique<Process>(std::move(args), log, ipProgram(), console);
    }

    fs::path m_dir;
    NetLab* m_lab;
    Launcher m_launcher;
    uint16_t m_port = 0;
    std::unique_ptr<Process> m_host;
    std::vector<std::unique_ptr<Process>> m_relays;
    std::vector<std::unique_ptr<Process>> m_peers;
};

}  // namespace lantern::test
