#include "vk/CpuDriverThreads.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>

#ifdef __linux__
#include <sched.h>
#include <sys/resource.h>
#endif

namespace lantern::vk {

std::string cpuDriverPriorityName(int priority) {
    if (priority >= kCpuDriverIdle) return "SCHED_IDLE";
    if (priority <= 0) return "unchanged";
    return "nice " + std::to_string(priority);
}

#ifdef __linux__
namespace {

// (tid, name) of every thread of this process.
template <typename F>
void forEachThread(F&& f) {
    std::error_code ec;
    for (const auto& entry : std::filesystem::directory_iterator("/proc/self/task", ec)) {
        const std::string tid_text = entry.path().filename().string();
        std::ifstream comm(entry.path() / "comm");
        std::string name;
        if (!std::getline(comm, name)) continue;  // the thread ended meanwhile
        f(std::atoi(tid_text.c_str()), name);
    }
}

bool named(const std::string& name, const std::string& prefix) {
    return name.compare(0, prefix.size(), prefix) == 0;
}

// Empty on success, else what failed.
std::string lower(int tid, int priority) {
    if (priority >= kCpuDriverIdle) {
        if (sched_getscheduler(tid) == SCHED_IDLE) return {};
        sched_param param{};
        if (sched_setscheduler(tid, SCHED_IDLE, &param) == 0) return {};
        return std::string("sched_setscheduler(SCHED_IDLE): ") + std::strerror(errno);
    }
    errno = 0;
    const int now = getpriority(PRIO_PROCESS, id_t(tid));
    if (errno == 0 && now >= priority) return {};
    if (setpriority(PRIO_PROCESS, id_t(tid), priority) == 0) return {};
    return "setpriority(" + std::to_string(priority) + "): " + std::strerror(errno);
}

}  // namespace

CpuDriverThreads lowerCpuDriverThreads(int priority, const std::string& prefix) {
    CpuDriverThreads r;
    if (priority <= 0) return r;
    forEachThread([&](int tid, const std::string& name) {
        if (!named(name, prefix)) return;
        ++r.found;
        const std::string failed = lower(tid, priority);
        if (failed.empty())
            ++r.lowered;
        else if (r.error.empty())
            r.error = "thread " + std::to_string(tid) + " (" + name + "): " + failed;
    });
    return r;
}

std::vector<ThreadPriority> cpuDriverThreadPriority(const std::string& prefix) {
    std::vector<ThreadPriority> out;
    forEachThread([&](int tid, const std::string& name) {
        if (!named(name, prefix)) return;
        errno = 0;
        const int nice = getpriority(PRIO_PROCESS, id_t(tid));
        const int policy = sched_getscheduler(tid);
        if (errno == 0 && policy >= 0) out.push_back({tid, policy == SCHED_IDLE, nice});
    });
    return out;
}

#else

CpuDriverThreads lowerCpuDriverThreads(int, const std::string&) {
    return {};
}
std::vector<ThreadPriority> cpuDriverThreadPriority(const std::string&) {
    return {};
}

#endif

}  // namespace lantern::vk
