// NetLab: namespaces, veths, a bridge; nftables loss and tc tbf caps (NetNamespaces.h).
#include "NetNamespaces.h"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <regex>
#include <sstream>
#include <thread>

extern char** environ;

namespace lantern::test {

namespace {

constexpr const char* kNetnsDir = "/var/run/netns";
constexpr const char* kLossTable = "lantern_fault";
constexpr size_t kMaxOutput = 64 * 1024;

std::string joined(const std::vector<std::string>& argv) {
    std::string s;
    for (const auto& a : argv) s += (s.empty() ? "" : " ") + a;
    return s;
}

// A failed step, with the command and what it printed.
Error stepError(const std::vector<std::string>& argv, const CommandOutput& out) {
    std::string text = out.output;
    while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
    return Error{"`" + joined(argv) + "` exited " + std::to_string(out.code) +
                 (text.empty() ? "" : ": " + text)};
}

Result<void> step(const std::vector<std::string>& argv, const std::string& input = {}) {
    const CommandOutput out = runCommand(argv, 20.0, input);
    if (out.code != 0) return stepError(argv, out);
    return {};
}

bool processAlive(long pid) {
    return pid > 0 && (kill(pid_t(pid), 0) == 0 || errno == EPERM);
}

// IPv4 prefixes (a.b.c.d or a.b.c.d/len) anywhere in the machine's addresses and routes,
// including "via" gateways: over-cautious on purpose, the lab only needs one free /24.
std::vector<std::pair<uint32_t, int>> machinePrefixes() {
    std::vector<std::pair<uint32_t, int>> out;
    const std::regex ipv4(R"((\d+)\.(\d+)\.(\d+)\.(\d+)(?:/(\d+))?)");
    for (const auto& argv :
         {std::vector<std::string>{"ip", "-4", "-o", "addr", "show"},
          std::vector<std::string>{"ip", "-4", "route", "show", "table", "all"}}) {
        const std::string text = runCommand(argv, 10.0).output;
        for (auto it = std::sregex_iterator(text.begin(), text.end(), ipv4);
             it != std::sregex_iterator(); ++it) {
            const auto& m = *it;
            uint32_t a = 0;
            bool valid = true;
            for (int i = 1; i <= 4; ++i) {
                const unsigned long v = std::stoul(m[i]);
                valid = valid && v <= 255;
                a = (a << 8) | uint32_t(v & 255);
            }
            const int len = m[5].matched ? std::stoi(m[5]) : 32;
            if (valid && len >= 0 && len <= 32) out.push_back({a, len});
        }
    }
    return out;
}

bool overlaps(uint32_t a, int a_len, uint32_t b, int b_len) {
    const int len = std::min(a_len, b_len);
    const uint32_t mask = len == 0 ? 0 : ~uint32_t(0) << (32 - len);
    return (a & mask) == (b & mask);
}

std::atomic<uint32_t> g_lab_counter{0};

}  // namespace

CommandOutput runCommand(const std::vector<std::string>& argv, double seconds,
                         const std::string& input) {
    CommandOutput result;
    int out_pipe[2], in_pipe[2] = {-1, -1};
    if (argv.empty() || pipe2(out_pipe, O_CLOEXEC) != 0) return result;
    if (!input.empty() && pipe2(in_pipe, O_CLOEXEC) != 0) {
        close(out_pipe[0]), close(out_pipe[1]);
        return result;
    }
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    if (in_pipe[0] >= 0)
        posix_spawn_file_actions_adddup2(&actions, in_pipe[0], 0);
    else
        posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 1);
    posix_spawn_file_actions_adddup2(&actions, out_pipe[1], 2);
    std::vector<std::string> args = argv;
    std::vector<char*> cargv;
    for (auto& a : args) cargv.push_back(a.data());
    cargv.push_back(nullptr);
    pid_t pid = -1;
    const int spawned = posix_spawnp(&pid, cargv[0], &actions, nullptr, cargv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    close(out_pipe[1]);
    if (in_pipe[0] >= 0) {
        close(in_pipe[0]);
        // Small inputs (nft rule sets): one write fits the pipe's buffer; a child that
        // does not read it sees the command fail, which the caller reports.
        if (spawned == 0) {
            const ssize_t written = ::write(in_pipe[1], input.data(), input.size());
            (void)written;
        }
        close(in_pipe[1]);
    }
    if (spawned != 0) {
        close(out_pipe[0]);
        result.output = "cannot start " + argv[0] + ": " + std::strerror(spawned);
        return result;
    }
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    bool open = true, exited = false;
    int status = 0;
    while (!exited) {
        if (open) {
            pollfd p{out_pipe[0], POLLIN, 0};
            if (poll(&p, 1, 20) > 0) {
                char buf[4096];
                const ssize_t n = read(out_pipe[0], buf, sizeof buf);
                if (n <= 0)
                    open = false;
                else if (result.output.size() < kMaxOutput)
                    result.output.append(buf, size_t(n));
            }
        } else {
            std::this_thread::sleep_for(std::chrono::milliseconds(5));
        }
        if (waitpid(pid, &status, WNOHANG) == pid) exited = true;
        if (!exited && std::chrono::steady_clock::now() > until) {
            kill(pid, SIGKILL);
            waitpid(pid, &status, 0);
            close(out_pipe[0]);
            result.output += "\n(killed after " + std::to_string(seconds) + " s)";
            return result;
        }
    }
    // Whatever is left in the pipe after the exit.
    for (char buf[4096]; open;) {
        pollfd p{out_pipe[0], POLLIN, 0};
        if (poll(&p, 1, 0) <= 0) break;
        const ssize_t n = read(out_pipe[0], buf, sizeof buf);
        if (n <= 0) break;
        if (result.output.size() < kMaxOutput) result.output.append(buf, size_t(n));
    }
    close(out_pipe[0]);
    result.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    return result;
}

const NetnsProbe& netnsProbe() {
    static const NetnsProbe probe = [] {
        NetnsProbe p;
        if (geteuid() != 0) {
            p.reason = "not root (euid " + std::to_string(geteuid()) +
                       "): network namespaces need CAP_SYS_ADMIN and CAP_NET_ADMIN";
            return p;
        }
        for (const auto& [tool, package] :
             {std::pair{"ip", "iproute2"}, std::pair{"tc", "iproute2"},
              std::pair{"nft", "nftables"}}) {
            if (runCommand({"sh", "-c", std::string("command -v ") + tool}, 5.0).code != 0) {
                p.reason = std::string(tool) + " not found (Debian package " + package +
                           "; tools/lantern.sh setup installs it)";
                return p;
            }
        }
        auto lab = NetLab::create(1);
        if (!lab) {
            p.reason = "cannot make a namespace with a veth and a bridge: " + lab.error();
            return p;
        }
        p.ok = true;
        return p;
    }();
    return probe;
}

bool netnsSkipOrFail(const std::string& what) {
    const NetnsProbe& p = netnsProbe();
    if (p.ok) return true;
    const char* require = std::getenv("LANTERN_REQUIRE_NETNS");
    if (require != nullptr && std::string(require) == "1")
        FAIL("LANTERN_REQUIRE_NETNS=1 but network namespaces are not permitted: " << p.reason);
    std::fprintf(stderr, "%s: %s: network namespaces not permitted here: %s\n", kSkipMarker,
                 what.c_str(), p.reason.c_str());
    MESSAGE(kSkipMarker << ": " << what << ": network namespaces not permitted: " << p.reason);
    return false;
}

Result<std::unique_ptr<NetLab>> NetLab::create(uint32_t nodes) {
    removeStale();
    std::unique_ptr<NetLab> lab(new NetLab());
    if (auto r = lab->build(nodes); !r) return Error{r.error()};  // the destructor cleans up
    return lab;
}

Result<void> NetLab::build(uint32_t nodes) {
    if (nodes == 0 || nodes > 200)
        return Error{"NetLab: 1-200 nodes, not " + std::to_string(nodes)};
    const auto taken = machinePrefixes();
    bool found = false;
    for (uint32_t x = 0; x < 256 && !found; ++x) {
        const uint32_t net = (10u << 24) | (213u << 16) | (x << 8);
        found = true;
        for (const auto& [a, len] : taken)
            if (overlaps(a, len, net, 24)) found = false;
        if (found) m_third_octet = x;
    }
    if (!found) return Error{"NetLab: every /24 of 10.213/16 overlaps the machine's routes"};
    const std::string id = std::string(kNetLabPrefix) + std::to_string(getpid()) + "x" +
                           std::to_string(g_lab_counter.fetch_add(1));
    m_bridge = id + "-br";
    if (auto r = step({"ip", "netns", "add", m_bridge}); !r) {
        m_bridge.clear();  // not ours to delete
        return r;
    }
    for (const auto& argv :
         {std::vector<std::string>{"ip", "-n", m_bridge, "link", "set", "lo", "up"},
          {"ip", "-n", m_bridge, "link", "add", "br0", "type", "bridge"},
          {"ip", "-n", m_bridge, "link", "set", "br0", "up"}})
        if (auto r = step(argv); !r) return r;
    m_loss_table.assign(nodes, false);
    for (uint32_t i = 0; i < nodes; ++i) {
        const std::string ns = id + "-n" + std::to_string(i);
        if (auto r = step({"ip", "netns", "add", ns}); !r) return r;
        m_nodes.push_back(ns);
        const std::string port = "p" + std::to_string(i);
        for (const auto& argv :
             {std::vector<std::string>{"ip", "-n", ns, "link", "set", "lo", "up"},
              {"ip", "-n", m_bridge, "link", "add", port, "type", "veth", "peer", "name",
               kNetLabIface, "netns", ns},
              {"ip", "-n", m_bridge, "link", "set", port, "master", "br0", "up"},
              {"ip", "-n", ns, "addr", "add", address(i) + "/24", "broadcast", broadcast(), "dev",
               kNetLabIface},
              {"ip", "-n", ns, "link", "set", kNetLabIface, "up"}})
            if (auto r = step(argv); !r) return r;
    }
    return {};
}

NetLab::~NetLab() {
    for (const std::string& ns : m_nodes) runCommand({"ip", "netns", "delete", ns}, 10.0);
    if (!m_bridge.empty()) runCommand({"ip", "netns", "delete", m_bridge}, 10.0);
}

std::string NetLab::address(uint32_t node) const {
    return "10.213." + std::to_string(m_third_octet) + "." + std::to_string(node + 1);
}
std::string NetLab::broadcast() const {
    return "10.213." + std::to_string(m_third_octet) + ".255";
}
std::string NetLab::subnet() const {
    return "10.213." + std::to_string(m_third_octet) + ".0/24";
}

std::vector<std::string> NetLab::inside(uint32_t node, std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {"ip", "netns", "exec", ns(node)});
    return argv;
}

