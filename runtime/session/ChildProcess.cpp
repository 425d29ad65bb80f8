#include "session/ChildProcess.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <sstream>
#include <thread>

extern char** environ;

namespace lantern::session {

namespace {

int exitCodeOf(int status) {
    if (WIFEXITED(status)) return WEXITSTATUS(status);
    return 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
}

}  // namespace

std::filesystem::path selfProgram() {
    std::error_code ec;
    auto p = std::filesystem::read_symlink("/proc/self/exe", ec);
    return ec ? std::filesystem::path("/proc/self/exe") : p;
}

Result<std::unique_ptr<ChildProcess>> ChildProcess::spawn(const SpawnDesc& d) {
    if (d.log.empty()) return makeError("spawn: no log file given");
    std::unique_ptr<ChildProcess> c(new ChildProcess());
    c->m_log = d.log;
    const std::string program = d.program.empty() ? selfProgram().string() : d.program.string();
    std::vector<std::string> args = d.prefix;
    args.push_back(program);
    args.insert(args.end(), d.args.begin(), d.args.end());
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    int pipe_fds[2] = {-1, -1};
    if (d.console && pipe(pipe_fds) == 0) {
        posix_spawn_file_actions_adddup2(&actions, pipe_fds[0], 0);
        posix_spawn_file_actions_addclose(&actions, pipe_fds[1]);
        c->m_stdin = pipe_fds[1];
    } else {
        posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
    }
    posix_spawn_file_actions_addopen(&actions, 1, d.log.c_str(), O_WRONLY | O_CREAT | O_TRUNC,
                                     0644);
    posix_spawn_file_actions_adddup2(&actions, 1, 2);
    std::vector<char*> argv;
    for (auto& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    // With a prefix the first word is looked up on PATH ("ip"); without, it is a path.
    const int rc =
        d.prefix.empty()
            ? posix_spawn(&c->m_pid, program.c_str(), &actions, nullptr, argv.data(), environ)
            : posix_spawnp(&c->m_pid, args[0].c_str(), &actions, nullptr, argv.data(), environ);
    posix_spawn_file_actions_destroy(&actions);
    if (pipe_fds[0] >= 0) close(pipe_fds[0]);
    if (rc != 0) {
        c->m_pid = -1;
        return makeError("cannot start " + args[0] + " " +
                         (d.args.empty() ? std::string() : d.args[0]) + ": " + std::strerror(rc));
    }
    return c;
}

ChildProcess::~ChildProcess() {
    if (m_stdin >= 0) close(m_stdin);
    if (m_pid > 0 && !m_exited) {
        kill(m_pid, SIGKILL);
        waitpid(m_pid, nullptr, 0);
    }
}

void ChildProcess::signal(int sig) const {
    if (m_pid > 0 && !m_exited) kill(m_pid, sig);
}

int ChildProcess::wait(double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (!m_exited && m_pid > 0) {
        int status = 0;
        if (waitpid(m_pid, &status, WNOHANG) == m_pid) {
            m_exited = true;
            m_code = exitCodeOf(status);
            break;
        }
        if (std::chrono::steady_clock::now() >= until) break;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return m_exited ? m_code : -1;
}

int ChildProcess::waitOrKill(double seconds) {
    if (wait(seconds) >= 0) return m_code;
    signal(SIGKILL);
    return wait(10.0);
}

bool ChildProcess::writeLine(const std::string& line) const {
    const std::string text = line + "\n";
    return m_stdin >= 0 && ::write(m_stdin, text.data(), text.size()) == ssize_t(text.size());
}

std::string ChildProcess::log() const {
    std::ifstream in(m_log);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

bool ChildProcess::waitForLog(const std::string& text, double seconds) {
    const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (true) {
        if (log().find(text) != std::string::npos) return true;
        if (wait(0) >= 0) return log().find(text) != std::string::npos;
        if (std::chrono::steady_clock::now() >= until) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
}

uint16_t pickFreeUdpPort() {
    const int fd = socket(AF_INET, SOCK_DGRAM, 0);
    if (fd < 0) return 0;
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    socklen_t len = sizeof a;
    uint16_t port = 0;
    if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
        getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0)
        port = ntohs(a.sin_port);
    close(fd);
    return port;
}

}  // namespace lantern::session
