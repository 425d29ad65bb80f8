// A private Xvfb X server for window tests (Debian's xvfb; tools/lantern.sh setup
// installs it). Xvfb chooses its own display number with -displayfd: it binds the first
// free one and writes the number to a pipe we hand it, so two tests (or two test runs)
// can never pick the same display, as a number guessed from the pid could.
// Contract: test-only, one per test; ready() says whether the server runs; the
// destructor stops it and reaps it.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>

namespace lantern::test {

class XvfbServer {
public:
    // Waits up to `seconds` for Xvfb to report its display.
    explicit XvfbServer(double seconds = 10.0) {
        int fds[2] = {-1, -1};
        if (pipe2(fds, O_CLOEXEC) != 0) return;
        // Only this copy of the write end (dup clears close-on-exec) reaches Xvfb. Made
        // before fork: the child of a threaded process may only exec.
        const int out = dup(fds[1]);
        const std::string fd = std::to_string(out);
        m_pid = fork();
        if (m_pid == 0) {
            execlp("Xvfb", "Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1024x768x24",
                   "-nolisten", "tcp", static_cast<char*>(nullptr));
            _exit(127);
        }
        close(out);
        close(fds[1]);
        if (m_pid > 0) m_ready = readDisplay(fds[0], seconds);
        close(fds[0]);
    }
    ~XvfbServer() {
        if (m_pid > 0) {
            kill(m_pid, SIGTERM);
            waitpid(m_pid, nullptr, 0);
        }
    }
    XvfbServer(const XvfbServer&) = delete;
    XvfbServer& operator=(const XvfbServer&) = delete;

    bool ready() const { return m_ready; }
    std::string display() const { return ":" + m_display; }

private:
    // Xvfb writes "<number>\n" once it listens; EOF first means it exited.
    bool readDisplay(int fd, double seconds) {
        const auto until =
            std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
        std::string text;
        while (text.find('\n') == std::string::npos) {
            const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
                until - std::chrono::steady_clock::now());
            pollfd p{fd, POLLIN, 0};
            if (left.count() <= 0 || poll(&p, 1, int(left.count())) <= 0) return false;
            char buffer[32];
            const ssize_t n = read(fd, buffer, sizeof buffer);
            if (n <= 0) return false;
            text.append(buffer, size_t(n));
        }
        m_display = text.substr(0, text.find('\n'));
        return !m_display.empty() && m_display.find_first_not_of("0123456789") == std::string::npos;
    }

    pid_t m_pid = -1;
    std::string m_display;
    bool m_ready = false;
};

}  // namespace lantern::test