CommandOutput NetLab::run(uint32_t node, const std::vector<std::string>& argv,
                          double seconds) const {
    return runCommand(inside(node, argv), seconds);
}

bool NetLab::runIn(uint32_t node, const std::function<void()>& fn, std::string& error) const {
    bool ok = false;
    std::thread thread([&] {
        const std::string path = std::string(kNetnsDir) + "/" + ns(node);
        const int fd = open(path.c_str(), O_RDONLY | O_CLOEXEC);
        if (fd < 0 || setns(fd, CLONE_NEWNET) != 0) {
            error = "cannot enter " + path + ": " + std::strerror(errno);
            if (fd >= 0) close(fd);
            return;
        }
        close(fd);
        ok = true;
        fn();
    });
    thread.join();
    return ok;
}

Result<void> NetLab::setLoss(uint32_t node, uint32_t percent, LinkDirection dir) {
    if (percent > 100) return Error{"loss " + std::to_string(percent) + " % is not a percentage"};
    if (auto r = clearLoss(node); !r) return r;
    if (percent == 0) return {};
    const std::string t = std::string("inet ") + kLossTable;
    // 100 % is a plain drop: nft refuses `numgen random mod 100 < 100` (past the range).
    const std::string match =
        percent == 100 ? std::string() : "numgen random mod 100 < " + std::to_string(percent) + " ";
    std::string rules = "table " + t + " {\n";
    if (dir != LinkDirection::Out)
        rules += "  chain in { type filter hook input priority 0; policy accept;\n    iifname \"" +
                 std::string(kNetLabIface) + "\" " + match + "counter drop\n  }\n";
    if (dir != LinkDirection::In)
        rules +=
            "  chain out { type filter hook output priority 0; policy accept;\n    oifname \"" +
            std::string(kNetLabIface) + "\" " + match + "counter drop\n  }\n";
    rules += "}\n";
    if (auto r = step(inside(node, {"nft", "-f", "-"}), rules); !r) return r;
    m_loss_table.at(node) = true;
    return {};
}

