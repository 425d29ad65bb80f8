// A private Xvfb X server for window tests (Debian's xvfb; tools/lantern.sh setup
// installs it). Each test process picks its own display number from its pid, offset by
// `base` so that two kinds of window test running at once do not collide.
#pragma once

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

namespace lantern::test {

// Starts a private X server on its own display number and stops it at the end.
class XvfbServer {
public:
    explicit XvfbServer(int base = 90) {
        m_display = base + int(getpid() % 100);
        const std::string socket = "/tmp/.X11-unix/X" + std::to_string(m_display);
        m_pid = fork();
        if (m_pid == 0) {
            const std::string display = ":" + std::to_string(m_display);
            execlp("Xvfb", "Xvfb", display.c_str(), "-screen", "0", "1024x768x24", "-nolisten",
                   "tcp", static_cast<char*>(nullptr));
            _exit(127);
        }
        for (int i = 0; i < 100 && access(socket.c_str(), F_OK) != 0; ++i) {
            std::this_thread::sleep_for(std::chrono::milliseconds(50));
        }
        m_ready = access(socket.c_str(), F_OK) == 0;
    }
    ~XvfbServer() {
        if (m_pid > 0) {
            kill(m_pid, SIGTERM);
            waitpid(m_pid, nullptr, 0);
        }
    }
    bool ready() const { return m_ready; }
    std::string display() const { return ":" + std::to_string(m_display); }

private:
    pid_t m_pid = -1;
    int m_display = 0;
    bool m_ready = false;
};

}  // namespace lantern::test
