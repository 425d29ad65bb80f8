// Real `lantern host` / `lantern join` processes on loopback for the integration tests:
// spawn with output to a log file, wait with a bound, read telemetry JSONL back. Hosts
// bind port 0 and the tests read the port the kernel gave from the host's log.
#pragma once

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <doctest/doctest.h>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "GpuTestUtil.h"
#include "app/LocalSession.h"
#include "image/Image.h"
#include "image/ImageCompare.h"

extern char** environ;

namespace lantern::test {

namespace fs = std::filesystem;

inline fs::path sessionDir(const std::string& name) {
    const fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "session" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

class Process {
public:
    // `argv` after the program; the program is build/lantern unless `program` is given.
    // With `console`, the child's stdin is a pipe that write() feeds; else /dev/null.
    Process(std::vector<std::string> args, fs::path log, std::string program = lanternProgram(),
            bool console = false)
        : m_log(std::move(log)) {
        args.insert(args.begin(), program);
        posix_spawn_file_actions_t actions;
        posix_spawn_file_actions_init(&actions);
        int pipe_fds[2] = {-1, -1};
        if (console && pipe(pipe_fds) == 0) {
            posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], 0);
            posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
            m_stdin = pipe_fds[1];
        } else {
            posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
        }
        posix_spawn_file_actions_addopen(&actions, 1, m_log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                         0644);
        posix_spawn_file_actions_adddup2(&actions, 1, 2);
        std::vector<char*> argv;
        for (auto& a : args) argv.push_back(a.data());
        argv.push_back(nullptr);
        if (posix_spawn(&m_pid, program.c_str(), &actions, nullptr, argv.data(), environ) != 0)
            m_pid = -1;
        posix_spawn_file_actions_destroy(&actions);
        if (pipe_fds[0] >= 0) close(pipe_fds[0]);
    }
    // A line to the child's console (its stdin).
    bool write(const std::string& line) const {
        const std::string text = line + "\n";
        return m_stdin >= 0 && ::write(m_stdin, text.data(), text.size()) == ssize_t(text.size());
    }
    ~Process() {
        if (m_stdin >= 0) close(m_stdin);
        if (m_pid > 0 && !m_exited) {
            kill(m_pid, SIGKILL);
            waitpid(m_pid, nullptr, 0);
        }
    }
    Process(const Process&) = delete;
    Process& operator=(const Process&) = delete;

    bool started() const { return m_pid > 0; }
    void signal(int sig) const { kill(m_pid, sig); }
    // The exit code, or -1 if it did not end within `seconds`; 128+n for signal n.
    int wait(double seconds) {
        const auto until =
            std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (!m_exited && std::chrono::steady_clock::now() < until) {
            int status = 0;
            if (waitpid(m_pid, &status, WNOHANG) == m_pid) {
                m_exited = true;
                m_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
                break;
            }
            std::this_thread::sleep_for(std::chrono::milliseconds(20));
        }
        return m_exited ? m_code : -1;
    }
    std::string log() const {
        std::ifstream in(m_log);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
    }
    // Waits until the log contains `text` (true) or `seconds` pass (false).
    bool waitForLog(const std::string& text, double seconds) const {
        const auto until =
            std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        while (std::chrono::steady_clock::now() < until) {
            if (log().find(text) != std::string::npos) return true;
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        return false;
    }

private:
    pid_t m_pid = -1;
    int m_stdin = -1;
    fs::path m_log;
    bool m_exited = false;
    int m_code = -1;
};

inline std::vector<nlohmann::json> readJsonl(const fs::path& file) {
    std::vector<nlohmann::json> out;
    std::ifstream in(file);
    std::string line;
    while (std::getline(in, line)) {
        auto j = nlohmann::json::parse(line, nullptr, false);
        if (!j.is_discarded()) out.push_back(std::move(j));
    }
    return out;
}

// Every telemetry file in `dir` whose first record has this role ("host" / "peer").
inline std::vector<fs::path> telemetryFiles(const fs::path& dir, const std::string& role) {
    std::vector<fs::path> out;
    for (const auto& e : fs::directory_iterator(dir)) {
        if (e.path().extension() != ".jsonl") continue;
        const auto lines = readJsonl(e.path());
        if (!lines.empty() && lines.front().value("role", "") == role) out.push_back(e.path());
    }
    return out;
}

inline std::vector<nlohmann::json> records(const std::vector<nlohmann::json>& lines,
                                           const std::string& kind) {
    std::vector<nlohmann::json> out;
    for (const auto& r : lines)
        if (r.value("kind", "") == kind) out.push_back(r);
    return out;
}

// A UDP port free on loopback now, for programs that take a fixed port (the UDP relay's
// --listen); one taken between this and their bind makes them fail loudly. Hosts bind
// port 0 instead (hostArgs, listeningPort).
inline uint16_t freeLoopbackUdpPort() {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    REQUIRE(fd >= 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    const bool ok = bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                    getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
    close(fd);
    REQUIRE(ok);
    return ntohs(a.sin_port);
}

// A headless host on loopback, telemetry into `dir`. It binds port 0: the kernel picks a
// free port as the socket is bound, so nothing can take it between a pick and the bind
// (the old pick-then-close could); read it back with listeningPort().
inline std::vector<std::string> hostArgs(const fs::path& dir, std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"host",   "--headless", "--bind",          "127.0.0.1",
                                  "--port", "0",          "--telemetry-dir", dir.string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

// The port from the host's "listening on ADDR:PORT" line; 0 if none within `seconds`.
inline uint16_t listeningPort(const Process& host, double seconds) {
    const std::regex line("listening on [^ ]*:([0-9]+)");
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < until) {
        const std::string log = host.log();
        std::smatch m;
        if (std::regex_search(log, m, line)) {
            const unsigned long port = std::stoul(m[1]);
            return port > 0 && port <= 65535 ? uint16_t(port) : 0;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return 0;
}

inline std::vector<std::string> joinArgs(uint16_t port, const fs::path& dir,
                                         const std::string& name,
                                         std::vector<std::string> extra = {}) {
    std::vector<std::string> a = {"join",       "127.0.0.1:" + std::to_string(port),
                                  "--headless", "--name",
                                  name,         "--telemetry-dir",
                                  dir.string()};
    a.insert(a.end(), extra.begin(), extra.end());
    return a;
}

inline double rmseOf(const fs::path& a, const fs::path& b) {
    auto ia = readPng(a), ib = readPng(b);
    REQUIRE_MESSAGE(ia, a.string());
    REQUIRE_MESSAGE(ib, b.string());
    return compareImages(*ia, *ib).rmse;
}

}  // namespace lantern::test
