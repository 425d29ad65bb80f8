// ChildProcess: one child process (a `lantern` subcommand, usually) with its output in a
// log file: the one spawner behind `lantern demo`, `lantern bench --stream|--election`,
// the play cluster and the integration tests. Contract: owned and used by one thread;
// posix_spawn (no fork of a multi-threaded parent's state beyond exec); stdin is
// /dev/null or, with `console`, a pipe that writeLine() feeds; stdout and stderr go to
// `log`. The destructor kills (SIGKILL) and reaps a child that is still running, so no
// child outlives its owner by accident.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "core/Result.h"

namespace lantern::session {

struct SpawnDesc {
    // argv after the program: {"play", "--headless", ...}.
    std::vector<std::string> args;
    // Empty: this program (/proc/self/exe). A prefix runs the program through another
    // one, e.g. {"ip", "netns", "exec", "ns1"} (the namespace harness).
    std::filesystem::path program;
    std::vector<std::string> prefix;
    std::filesystem::path log;  // stdout + stderr (truncated); required
    bool console = false;       // stdin is a pipe (writeLine), else /dev/null
};

class ChildProcess {
public:
    static Result<std::unique_ptr<ChildProcess>> spawn(const SpawnDesc& desc);
    ~ChildProcess();
    ChildProcess(const ChildProcess&) = delete;
    ChildProcess& operator=(const ChildProcess&) = delete;

    pid_t pid() const { return m_pid; }
    bool exited() const { return m_exited; }
    void signal(int sig) const;
    // The exit code once it ended within `seconds` (128 + n for signal n), else -1 (still
    // running). Polls every 20 ms.
    int wait(double seconds);
    // wait(); if still running then SIGKILL and reap. The exit code.
    int waitOrKill(double seconds);
    bool writeLine(const std::string& line) const;
    const std::filesystem::path& logPath() const { return m_log; }
    std::string log() const;
    // True once the log contains `text`; false after `seconds`, or at once if the child
    // exited without writing it.
    bool waitForLog(const std::string& text, double seconds);

private:
    ChildProcess() = default;
    pid_t m_pid = -1;
    int m_stdin = -1;
    std::filesystem::path m_log;
    bool m_exited = false;
    int m_code = -1;
};

// A UDP port free on loopback right now (a child binds it a moment later); 0 if none.
uint16_t pickFreeUdpPort();
// The running program's path (/proc/self/exe resolved).
std::filesystem::path selfProgram();

}  // namespace lantern::session
