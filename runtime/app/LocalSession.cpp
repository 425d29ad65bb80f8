#include "app/LocalSession.h"

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "telemetry/Report.h"

extern char** environ;

namespace lantern::app {

namespace {

struct Child {
    pid_t pid = -1;
    std::filesystem::path log;
};

Result<Child> spawn(const std::vector<std::string>& args, const std::filesystem::path& log) {
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);  // no console
    posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    Child c;
    c.log = log;
    const int rc = posix_spawn(&c.pid, "/proc/self/exe", &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (rc != 0) return makeError("cannot start " + args[1] + ": " + std::strerror(rc));
    return c;
}

int waitChild(pid_t pid) {
    int status = 0;
    if (waitpid(pid, &status, 0) != pid) return -1;
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

// Waits up to `seconds` for a child; false if it is still running.
bool waitFor(pid_t pid, double seconds, int& code) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
        int status = 0;
        const pid_t r = waitpid(pid, &status, WNOHANG);
        if (r == pid) {
            code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            return true;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

// The port from the host's "listening on ADDR:PORT" line; 0 if the line has none.
uint16_t portOf(const std::string& line) {
    const size_t at = line.find("listening on ");
    if (at == std::string::npos) return 0;
    const size_t space = line.find(' ', at + 13);
    const std::string address = line.substr(at + 13, space - at - 13);
    const size_t colon = address.rfind(':');
    if (colon == std::string::npos) return 0;
    const unsigned long port = std::strtoul(address.c_str() + colon + 1, nullptr, 10);
    return port <= 65535 ? uint16_t(port) : 0;
}

// Waits for the host to say where it listens; the port it bound, or 0 when it died or
// did not listen within `seconds` (then it is killed and exit_code says how it ended).
uint16_t waitForListening(pid_t host, const std::filesystem::path& log, double seconds,
                          int& exit_code) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
        std::ifstream in(log);
        std::string line;
        while (std::getline(in, line))
            if (const uint16_t port = portOf(line); port != 0) return port;
        int status = 0;
        if (waitpid(host, &status, WNOHANG) == host) {
            exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
            return 0;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    kill(host, SIGKILL);
    exit_code = waitChild(host);
    return 0;
}

std::vector<nlohmann::json> readLines(const std::filesystem::path& file) {
    std::vector<nlohmann::json> out;
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
        auto j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded()) out.push_back(std::move(j));
    }
    return out;
}

void countDrop(std::map<std::string, uint64_t>& drops, const nlohmann::json& r) {
    drops[r.value("stage", "?") + "/" + r.value("reason", "?")] += r.value("count", 1ull);
}

void addNumbers(std::map<std::string, std::vector<double>>& fields, const nlohmann::json& r) {
    for (const auto& [key, value] : r.items())
        if (value.is_number()) fields[key].push_back(value.get<double>());
}

void readPeer(PeerSummary& p, const std::vector<nlohmann::json>& lines) {
    for (const auto& r : lines) {
        const std::string kind = r.value("kind", "");
        if (kind == "peer_frame" && r.value("shown", 0) == 1) {
            if (r.value("input_to_photon_ms", -1.0) >= 0)
                p.input_to_photon_ms.push_back(r["input_to_photon_ms"]);
            if (r.contains("age_ms")) p.age_ms.push_back(r["age_ms"]);
            p.bytes.push_back(r.value("bytes", 0.0));
            p.decode_ms.push_back(r.value("decode_ms", 0.0));
            addNumbers(p.shown_fields, r);
        } else if (kind == "drop") {
            countDrop(p.drops, r);
        } else if (kind == "peer_exit") {
            p.frames_shown = r.value("frames_shown", 0ull);
            p.frames_complete = r.value("frames_complete", 0ull);
            p.frames_partial = r.value("frames_partial", 0ull);
            p.frames_dropped = r.value("frames_dropped", 0ull);
            p.seconds = r.value("seconds", 0.0);
        }
    }
}

void readTelemetry(LocalSessionResult& result, const std::filesystem::path& dir) {
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        const std::string file = entry.path().filename().string();
        if (file.rfind("telemetry-", 0) != 0 || entry.path().extension() != ".jsonl") continue;
        const auto lines = readLines(entry.path());
        if (lines.empty()) continue;
        if (lines.front().value("role", "") == "host") {
            result.host_telemetry = entry.path();
            for (const auto& r : lines) {
                const std::string kind = r.value("kind", "");
                if (kind == "drop") countDrop(result.host_drops, r);
                if (kind == "host_stream_frame") {
                    result.host_bytes_per_frame.push_back(r.value("bytes", 0.0));
                    result.host_encode_ms.push_back(r.value("encode_ms", 0.0));
                    addNumbers(result.host_stream_fields, r);
                }
            }
            continue;
        }
        std::string name;
        for (const auto& r : lines)
            if (r.value("kind", "") == "role") name = r.value("name", "");
        for (PeerSummary& p : result.peers) {
            if (p.name == name) {
                p.telemetry = entry.path();
                readPeer(p, lines);
            }
        }
    }
}

}  // namespace