Result<void> NetLab::clearLoss(uint32_t node) {
    if (!m_loss_table.at(node)) return {};
    if (auto r = step(inside(node, {"nft", "delete", "table", "inet", kLossTable})); !r) return r;
    m_loss_table.at(node) = false;
    return {};
}

int64_t NetLab::lossDropped(uint32_t node) const {
    if (!m_loss_table.at(node)) return -1;
    const CommandOutput out = run(node, {"nft", "list", "table", "inet", kLossTable}, 10.0);
    if (out.code != 0) return -1;
    int64_t sum = 0;
    const std::regex counter(R"(counter packets (\d+))");
    for (auto it = std::sregex_iterator(out.output.begin(), out.output.end(), counter);
         it != std::sregex_iterator(); ++it)
        sum += std::stoll((*it)[1]);
    return sum;
}

Result<void> NetLab::setRate(uint32_t node, uint32_t kbit, uint32_t burst_bytes,
                             uint32_t latency_ms) {
    return step(inside(node, {"tc", "qdisc", "replace", "dev", kNetLabIface, "root", "tbf", "rate",
                              std::to_string(kbit) + "kbit", "burst", std::to_string(burst_bytes),
                              "latency", std::to_string(latency_ms) + "ms"}));
}

Result<void> NetLab::clearRate(uint32_t node) {
    // Deleting the root qdisc puts the default back; "nothing to delete" is fine.
    const auto argv = inside(node, {"tc", "qdisc", "del", "dev", kNetLabIface, "root"});
    const CommandOutput out = runCommand(argv, 10.0);
    if (out.code != 0 && out.output.find("handle of zero") == std::string::npos &&
        out.output.find("No such file") == std::string::npos)
        return stepError(argv, out);
    return {};
}

