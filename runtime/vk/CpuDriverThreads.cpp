#include "vk/CpuDriverThreads.h"

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

#ifdef __linux__
#include <sys/resource.h>
#endif

namespace lantern::vk {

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

}  // namespace

CpuDriverThreads lowerCpuDriverThreads(int nice, const std::string& prefix) {
    CpuDriverThreads r;
    forEachThread([&](int tid, const std::string& name) {
        if (!named(name, prefix)) return;
        ++r.found;
        errno = 0;
        const int now = getpriority(PRIO_PROCESS, id_t(tid));
        if (errno == 0 && now >= nice) {
            ++r.lowered;
            return;
        }
        if (setpriority(PRIO_PROCESS, id_t(tid), nice) == 0) {
            ++r.lowered;
        } else if (r.error.empty()) {
            r.error = "thread " + std::to_string(tid) + " (" + name + "): setpriority(" +
                      std::to_string(nice) + "): " + std::strerror(errno);
        }
    });
    return r;
}

std::vector<ThreadNice> cpuDriverThreadNice(const std::string& prefix) {
    std::vector<ThreadNice> out;
    forEachThread([&](int tid, const std::string& name) {
        if (!named(name, prefix)) return;
        errno = 0;
        const int now = getpriority(PRIO_PROCESS, id_t(tid));
        if (errno == 0) out.push_back({tid, now});
    });
    return out;
}

#else

CpuDriverThreads lowerCpuDriverThreads(int, const std::string&) {
    return {};
}
std::vector<ThreadNice> cpuDriverThreadNice(const std::string&) {
    return {};
}

#endif

}  // namespace lantern::vk