Result<LocalSessionResult> runLocalSession(const LocalSessionDesc& d) {
    std::error_code ec;
    std::filesystem::create_directories(d.out_dir, ec);
    if (ec) return makeError(d.out_dir.string() + ": " + ec.message());
    LocalSessionResult result;
    const std::string dir = d.out_dir.string();
    std::vector<std::string> host = {"lantern", "host", "--headless", "--bind", "127.0.0.1",
                                     // The kernel picks a free port as the host binds
                                     // it; the host's log says which.
                                     "--port", "0", "--max-peers",
                                     std::to_string(std::max(d.peers, 1u)), "--telemetry-dir", dir};
    if (d.max_kbps) host.insert(host.end(), {"--max-kbps", std::to_string(d.max_kbps)});
    host.insert(host.end(), d.host_args.begin(), d.host_args.end());
    result.host_log = d.out_dir / "host.log";
    auto host_child = spawn(host, result.host_log);
    if (!host_child) return makeError(host_child.error());
    // Peers join once the host listens (loading the scene and building pipelines takes
    // seconds on a CPU device); a host that dies or never listens ends the session.
    result.port = waitForListening(host_child->pid, result.host_log, 120.0, result.host_exit_code);
    if (result.port == 0)
        return makeError("the host did not start listening; see " + result.host_log.string());
    const std::string port = std::to_string(result.port);
    std::vector<Child> peers;
    const std::string size = std::to_string(d.width) + "x" + std::to_string(d.height);
    for (uint32_t i = 0; i < d.peers; ++i) {
        PeerSummary p;
        p.name = "bot" + std::to_string(i + 1);
        p.log = d.out_dir / (p.name + ".log");
        std::vector<std::string> join = {"lantern",
                                         "join",
                                         "127.0.0.1:" + port,
                                         "--bot",
                                         "--name",
                                         p.name,
                                         "--seed",
                                         std::to_string(i + 1),
                                         "--seconds",
                                         std::to_string(int(d.seconds + 0.5)),
                                         "--size",
                                         size,
                                         "--telemetry-dir",
                                         dir};
        if (d.headless) join.push_back("--headless");
        auto c = spawn(join, p.log);
        if (!c) {
            kill(host_child->pid, SIGINT);
            waitChild(host_child->pid);
            return makeError(c.error());
        }
        peers.push_back(*c);
        result.peers.push_back(std::move(p));
    }
    for (size_t i = 0; i < peers.size(); ++i) {
        // A peer stops itself after --seconds; one that hangs is killed, and says so.
        if (!waitFor(peers[i].pid, d.seconds + 30.0, result.peers[i].exit_code)) {
            kill(peers[i].pid, SIGKILL);
            result.peers[i].exit_code = waitChild(peers[i].pid);
        }
    }
    kill(host_child->pid, SIGINT);
    if (!waitFor(host_child->pid, 20.0, result.host_exit_code)) {
        kill(host_child->pid, SIGKILL);
        result.host_exit_code = waitChild(host_child->pid);
    }
    readTelemetry(result, d.out_dir);
    return result;
}

std::string formatSessionTable(const LocalSessionResult& r) {
    using telemetry::percentile;
    std::string out;
    char line[512];
    std::snprintf(line, sizeof line, "%-6s %7s %6s %9s %9s %9s %9s %9s %9s  %s\n", "peer", "frames",
                  "fps", "i2p p50", "i2p p95", "strm p50", "strm p95", "KB/frame", "partial",
                  "drops by reason");
    out += line;
    for (const PeerSummary& p : r.peers) {
        std::string drops;
        for (const auto& [reason, n] : p.drops) drops += reason + " " + std::to_string(n) + ", ";
        if (drops.empty())
            drops = "none";
        else
            drops.resize(drops.size() - 2);
        std::snprintf(
            line, sizeof line, "%-6s %7llu %6.1f %7.0fms %7.0fms %7.0fms %7.0fms %9.1f %9llu  %s\n",
            p.name.c_str(), (unsigned long long)p.frames_shown,
            p.seconds > 0 ? double(p.frames_shown) / p.seconds : 0.0,
            percentile(p.input_to_photon_ms, 50), percentile(p.input_to_photon_ms, 95),
            percentile(p.age_ms, 50), percentile(p.age_ms, 95), percentile(p.bytes, 50) / 1024.0,
            (unsigned long long)p.frames_partial, drops.c_str());
        out += line;
    }
    std::string host_drops;
    for (const auto& [reason, n] : r.host_drops)
        host_drops += reason + " " + std::to_string(n) + ", ";
    if (!host_drops.empty()) host_drops.resize(host_drops.size() - 2);
    out += "host drops: " + (host_drops.empty() ? std::string("none") : host_drops) + "\n";
    out +=
        "i2p = input-to-photon on the peer's clock; strm = streaming overhead, host readback → "
        "peer present\n";
    return out;
}

}  // namespace lantern::app