std::string NetLab::rateStats(uint32_t node) const {
    return run(node, {"tc", "-s", "qdisc", "show", "dev", kNetLabIface}, 10.0).output;
}

int64_t NetLab::txBytes(uint32_t node) const {
    // `ip netns exec` mounts the namespace's own /sys, so this is lab0 of that node.
    const CommandOutput out =
        run(node, {"cat", std::string("/sys/class/net/") + kNetLabIface + "/statistics/tx_bytes"});
    if (out.code != 0 || out.output.empty()) return -1;
    return std::strtoll(out.output.c_str(), nullptr, 10);
}

std::vector<std::string> NetLab::listNamespaces(const std::string& prefix) {
    std::vector<std::string> out;
    std::error_code ec;
    for (const auto& e : std::filesystem::directory_iterator(kNetnsDir, ec)) {
        const std::string name = e.path().filename().string();
        if (name.rfind(prefix, 0) == 0) out.push_back(name);
    }
    return out;
}

size_t NetLab::removeStale() {
    const std::regex ours("^" + std::string(kNetLabPrefix) + R"((\d+)x\d+-.*)");
    size_t removed = 0;
    for (const std::string& name : listNamespaces()) {
        std::smatch m;
        if (!std::regex_match(name, m, ours)) continue;
        const long pid = std::strtol(m[1].str().c_str(), nullptr, 10);
        if (pid <= 0 || pid > 0x7fffffff || processAlive(pid)) continue;
        // What that run left running inside (its hosts, peers, relays) goes first.
        std::istringstream pids(runCommand({"ip", "netns", "pids", name}, 10.0).output);
        for (long p = 0; pids >> p;)
            if (p > 1) kill(pid_t(p), SIGKILL);
        if (runCommand({"ip", "netns", "delete", name}, 10.0).code == 0) ++removed;
    }
    return removed;
}

}  // namespace lantern::test
