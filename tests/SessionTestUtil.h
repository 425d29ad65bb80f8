// Real `lantern host` / `lantern join` processes on loopback for the integration tests:
// spawn with output to a log file, wait with a bound, read telemetry JSONL back. Hosts
// bind port 0 and the tests read the port the kernel gave from the host's log.
#pragma once

#include <signal.h>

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
#include "image/Image.h"
#include "image/ImageCompare.h"
#include "session/ChildProcess.h"
#include "telemetry/Jsonl.h"

namespace lantern::test {

namespace fs = std::filesystem;

inline fs::path sessionDir(const std::string& name) {
    const fs::path dir = fs::path(LANTERN_BINARY_DIR) / "test-output" / "session" / name;
    fs::remove_all(dir);
    fs::create_directories(dir);
    return dir;
}

// A child `lantern` process (session::ChildProcess, the one spawner) with the test's
// defaults: build/lantern, output to `log`; REQUIRE-free so a failed start shows as
// started() == false.
class Process {
public:
    // `argv` after the program; the program is build/lantern unless `program` is given.
    // With `console`, the child's stdin is a pipe that write() feeds; else /dev/null.
    Process(std::vector<std::string> args, fs::path log, std::string program = lanternProgram(),
            bool console = false) {
        session::SpawnDesc d;
        d.args = std::move(args);
        d.program = program;
        d.log = std::move(log);
        d.console = console;
        auto c = session::ChildProcess::spawn(d);
        if (c) m_child = std::move(*c);
    }
    bool write(const std::string& line) const { return m_child && m_child->writeLine(line); }
    bool started() const { return m_child != nullptr; }
    void signal(int sig) const {
        if (m_child) m_child->signal(sig);
    }
    // The exit code, or -1 if it did not end within `seconds`; 128+n for signal n.
    int wait(double seconds) { return m_child ? m_child->wait(seconds) : -1; }
    std::string log() const { return m_child ? m_child->log() : std::string(); }
    // Waits until the log contains `text` (true) or `seconds` pass (false).
    bool waitForLog(const std::string& text, double seconds) const {
        return m_child && m_child->waitForLog(text, seconds);
    }

private:
    std::unique_ptr<session::ChildProcess> m_child;
};

inline std::vector<nlohmann::json> readJsonl(const fs::path& file) {
    return telemetry::readRecords(file);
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
    return telemetry::recordsOfKind(lines, kind);
}

// A UDP port free on loopback now, for programs that take a fixed port (the UDP relay's
// --listen, a play session's discovery port); one taken between this and their bind makes
// them fail loudly. Hosts bind port 0 instead (hostArgs, listeningPort).
inline uint16_t freeLoopbackUdpPort() {
    const uint16_t port = session::pickFreeUdpPort();
    REQUIRE(port != 0);
    return port;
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
